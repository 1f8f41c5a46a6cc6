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

"""go_explore: shortest paths against BFS, blindness, episodes, the time cap, costs and moves."""

import os

from aeq_ros.core.config import derive_for_grid
from aeq_ros.core.learning.go_explore import EXPLORED, NOT_QUEUED, UNKNOWN
from aeq_ros.core.learning.paths import greedy_path, is_valid_path
from aeq_ros.core.learning.trainer import HISTORY_ROOM, new_trainer, warm_up
from aeq_ros.core.maps.endpoints import TIMEOUT
from aeq_ros.core.maps.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Grid
from aeq_ros.core.maps.map_problems import drawn_map_problem, preset_config
from aeq_ros.core.maps.scenes import load_scene, scenes_dir
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.core.serving.session import PlanningSession
import numpy as np
import pytest

PRESET = os.path.join(os.path.dirname(scenes_dir()), 'learner_real_maps.yaml')


def explorer(grid, **changes):
    """Return a go_explore trainer with the preset's settings for the grid, on 4 moves."""
    config = preset_config(PRESET, **dict({'algorithm': 'go_explore', 'max_training_s': 0.0,
                                           'connectivity': 4, 'inflation_radius': 0.0},
                                          **changes))
    return new_trainer(grid, derive_for_grid(config, grid.rows, grid.cols)[0])


def reversed_grid(grid):
    """Return the same map with start and goal swapped."""
    return Grid(grid.blocked, grid.goal, grid.start, grid.name)


@pytest.mark.parametrize('spec', ['scene1', 'scene2', 'random:60x40:0.25:3', 'maze:41x31:5',
                                  'random:100x100:0.1:1'])
def test_it_ends_on_a_shortest_path_both_ways(spec):
    for grid in (load_scene(spec), reversed_grid(load_scene(spec))):
        trainer = explorer(grid)
        trainer.train()
        path = trainer.final_path()
        assert trainer.stop_reason == 'path certain and converged'
        assert is_valid_path(path, grid) and len(path) - 1 == shortest_path_length(grid)
        assert trainer.certified_episode == trainer.episode - 1
        assert trainer.convergence_episode is not None
        # The values it derives from its model lead the same way: greedy on them is shortest.
        assert len(greedy_path(trainer.value_table(), grid)) == len(path)


def test_it_plans_on_an_inflated_office_and_warehouse():
    for spec in ('office:300x260:4', 'aisles:400x700:2'):
        grid = drawn_map_problem(spec).grid
        trainer = explorer(grid)
        trainer.train()
        assert len(trainer.final_path()) - 1 == shortest_path_length(grid), spec


def test_every_move_of_its_path_was_tried():
    grid = load_scene('random:60x40:0.25:3')
    trainer = explorer(grid)
    trainer.train()
    moves = [(int(row), int(col)) for row, col in zip(ACTION_ROW_OFFSETS, ACTION_COL_OFFSETS)]
    for here, there in zip(trainer.final_path(), trainer.final_path()[1:]):
        action = moves.index((there[0] - here[0], there[1] - here[1]))
        assert trainer.state.model_terminal[here[0] * grid.cols + here[1], action] != UNKNOWN


def test_it_is_blind_to_cells_it_never_came_to():
    grid = load_scene('random:60x60:0.2:8')
    first = explorer(grid)
    first.train()
    # Cells no tried move leads to (entered or bumped into): flipping them changes nothing.
    touched = np.zeros(grid.rows * grid.cols, dtype=bool)
    states, actions = np.nonzero(first.state.model_terminal != UNKNOWN)
    for state, action in zip(states, actions):
        row, col = divmod(int(state), grid.cols)
        target = (row + ACTION_ROW_OFFSETS[action], col + ACTION_COL_OFFSETS[action])
        touched[state] = True
        if 0 <= target[0] < grid.rows and 0 <= target[1] < grid.cols:
            touched[target[0] * grid.cols + target[1]] = True
    untouched = np.flatnonzero(~touched)
    assert untouched.size > 100, 'the test needs cells the agent never came to'
    changed = grid.blocked.copy().reshape(-1)
    changed[untouched] = ~changed[untouched]
    second = explorer(Grid(changed.reshape(grid.blocked.shape), grid.start, grid.goal))
    second.train()
    tried = first.state.model_terminal != UNKNOWN
    assert np.array_equal(tried, second.state.model_terminal != UNKNOWN)
    for name in ('model_next', 'model_reward', 'model_terminal'):
        assert np.array_equal(getattr(first.state, name)[tried],
                              getattr(second.state, name)[tried]), name
    reached = first.state.heap_position != NOT_QUEUED
    assert np.array_equal(reached, second.state.heap_position != NOT_QUEUED)
    assert np.array_equal(first.state.cost_to_come[reached], second.state.cost_to_come[reached])
    for name in ('path', 'counters', 'progress'):
        assert np.array_equal(getattr(first.state, name), getattr(second.state, name)), name


def test_episodes_are_bands_of_returns_and_the_history_grows_as_used():
    grid = load_scene('maze:41x31:5')
    trainer = explorer(grid)
    trainer.train()
    results = trainer.results()
    assert len(results) == trainer.episode and trainer.episode > 10
    assert trainer.config.episodes > 2 * grid.rows * grid.cols - 1  # derived: two a cell
    assert trainer.history['success'].size <= max(HISTORY_ROOM, 2 * trainer.episode)
    assert sum(result.steps for result in results) == trainer.env_steps
    assert results[-1].success and results[-1].converged
    assert not any(result.converged for result in results[:-1])
    assert all(result.epsilon == 1.0 and result.alpha == 1.0 for result in results)
    # Each return tries the untried moves of one cell: at most four steps a return.
    assert trainer.env_steps <= 4 * trainer.planning_updates
    explored = int((trainer.state.heap_position == EXPLORED).sum())
    assert explored == trainer.planning_updates


def test_chunks_and_returns_caps_give_the_same_run():
    grid = load_scene('maze:41x31:5')
    whole = explorer(grid)
    whole.train()
    pieces = explorer(grid)
    while not pieces.finished:
        pieces._train_chunk(3, 17)  # a few episodes, a few returns: stops mid-episode
    for name in ('path', 'counters', 'progress', 'model_terminal', 'heap_position'):
        assert np.array_equal(getattr(whole.state, name), getattr(pieces.state, name)), name
    for key in ('steps', 'success', 'path_moves'):
        assert np.array_equal(whole.history[key][:whole.episode],
                              pieces.history[key][:pieces.episode]), key


def test_the_time_cap_ends_it_with_timeout_and_no_plan():
    warm_up()  # a first compile would count as training time
    grid = load_scene('maze:401x401:2')
    trainer = explorer(grid, max_training_s=0.005)
    trainer.train()
    assert trainer.finished and trainer.out_of_time and trainer.final_path() is None
    assert 'time budget of 0.005 s spent (TIMEOUT)' == trainer.stop_reason
    # Only a gross overshoot is caught here: how closely the cap holds is measured by the
    # benchmark (scripts/benchmark_real_maps.py), not in a test.
    assert trainer.setup_s + trainer.elapsed_s < 1.0
    session = PlanningSession(trainer.config, None)
    session.trainer = trainer
    assert session.failure().code == TIMEOUT


def test_a_goal_it_cannot_reach_ends_the_run_with_no_plan():
    blocked = np.zeros((5, 7), dtype=bool)
    blocked[:, 3] = True
    trainer = explorer(Grid(blocked, (0, 0), (4, 6)))
    trainer.train()
    assert trainer.final_path() is None and trainer.finished
    assert trainer.stop_reason.startswith('every reachable cell explored')
    assert trainer.results()[-1].success is False


def test_every_seed_gives_the_same_run():
    grid = load_scene('random:60x40:0.25:3')
    runs = [explorer(grid, seed=seed) for seed in (0, 7)]
    for trainer in runs:
        trainer.train()
    assert np.array_equal(runs[0].path, runs[1].path)
    assert np.array_equal(runs[0].counters, runs[1].counters)
