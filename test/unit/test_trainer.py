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
Whole training runs: converged as defined (READING 8), AEQ's paths on the paper's scenes.

And Dyna-AEQ's model, which holds only the transitions the agent experienced. What every
registered algorithm keeps (same seed same run, chunks, plans, checkpoints, refusals) is
test/unit/test_algorithms_contract.py.
"""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.paths import is_valid_path
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.learning.updates import N_ACTIONS
from aeq_ros.core.maps.generators import random_map
from aeq_ros.core.maps.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Grid
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.report.variants import FAST
import numpy as np
import pytest


def test_convergence_matches_its_definition():
    """READING 8: the first episode whose greedy path reaches the goal and stays for K more."""
    grid = load_scene('scene1')
    window = 20
    trainer = new_trainer(grid, LearnerConfig(seed=5, convergence_window=window))
    paths = []
    while not trainer.finished:
        trainer.train(1)
        paths.append(trainer.greedy_path())
    expected = next((episode for episode in range(len(paths) - window)
                     if paths[episode] is not None
                     and all(paths[later] == paths[episode]
                             for later in range(episode + 1, episode + window + 1))), None)
    assert expected is not None
    assert trainer.convergence_episode == expected
    assert is_valid_path(paths[expected], grid)


def test_aeq_learns_the_shortest_path_on_both_scenes():
    for scene, optimum in (('scene1', 22), ('scene2', 23)):
        grid = load_scene(scene)
        lengths = []
        for seed in range(10):
            trainer = new_trainer(grid, LearnerConfig(seed=seed))
            trainer.train()
            path = trainer.greedy_path()
            assert path is None or is_valid_path(path, grid)
            lengths.append(None if path is None else len(path) - 1)
        assert lengths.count(optimum) >= 8, (scene, lengths)


def _read_cells(trainer):
    """
    Return every cell whose content the learning could have depended on.

    The environment reads the map only in step_cell, for the cell a move goes to (a move off
    the map reads nothing). Every real step is stored in the Dyna model, so the cells read are
    the start and the targets of the remembered (state, action) pairs. The greedy-path
    bookkeeping after each episode also reads cells, but it never feeds back into actions or
    Q-values, which is why only the learning state and the final path are compared.
    """
    grid = trainer.grid
    cells = {grid.start}
    for state, action in zip(*np.nonzero(trainer.state.model_terminal >= 0)):
        row = state // grid.cols + ACTION_ROW_OFFSETS[action]
        col = state % grid.cols + ACTION_COL_OFFSETS[action]
        if 0 <= row < grid.rows and 0 <= col < grid.cols:
            cells.add((int(row), int(col)))
    return cells


@pytest.mark.parametrize('settings', [
    {},  # the defaults: planning_steps 10, q_init 0, the paper's stages
    dict(FAST),
    {'planning_steps': 10, 'q_init': 2.0, 'alpha_start': 1.0, 'alpha_end': 1.0, 'T1': 2,
     'T2': 2, 'T3': 2}])
def test_dyna_aeq_never_reads_cells_it_did_not_try(settings):
    base = random_map(30, 30, 0.15, 5)
    grid = base.with_endpoints((0, 0), next((r, c) for r, c in [(4, 5), (5, 4), (5, 5), (6, 6)]
                                            if not base.blocked[r, c]))
    config = LearnerConfig(algorithm='dyna_aeq', seed=3, **settings)
    first = new_trainer(grid, config)
    first.train()
    read = _read_cells(first)
    unread = [(r, c) for r in range(grid.rows) for c in range(grid.cols) if (r, c) not in read]
    assert len(unread) > 0.3 * grid.rows * grid.cols, 'the test needs cells left unexplored'
    # Another map: every cell the agent never tried flipped (free <-> occupied).
    flipped = grid.blocked.copy()
    for cell in unread:
        flipped[cell] = not flipped[cell]
    second = new_trainer(Grid(flipped, grid.start, grid.goal, 'flipped'), config)
    second.train()
    assert np.array_equal(first.q, second.q)
    for name in ('model_next', 'model_reward', 'model_terminal', 'seen_pairs'):
        assert np.array_equal(getattr(first.state, name), getattr(second.state, name))
    for key in ('success', 'steps', 'return', 'epsilon'):
        assert np.array_equal(first.history[key], second.history[key])
    path = first.greedy_path()
    assert path is not None and set(path) <= read
    assert second.greedy_path() == path
    # The control: changing one cell the agent did step into changes what it learns.
    entered = sorted(cell for cell in read if not grid.blocked[cell]
                     and cell not in (grid.start, grid.goal))
    changed = grid.blocked.copy()
    changed[entered[len(entered) // 2]] = True
    third = new_trainer(Grid(changed, grid.start, grid.goal, 'changed'), config)
    third.train()
    assert not np.array_equal(first.q, third.q)
    assert first.q.shape[1] == N_ACTIONS
