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
Success rates of training runs as their episodes arrive, without ROS.

Per run id it counts the episodes seen and those that reached the goal. The windowed rate is the
share of successes among the last ``window`` episodes seen (fewer while the window fills, as the
learner's sRate counts them); the overall rate is over every episode seen of the run.

Episode numbers of a run count up from its first episode (0, or the episode it resumed from a
checkpoint at, which the learner says in each message). A jump forward is a gap: the missing
numbers are reported and the window starts again after it, so the windowed rate never spans the
hole. A number that does not advance means the run started over: its tally starts again. With
the run's budget known, a tally can say how many of its episodes never arrived.

Only the latest MAX_RUNS runs are kept, so a monitor that sees many restarts stays small.
"""

from collections import deque, OrderedDict
from dataclasses import dataclass, field
from typing import Deque, Dict, List, Optional

MAX_RUNS = 16


@dataclass
class RunTally:
    """What the episodes seen of one run add up to."""

    run_id: str
    window: int
    episodes: int = 0
    successes: int = 0
    last_episode: Optional[int] = None
    path_length: Optional[int] = None
    optimal_length: Optional[int] = None
    converged_episode: Optional[int] = None
    recent: Deque[bool] = field(default_factory=deque)
    first_episode: int = 0
    budget: Optional[int] = None  # the run's episodes, when its learner says

    @property
    def complete(self) -> bool:
        """Whether the run's last episode (by its budget) has arrived."""
        return self.budget is not None and self.last_episode == self.budget - 1

    def interrupted(self) -> Optional[str]:
        """Say what had arrived of a run stopped before its last episode; None if it ended."""
        if self.budget is None or self.complete:
            return None
        return (f'run {self.run_id} was interrupted: {self.episodes} of its '
                f'{self.budget - self.first_episode} episodes had arrived (the learner may '
                'never have trained the rest)')

    @property
    def lost(self) -> Optional[int]:
        """How many of the run's episodes (from its first to its last) did not arrive."""
        if self.budget is None:
            return None
        return max(0, self.budget - self.first_episode - self.episodes)

    @property
    def windowed_rate(self) -> float:
        """Share of successes among the last ``window`` episodes seen; 0 before any."""
        return sum(self.recent) / len(self.recent) if self.recent else 0.0

    @property
    def overall_rate(self) -> float:
        """Share of successes among every episode seen of the run; 0 before any."""
        return self.successes / self.episodes if self.episodes else 0.0

    @property
    def converged(self) -> bool:
        """Whether an episode of the run reported convergence."""
        return self.converged_episode is not None

    def path_words(self) -> str:
        """Say the last greedy path against the optimum, e.g. 'path 24 moves, optimum 22 (+2)'."""
        if self.path_length is None:
            return 'no path yet'
        if self.optimal_length is None:
            return f'path {self.path_length} moves, optimum unknown'
        excess = self.path_length - self.optimal_length
        return f'path {self.path_length} moves, optimum {self.optimal_length} ({excess:+d})'

    def progress(self) -> str:
        """Say where the run stands: episode, windowed and overall rate, path, convergence."""
        return (f'run {self.run_id} episode {self.last_episode}: success rate '
                f'{self.windowed_rate:.2f} over the last {len(self.recent)}, '
                f'{self.overall_rate:.2f} over {self.episodes} episodes; '
                f"{self.path_words()}; converged {'yes' if self.converged else 'no'}")

    def values(self) -> Dict[str, object]:
        """Return the tally as named values, for a diagnostics message."""
        return {'run_id': self.run_id, 'episode': self.last_episode, 'episodes': self.episodes,
                'successes': self.successes, 'windowed_success_rate': self.windowed_rate,
                'overall_success_rate': self.overall_rate, 'path_length': self.path_length,
                'optimal_length': self.optimal_length, 'converged': self.converged,
                'converged_episode': self.converged_episode}

    def restart_window(self) -> None:
        """Forget the episodes in the window (after a gap); the overall counts stay."""
        self.recent = deque(maxlen=self.window)

    def resize_window(self, window: int) -> None:
        """Use a new window length, keeping the most recent episodes that still fit."""
        self.window = window
        self.recent = deque(self.recent, maxlen=window)

    def __post_init__(self) -> None:
        """Bound the window deque to ``window`` episodes."""
        self.recent = deque(self.recent, maxlen=self.window)


@dataclass
class EpisodeUpdate:
    """What one episode changed: the run's tally, and what was unusual about its arrival."""

    tally: RunTally
    previous: Optional[RunTally] = None  # the run seen before, when this episode switched runs
    returning: bool = False  # the new run id had been seen before
    missing_from: Optional[int] = None  # first and last missing episode numbers of a gap
    missing_to: Optional[int] = None
    restarted_after: Optional[int] = None  # last episode number before the run started over

    def run_change(self) -> Optional[str]:
        """Say 'new run b after run a (300 episodes)' if this episode switched runs, else None."""
        if self.previous is None:
            return None
        return (f"{'back to' if self.returning else 'new'} run {self.tally.run_id} after run "
                f'{self.previous.run_id} ({self.previous.episodes} episodes)')

    def anomalies(self) -> List[str]:
        """List what was wrong with the episode numbers, one sentence each (empty if nothing)."""
        found = []
        run_id = self.tally.run_id
        if self.restarted_after is not None:
            found.append(f'run {run_id} started over at episode {self.tally.last_episode} '
                         f'after episode {self.restarted_after}')
        if self.missing_from is not None:
            if self.missing_from == self.missing_to:
                found.append(f'episode {self.missing_from} of run {run_id} missing')
            else:
                found.append(f'episodes {self.missing_from}..{self.missing_to} of run {run_id} '
                             'missing')
        return found


class SuccessTracker:
    """Tallies per run id, fed one episode at a time."""

    def __init__(self, window: int):
        """Start with no run; ``window`` is the length of the windowed rate, at least 1."""
        if window < 1:
            raise ValueError(f'window must be at least 1, got {window}')
        self.window = window
        self.runs: Dict[str, RunTally] = OrderedDict()  # the latest MAX_RUNS, oldest first
        self.runs_seen = 0
        self.current: Optional[RunTally] = None

    def set_window(self, window: int) -> None:
        """Change the window length of every run, keeping the newest episodes that fit."""
        if window < 1:
            raise ValueError(f'window must be at least 1, got {window}')
        self.window = window
        for tally in self.runs.values():
            tally.resize_window(window)

    def summary(self) -> str:
        """Say how the latest run ended up: episodes, overall rate, path, convergence, losses."""
        tally = self.current
        if tally is None:
            return 'no episode received'
        converged = 'not converged' if tally.converged_episode is None else \
            f'convergence reported at episode {tally.converged_episode}'
        path = tally.path_words() if tally.path_length is None else 'last ' + tally.path_words()
        earlier = self.runs_seen - 1
        others = f" (and {earlier} earlier run{'s' if earlier > 1 else ''})" if earlier else ''
        count = f'{tally.episodes} episodes'
        if tally.budget is not None:
            expected = tally.budget - tally.first_episode
            resumed = f' from episode {tally.first_episode}' if tally.first_episode else ''
            count = f'{tally.episodes} of {expected} episodes{resumed} ({tally.lost} lost)'
        return (f'run {tally.run_id}: {count}, overall success rate '
                f'{tally.overall_rate:.2f}, {path}, {converged}{others}')

    def record(self, run_id: str, episode: int, success: bool,
               path_length: Optional[int] = None, optimal_length: Optional[int] = None,
               converged: bool = False, first_episode: int = 0,
               budget: Optional[int] = None) -> EpisodeUpdate:
        """Count one episode of a run and say what its arrival revealed."""
        previous = self.current if self.current is not None and \
            self.current.run_id != run_id else None
        tally = self.runs.get(run_id)
        update = EpisodeUpdate(tally or RunTally(run_id, self.window), previous,
                               returning=tally is not None and previous is not None)
        if tally is not None and episode <= tally.last_episode:
            update.restarted_after = tally.last_episode
            update.tally = RunTally(run_id, self.window)
            tally = None
        expected = first_episode if tally is None else tally.last_episode + 1
        if episode > expected:
            update.missing_from, update.missing_to = expected, episode - 1
            update.tally.restart_window()
        if run_id not in self.runs:
            self.runs_seen += 1
        tally = self.runs[run_id] = self.current = update.tally
        self.runs.move_to_end(run_id)
        while len(self.runs) > MAX_RUNS:
            self.runs.popitem(last=False)
        if tally.episodes == 0:
            tally.first_episode = first_episode
        tally.budget = budget
        tally.episodes += 1
        tally.successes += int(bool(success))
        tally.recent.append(bool(success))
        tally.last_episode = episode
        tally.path_length, tally.optimal_length = path_length, optimal_length
        if converged and tally.converged_episode is None:
            tally.converged_episode = episode
        return update
