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

"""The exploration schedules and the learning rate (READING 2 and 7)."""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.schedules import aeq_epsilon, learning_rate, linear_epsilon
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.grid import Grid
import numpy as np
import pytest

PAPER = {'t1': 100, 't2': 100, 't3': 100, 'step1': 0.4, 'step2': 0.2, 'step3': 0.4,
         'rate': 0.4}


@pytest.mark.parametrize('episode, success_rate, expected', [
    (0, 0.0, 0.0),
    (50, 0.0, 0.4 * 0.25),
    (99, 1.0, 0.4 * 0.99 ** 2),
    (100, 1.0, 0.4),                                  # stage 2 starts at sin(0) = 0
    (150, 0.5, 0.4 + 0.2 * np.sin(np.pi / 4)),        # sRate above rate: full rise
    (150, 0.3, 0.4 + 0.2 * np.sin(np.pi / 4) * 0.3),  # below: the rise times sRate
    (150, 0.4, 0.4 + 0.2 * np.sin(np.pi / 4) * 0.4),  # equal is not above
    (199, 1.0, 0.4 + 0.2 * np.sin(99 / 100 * np.pi / 2)),
    (200, 0.0, 0.6),                                  # stage 3 starts where stage 2 ends
    (250, 0.0, 0.6 + 0.4 * 0.25),
    (299, 0.0, 0.6 + 0.4 * 0.99 ** 2),
    (300, 0.0, 1.0),                                  # past the last stage
    (1000, 0.0, 1.0),
])
def test_aeq_schedule(episode, success_rate, expected):
    assert aeq_epsilon(episode, success_rate, **PAPER) == pytest.approx(expected, abs=1e-12)


def test_linear_schedule_and_learning_rate():
    assert linear_epsilon(0, 300) == 0.0
    assert linear_epsilon(150, 300) == pytest.approx(0.5)
    assert learning_rate(0, 300, 0.5, 0.05) == pytest.approx(0.5)
    assert learning_rate(299, 300, 0.5, 0.05) == pytest.approx(0.05)
    assert learning_rate(299 / 2, 300, 0.5, 0.05) == pytest.approx(0.275)


def test_success_rate_drives_stage_two():
    """With no success in the last 10 episodes, stage 2 holds epsilon at step1."""
    walled = np.zeros((1, 3), dtype=bool)
    grid = Grid(walled, (0, 0), (0, 2))
    trainer = new_trainer(grid, LearnerConfig(T1=2, T2=4, T3=2, episodes=8, max_steps=1, seed=1))
    trainer.train()
    epsilons = [result.epsilon for result in trainer.results()]
    successes = [result.success for result in trainer.results()]
    assert not any(successes)  # one step cannot reach a goal two cells away
    assert epsilons[:2] == pytest.approx([0.0, 0.4 * 0.25])
    assert epsilons[2:6] == pytest.approx([0.4] * 4)
    assert epsilons[6:] == pytest.approx([0.6, 0.6 + 0.4 * 0.25])
