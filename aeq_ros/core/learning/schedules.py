# Copyright 2026 The aeq_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Exploration schedules: epsilon, the probability of the greedy action (READING 1), per episode.

These are numba-compiled so the training kernel calls them directly; Python calls them too.
"""

from enum import IntEnum
import math

from numba import njit


class Schedule(IntEnum):
    """The exploration schedules; the parameter is the lower-case name, the kernel uses int()."""

    AEQ = 0
    LINEAR = 1
    CONSTANT = 2
    GREEDY = 3  # always greedy: for learners that explore through optimistic values

    @property
    def label(self) -> str:
        """Return the name a parameter uses."""
        return self.name.lower()


SCHEDULES = tuple(schedule.label for schedule in Schedule)
SCHEDULE_AEQ = int(Schedule.AEQ)
SCHEDULE_LINEAR = int(Schedule.LINEAR)
SCHEDULE_CONSTANT = int(Schedule.CONSTANT)
SCHEDULE_GREEDY = int(Schedule.GREEDY)


@njit(cache=True)
def aeq_epsilon(episode: int, success_rate: float, t1: int, t2: int, t3: int, step1: float,
                step2: float, step3: float, rate: float) -> float:
    """Return AEQ's three-stage epsilon for ``episode`` (from 0), given sRate (READING 2)."""
    if episode < t1:
        fraction = episode / t1
        return step1 * fraction * fraction  # eq. 3
    if episode < t1 + t2:
        rise = step2 * math.sin((episode - t1) / t2 * math.pi / 2.0)  # eq. 4
        if success_rate > rate:
            return step1 + rise
        return step1 + rise * success_rate
    if episode < t1 + t2 + t3:
        # READING 2: eq. 5 as printed leaves [0, 1]; this reading continues stage 2 and ends at
        # step1 + step2 + step3 = 1.
        fraction = (episode - t1 - t2) / t3
        return step1 + step2 + step3 * fraction * fraction
    return 1.0


@njit(cache=True)
def linear_epsilon(episode: int, episodes: int) -> float:
    """Return the baselines' epsilon, rising linearly from 0 over the run (READING 7)."""
    return min(1.0, episode / episodes)


@njit(cache=True)
def schedule_epsilon(kind: int, episode: int, episodes: int, success_rate: float, t1: int,
                     t2: int, t3: int, step1: float, step2: float, step3: float, rate: float,
                     constant: float) -> float:
    """Epsilon of schedule ``kind`` (one of the SCHEDULE_* codes)."""
    if kind == SCHEDULE_AEQ:
        return aeq_epsilon(episode, success_rate, t1, t2, t3, step1, step2, step3, rate)
    if kind == SCHEDULE_LINEAR:
        return linear_epsilon(episode, episodes)
    if kind == SCHEDULE_GREEDY:
        return 1.0
    return constant


@njit(cache=True)
def learning_rate(episode: int, episodes: int, alpha_start: float, alpha_end: float) -> float:
    """Learning rate decreased linearly over the run, from alpha_start to alpha_end (READING 6)."""
    if episodes <= 1:
        return alpha_start
    fraction = min(1.0, episode / (episodes - 1))
    return alpha_start + (alpha_end - alpha_start) * fraction
