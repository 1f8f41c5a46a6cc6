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

"""Each update rule alone, on one transition, pinned to hand-computed values; action selection."""

from aeq_ros.core.learning.kernel import Heap, Model
from aeq_ros.core.learning.sweeping import UNKNOWN
from aeq_ros.core.learning.updates import (choose_action, dyna_update, on_policy_update,
                                           q_learning_update, sweeping_update)
from aeq_ros.core.maps.environment import OUTCOME_GOAL, OUTCOME_MOVED, REWARD_CLOSER, REWARD_GOAL
from conftest import RIGHT
import numpy as np
import pytest

GAMMA, ALPHA = 0.9, 0.5


def two_states():
    """Return a Q-table of two states: right is greedy in both."""
    q = np.zeros((2, 4))
    q[0] = [0.0, 0.5, 0.0, 0.0]
    q[1] = [0.1, 0.3, 0.0, 0.0]
    return q


def empty_model(cells):
    """Return a model in which no move was tried."""
    return Model(np.zeros((cells, 4), dtype=np.int64), np.zeros((cells, 4)),
                 np.full((cells, 4), UNKNOWN, dtype=np.int8),
                 np.zeros(cells * 4, dtype=np.int64))


def test_q_learning_bootstraps_on_the_best_next_value_unless_terminal():
    q = two_states()
    assert not q_learning_update(q, 0, RIGHT, REWARD_CLOSER, 1, False, GAMMA, ALPHA, False)
    assert q[0, RIGHT] == pytest.approx(0.5 + 0.5 * (0.2 + 0.9 * 0.3 - 0.5))
    q = two_states()
    q_learning_update(q, 0, RIGHT, REWARD_GOAL, 1, True, GAMMA, ALPHA, False)
    assert q[0, RIGHT] == pytest.approx(0.5 + 0.5 * (1.0 - 0.5))


def test_q_learning_tells_when_the_greedy_action_changed():
    q = two_states()
    q[0, 0] = 0.2
    # 0.5 + 0.5 * (-1 - 0.5) = -0.25: left (0.2) becomes greedy.
    assert q_learning_update(q, 0, RIGHT, -1.0, 1, True, GAMMA, ALPHA, False)
    assert q[0, RIGHT] == pytest.approx(-0.25)
    q = two_states()  # once changed in the episode, it stays changed
    assert q_learning_update(q, 0, RIGHT, REWARD_CLOSER, 1, False, GAMMA, ALPHA, True)


def test_sarsa_bootstraps_on_the_action_it_takes_next():
    q = two_states()
    # Left is worth 0.1 in the next state, right 0.3: SARSA uses the one it will take.
    assert not on_policy_update(q, 0, RIGHT, REWARD_CLOSER, 1, 0, False, GAMMA, ALPHA, False)
    assert q[0, RIGHT] == pytest.approx(0.5 + 0.5 * (0.2 + 0.9 * 0.1 - 0.5))
    q = two_states()
    on_policy_update(q, 0, RIGHT, REWARD_CLOSER, 1, RIGHT, False, GAMMA, ALPHA, False)
    assert q[0, RIGHT] == pytest.approx(0.5 + 0.5 * (0.2 + 0.9 * 0.3 - 0.5))


def test_sarsa_does_not_bootstrap_after_a_terminal_step():
    q = two_states()
    on_policy_update(q, 0, RIGHT, REWARD_GOAL, 1, RIGHT, True, GAMMA, ALPHA, False)
    assert q[0, RIGHT] == pytest.approx(0.5 + 0.5 * (1.0 - 0.5))


def test_dyna_remembers_each_pair_once_and_plans_on_it():
    q, model = two_states(), empty_model(2)
    q[0, RIGHT] = 0.0
    rng = np.random.default_rng(0)
    seen = dyna_update(q, GAMMA, ALPHA, 2, 0, RIGHT, REWARD_CLOSER, 1, False, model, 0, rng)
    assert seen == 1 and model.seen_pairs[0] == 0 * 4 + RIGHT
    assert (model.next_cell[0, RIGHT], model.reward[0, RIGHT], model.terminal[0, RIGHT]) == \
        (1, REWARD_CLOSER, 0)
    # Two planning updates on the one remembered pair, towards 0.2 + 0.9 * 0.3 = 0.47.
    assert q[0, RIGHT] == pytest.approx(0.235 + 0.5 * (0.47 - 0.235))
    assert dyna_update(q, GAMMA, ALPHA, 1, 0, RIGHT, REWARD_CLOSER, 1, False, model, seen,
                       rng) == 1


def test_sweeping_backs_a_new_value_up_to_the_moves_that_lead_there():
    # A corridor of three cells, the goal on the right; every value starts at 0.
    q, model = np.zeros((3, 4)), empty_model(3)
    heap = Heap(np.zeros(3, dtype=np.int64), np.full(3, -1, dtype=np.int64), np.zeros(3))
    counters = np.zeros(1, dtype=np.int64)
    q[1, RIGHT] = 0.5
    # A plain move: eq. 6 without its distance term is 0, so the backup is 0.9 * 0.5.
    assert sweeping_update(q, 3, GAMMA, 0, 0, RIGHT, REWARD_CLOSER, OUTCOME_MOVED, 1, False,
                           *model[:3], *heap, counters, 0) == 1
    assert q[0, RIGHT] == pytest.approx(0.45) and model.reward[0, RIGHT] == 0.0
    assert counters[0] == 0  # nothing left to sweep
    # Reaching the goal raises (1, right) to 1, and the sweep carries it back to (0, right).
    assert sweeping_update(q, 3, GAMMA, 0, 1, RIGHT, REWARD_GOAL, OUTCOME_GOAL, 2, True,
                           *model[:3], *heap, counters, 0) == 2
    assert q[1, RIGHT] == 1.0 and q[0, RIGHT] == pytest.approx(0.9)
    assert model.terminal[1, RIGHT] == 1 and counters[0] == 0


def test_choose_action_is_greedy_at_epsilon_1_and_tries_every_action_at_0():
    """A few hundred draws; their frequencies: test/system/test_updates_statistics.py."""
    rng = np.random.default_rng(0)
    q_row = np.array([0.0, 1.0, 0.0, 0.0])
    assert {choose_action(q_row, 1.0, rng) for _ in range(200)} == {RIGHT}
    assert {choose_action(q_row, 0.0, rng) for _ in range(200)} == {0, 1, 2, 3}
    assert {choose_action(np.array([1.0, 0.0, 1.0, 0.0]), 1.0, rng) for _ in range(200)} == {0, 2}
