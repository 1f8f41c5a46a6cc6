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
The kernel, pinned to hand-computed values.

One update of each rule through a whole episode, termination and truncation (READING 3); the
rules alone and action selection (READING 1) are in test_updates.
"""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.grid import Grid
from conftest import corridor, DOWN, RIGHT
import numpy as np
import pytest


def config(**overrides):
    """Return a deterministic one-episode setup: greedy actions, alpha 0.5, gamma 0.9."""
    settings = {'schedule': 'constant', 'epsilon': 1.0, 'episodes': 1, 'alpha_start': 0.5,
                'alpha_end': 0.5, 'gamma': 0.9}
    settings.update(overrides)
    return LearnerConfig(**settings)


def test_one_q_learning_update_bootstraps_on_the_next_state():
    trainer = new_trainer(corridor(), config())
    trainer.q[0] = [0.0, 0.5, 0.0, 0.0]
    trainer.q[1] = [0.1, 0.3, 0.0, 0.0]
    trainer.train()
    # (0,0) -> (0,1): closer, +0.2; target 0.2 + 0.9 * 0.3 = 0.47; 0.5 + 0.5 * (0.47 - 0.5)
    assert trainer.q[0, RIGHT] == pytest.approx(0.485)
    # (0,1) -> goal: +1, terminal, no bootstrap: 0.3 + 0.5 * (1 - 0.3)
    assert trainer.q[1, RIGHT] == pytest.approx(0.65)
    assert trainer.results()[0].success and trainer.results()[0].steps == 2


def test_one_sarsa_update_uses_the_action_it_will_take():
    # Seed 29 draws 0.050 (< 0.5: greedy, right) then 0.506 (>= 0.5: random action
    # int((0.506 - 0.5) / 0.5 * 4) = 0, left). With max_steps=1 the episode is truncated after
    # the first move, and the truncated update still bootstraps on the chosen next action.
    for algorithm, expected in (('sarsa', 0.5 + 0.5 * (0.2 + 0.9 * 0.1 - 0.5)),
                                ('qlearning', 0.5 + 0.5 * (0.2 + 0.9 * 0.3 - 0.5))):
        trainer = new_trainer(corridor(), config(algorithm=algorithm, epsilon=0.5, max_steps=1,
                                                 seed=29))
        trainer.q[0] = [0.0, 0.5, 0.0, 0.0]
        trainer.q[1] = [0.1, 0.3, 0.0, 0.0]
        trainer.train()
        assert trainer.q[0, RIGHT] == pytest.approx(expected), algorithm
        assert trainer.results()[0].steps == 1 and not trainer.results()[0].success


def test_goal_terminates_without_bootstrap():
    trainer = new_trainer(corridor(2), config())
    trainer.q[0] = [0.0, 0.1, 0.0, 0.0]
    trainer.q[1] = [5.0, 5.0, 5.0, 5.0]
    trainer.train()
    assert trainer.q[0, RIGHT] == pytest.approx(0.1 + 0.5 * (1.0 - 0.1))


def test_collision_terminates_without_bootstrap():
    blocked = np.array([[False, False], [True, False]])
    trainer = new_trainer(Grid(blocked, (0, 0), (1, 1)), config())
    trainer.q[0] = [0.0, 0.0, 0.0, 0.1]  # down, into the obstacle
    trainer.q[2] = [5.0, 5.0, 5.0, 5.0]  # the obstacle's own entry must not be used
    trainer.train()
    assert trainer.q[0, DOWN] == pytest.approx(0.1 + 0.5 * (-1.0 - 0.1))
    assert trainer.results()[0].steps == 1


def test_truncation_bootstraps():
    trainer = new_trainer(corridor(), config(max_steps=1))
    trainer.q[0] = [0.0, 0.5, 0.0, 0.0]
    trainer.q[1] = [0.0, 0.3, 0.0, 0.0]
    trainer.train()
    assert trainer.q[0, RIGHT] == pytest.approx(0.5 + 0.5 * (0.2 + 0.9 * 0.3 - 0.5))
    assert trainer.q[1, RIGHT] == pytest.approx(0.3)  # never reached
