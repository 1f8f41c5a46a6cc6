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

"""The goal-rooted learner in a session: what it learned outlives a request, and stays exact."""

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig
from aeq_ros.core.learning.trainer_arrays import travel_costs
from aeq_ros.core.learning.tree_trainer import TreeMemory
from aeq_ros.core.maps.generators import office
from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.maps.search import far_apart_cells, least_cost_path
from aeq_ros.core.serving.session import MapInput, PlanningSession, PoseInput
import numpy as np
import pytest

RESOLUTION = 0.05
PRESET = {'algorithm': 'goal_tree', 'derive_from_map': True, 'connectivity': 8,
          'inflation_radius': 0.55, 'cost_scaling_factor': 3.0, 'cost_travel_multiplier': 2.0,
          'robot_radius': 0.1}


def _map(seed=1):
    """Return an office of 0.05 m cells as a map (values bottom-up) with its geometry."""
    blocked = office(160, 120, seed).blocked
    values = np.where(blocked, 100, 0).astype(np.int8)[::-1].copy()
    rows, cols = values.shape
    return MapInput(values, GridGeometry(RESOLUTION, 0.0, 0.0, 0.0, rows, cols), 'map')


def _pose(session, cell):
    x, y = session.geometry.centre_of(cell)
    return PoseInput(x, y, 'map')


def _answer(session, map_input, start_cell, goal_cell):
    """Plan as the planner does: take the inputs, begin, train to the end; return the run."""
    session.set_inputs(map_input, None, None)
    session.set_inputs(map_input, _pose(session, start_cell), _pose(session, goal_cell))
    run = session.begin()
    while session.training:
        session.train_for(1.0)
    return run, session.final_path()


def _least_cost(session, config):
    grid = session.trainer.grid
    found = least_cost_path(grid, config.connectivity, travel_costs(grid, config))
    return found[0]


def _cost(session, config, path):
    travel = travel_costs(session.trainer.grid, config)
    total = 0.0
    for (row, col), (next_row, next_col) in zip(path, path[1:]):
        length = 2.0 ** 0.5 if row != next_row and col != next_col else 1.0
        total += length * (1.0 + (travel[next_row, next_col] if travel.shape[0] > 1 else 0.0))
    return total


def _session(**settings):
    config = LearnerConfig(**{**PRESET, **settings})
    return PlanningSession(config, LearnerNodeConfig(warm_start=False)), config


@pytest.mark.parametrize('connectivity', [4, 8])
def test_moved_starts_are_answered_from_what_was_learned_and_stay_least_cost(connectivity):
    session, config = _session(connectivity=connectivity)
    map_input = _map()
    session.set_inputs(map_input, None, None)
    start, goal = far_apart_cells(session.blocked, (0, 0))
    run, path = _answer(session, map_input, start, goal)
    assert not run.kept and path[0] == start and path[-1] == goal
    assert _cost(session, config, path) == pytest.approx(_least_cost(session, config), rel=1e-9)
    for along in (len(path) // 5, len(path) // 2, len(path) - 3):
        run, moved = _answer(session, map_input, path[along], goal)
        assert run.kept and session.trainer.env_steps == 0  # nothing tried again
        assert moved == path[along:]
    off_path = next(cell for cell in zip(*np.nonzero(~session.blocked))
                    if cell not in path)
    run, answer = _answer(session, map_input, tuple(int(v) for v in off_path), goal)
    assert run.kept and answer[-1] == goal
    assert _cost(session, config, answer) == pytest.approx(_least_cost(session, config),
                                                           rel=1e-9)


def test_a_changed_map_is_repaired_and_the_answer_equals_a_fresh_runs():
    session, config = _session()
    map_input = _map()
    session.set_inputs(map_input, None, None)
    start, goal = far_apart_cells(session.blocked, (0, 0))
    _, path = _answer(session, map_input, start, goal)
    middle = path[len(path) // 2]
    values = map_input.values.copy()
    rows = values.shape[0]
    # A 0.5 m box on the plan (the map's rows run bottom-up, the planning grid's top-down).
    row, col = rows - 1 - middle[0], middle[1]
    values[max(0, row - 5):row + 5, max(0, col - 5):col + 5] = 100
    changed = MapInput(values, map_input.geometry, 'map')
    run, repaired = _answer(session, changed, start, goal)
    assert run.kept and session.memory.last_repair is not None
    fresh, _ = _session()
    _, cold = _answer(fresh, changed, start, goal)
    assert np.array_equal(session.blocked, fresh.blocked)
    assert _cost(session, config, repaired) == pytest.approx(_cost(fresh, config, cold),
                                                             rel=1e-9)
    assert _cost(session, config, repaired) == pytest.approx(_least_cost(session, config),
                                                             rel=1e-9)


def test_the_same_requests_give_bit_identical_answers():
    answers = []
    for _ in range(2):
        session, _ = _session()
        map_input = _map(seed=4)
        session.set_inputs(map_input, None, None)
        start, goal = far_apart_cells(session.blocked, (0, 0))
        _, path = _answer(session, map_input, start, goal)
        replies = [path]
        for along in (3, 11):
            replies.append(_answer(session, map_input, path[along], goal)[1])
        replies.append(_answer(session, map_input, goal, start)[1])  # another goal
        answers.append((replies, session.trainer.tree.arrays.cost_to_goal.copy()))
    assert answers[0][0] == answers[1][0]
    assert np.array_equal(answers[0][1], answers[1][1])


def test_the_memory_keeps_the_newest_goals_within_its_budget():
    session, _ = _session()
    session.memory = TreeMemory(kept=2)
    map_input = _map()
    session.set_inputs(map_input, None, None)
    start, goal = far_apart_cells(session.blocked, (0, 0))
    middle = _answer(session, map_input, start, goal)[1][40]
    _answer(session, map_input, goal, start)
    _answer(session, map_input, start, middle)  # a third goal: the first is dropped
    assert session.memory.kept == 2 and not _answer(session, map_input, middle, goal)[0].kept
    assert _answer(session, map_input, middle, start)[0].kept is False  # dropped in turn
    assert _answer(session, map_input, goal, goal)[0].trivial


def test_its_travel_table_is_the_trainers_made_when_asked_for():
    session, _ = _session()
    map_input = _map()
    session.set_inputs(map_input, None, None)
    _answer(session, map_input, *far_apart_cells(session.blocked, (0, 0)))
    trainer = session.trainer
    assert trainer._travel is None  # a request made none
    expected = travel_costs(trainer.grid, trainer.config)
    assert expected.shape[0] > 1 and np.array_equal(trainer.travel, expected)
