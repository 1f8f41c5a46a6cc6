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
What the results report relies on: statistics helpers, map generators, Dyna-AEQ's model.

The report's own modules are tested in the files that mirror them (test/test_report_*.py).
"""

from collections import deque
import math

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.generators import generate, maze, random_map
from aeq_ros.core.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Grid, SceneError
from aeq_ros.core.kernel import N_ACTIONS
from aeq_ros.core.learners import Trainer
from aeq_ros.core.scenes import load_scene
from aeq_ros.core.stats import (bootstrap_ci, format_p, mann_whitney, mean_ci, t_quantile,
                                wilson_ci)
from aeq_ros.report.variants import FAST
import numpy as np
import pytest


# --- statistics ---------------------------------------------------------------------------

def test_mean_ci_matches_the_t_table():
    # 1..5: mean 3, s = sqrt(2.5); t(0.975, 4 df) = 2.776 from a t table;
    # half-width 2.776 * sqrt(2.5) / sqrt(5) = 2.776 / sqrt(2) = 1.963.
    interval = mean_ci([1, 2, 3, 4, 5])
    assert interval.mean == 3.0 and interval.n == 5
    assert interval.low == pytest.approx(3 - 1.9632, abs=1e-3)
    assert interval.high == pytest.approx(3 + 1.9632, abs=1e-3)
    assert t_quantile(0.975, 4) == pytest.approx(2.776, abs=1e-3)
    assert t_quantile(0.975, 29) == pytest.approx(2.045, abs=1e-3)
    assert interval.text('{:.2f}') == '3.00 [1.04, 4.96]'


def test_mean_ci_small_samples():
    assert mean_ci([]).mean is None and mean_ci([]).text() == '-'
    single = mean_ci([7.0])
    assert (single.mean, single.low, single.high) == (7.0, None, None)
    constant = mean_ci([2.0, 2.0, 2.0])
    assert constant.low == constant.high == 2.0


def test_mann_whitney_exact_p_values_by_counting():
    # Completely separated samples: U = 0, and of the C(6, 3) = 20 equally likely rank sets only
    # the two extremes are as far out, so the two-sided p is 2 / 20.
    test = mann_whitney([1, 2, 3], [4, 5, 6])
    assert (test.u, test.p) == (0.0, pytest.approx(0.1))
    test = mann_whitney([1, 2, 3, 4], [5, 6, 7, 8])
    assert test.p == pytest.approx(2 / 70)
    # U counts the pairs where x is larger: here 9 of 9, and U(x, y) + U(y, x) = n1 n2.
    assert mann_whitney([4, 5, 6], [1, 2, 3]).u == 9.0
    assert mann_whitney([4, 5, 6], [1, 2, 3]).effect == 1.0


def test_mann_whitney_normal_approximation_with_ties():
    # The textbook large-sample formula with the tie correction and continuity correction,
    # written out here independently of scipy.
    x = [3, 4, 2, 6, 2, 5, 8, 9, 4, 7, 7, 1]
    y = [9, 7, 5, 10, 6, 8, 12, 11, 8, 9, 13, 7]
    values = sorted(x + y)
    ranks = {}
    for value in set(values):
        first = values.index(value) + 1
        last = len(values) - values[::-1].index(value)
        ranks[value] = (first + last) / 2
    n1, n2 = len(x), len(y)
    u = sum(ranks[value] for value in x) - n1 * (n1 + 1) / 2
    counts = [values.count(value) for value in set(values)]
    n = n1 + n2
    variance = n1 * n2 / 12 * ((n + 1) - sum(t ** 3 - t for t in counts) / (n * (n - 1)))
    z = (abs(u - n1 * n2 / 2) - 0.5) / math.sqrt(variance)
    p = math.erfc(z / math.sqrt(2))
    test = mann_whitney(x, y)
    assert test.u == u
    assert test.p == pytest.approx(p, rel=1e-9)
    assert 0.001 < test.p < 0.01


def test_mann_whitney_all_tied_and_empty():
    assert mann_whitney([5, 5], [5, 5, 5]).p == 1.0
    with pytest.raises(ValueError):
        mann_whitney([], [1])


def test_wilson_and_bootstrap():
    # Wilson at 0 of 10: [0, z^2 / (n + z^2)] = [0, 3.8415 / 13.8415].
    interval = wilson_ci(0, 10)
    assert interval.low == 0.0 and interval.high == pytest.approx(0.2775, abs=1e-4)
    assert wilson_ci(10, 10).high == 1.0 and wilson_ci(10, 10).low == pytest.approx(0.7225,
                                                                                    abs=1e-4)
    boot = bootstrap_ci(range(20), seed=1)
    assert boot.mean == 9.5 and boot.low < 9.5 < boot.high
    assert bootstrap_ci(range(20), seed=1) == boot
    assert format_p(1e-12) == '< 1e-10' and format_p(0.0314) == '0.031'


# --- generators ---------------------------------------------------------------------------

def _reachable_cells(grid):
    seen = {grid.start}
    frontier = deque([grid.start])
    while frontier:
        row, col = frontier.popleft()
        for d_row, d_col in ((0, 1), (0, -1), (1, 0), (-1, 0)):
            cell = (row + d_row, col + d_col)
            if cell not in seen and grid.is_free(cell):
                seen.add(cell)
                frontier.append(cell)
    return seen


@pytest.mark.parametrize('width, height, density, seed', [
    (12, 12, 0.2, 1), (50, 50, 0.2, 7), (31, 17, 0.35, 2), (10, 6, 0.6, 3), (25, 25, 0.5, 4),
    (9, 9, 0.0, 0), (2, 2, 0.25, 5)])
def test_random_map_is_connected_seeded_and_dense_as_asked(width, height, density, seed):
    spec = f'random:{width}x{height}:{density}:{seed}'
    grid = load_scene(spec)
    assert grid.name == spec
    assert (grid.rows, grid.cols) == (height, width)
    assert grid.start == (0, 0) and grid.goal == (height - 1, width - 1)
    assert grid.goal in _reachable_cells(grid)  # connected, by BFS
    assert int(grid.blocked.sum()) == round(density * width * height)
    assert abs(grid.blocked.mean() - density) <= 1 / (width * height)  # within a cell
    again = generate(spec)
    assert np.array_equal(grid.blocked, again.blocked)


def test_random_map_seeds_differ_and_repair_keeps_the_count():
    first = random_map(30, 30, 0.2, 1)
    assert not np.array_equal(first.blocked, random_map(30, 30, 0.2, 2).blocked)
    # At 0.55 almost no draw connects, so the repair runs: the count is still exact.
    dense = random_map(20, 20, 0.55, 9)
    assert dense.goal in _reachable_cells(dense) and int(dense.blocked.sum()) == 220


@pytest.mark.parametrize('width, height, seed', [(25, 25, 3), (12, 12, 1), (13, 9, 2),
                                                 (2, 2, 0), (40, 31, 5)])
def test_maze_is_perfect_and_seeded(width, height, seed):
    spec = f'maze:{width}x{height}:{seed}'
    grid = load_scene(spec)
    assert grid.name == spec and (grid.rows, grid.cols) == (height, width)
    rooms_r, rooms_c = math.ceil(height / 2), math.ceil(width / 2)
    assert grid.start == (0, 0) and grid.goal == (2 * (rooms_r - 1), 2 * (rooms_c - 1))
    free = {(r, c) for r in range(height) for c in range(width) if not grid.blocked[r, c]}
    assert _reachable_cells(grid) == free  # every free cell connected
    edges = sum(1 for r, c in free for cell in ((r + 1, c), (r, c + 1)) if cell in free)
    assert edges == len(free) - 1  # a tree: exactly one path between any two cells
    assert all(grid.blocked[r, c] for r in range(1, height, 2) for c in range(1, width, 2))
    assert all(not grid.blocked[r, c] for r in range(0, height, 2) for c in range(0, width, 2)
               if r < 2 * rooms_r - 1 and c < 2 * rooms_c - 1)
    assert np.array_equal(grid.blocked, maze(width, height, seed).blocked)
    if width > 2:
        assert not np.array_equal(grid.blocked, maze(width, height, seed + 1).blocked)


@pytest.mark.parametrize('spec, words', [
    ('random:50x50:0.2', 'random:WxH:DENSITY:SEED'), ('random:5x5:1.5:1', '[0, 1)'),
    ('random:10x10:0.95:1', 'no room'), ('maze:1x5:3', 'at least 2'),
    ('maze:axb:1', 'maze:WxH:SEED'), ('maze:5x5:-1', 'maze:WxH:SEED'),
    ('random:3000x3000:0.1:1', 'at most')])
def test_bad_specs_raise_scene_error(spec, words):
    with pytest.raises(SceneError) as error:
        load_scene(spec)
    assert words in str(error.value) and spec in str(error.value)


def test_experiment_accepts_a_generated_scene(capsys):
    from aeq_ros.experiment import main
    assert main(['--scene', 'maze:9x9:1', '--seeds', '2', '--algorithms', 'aeq,dyna_aeq']) == 0
    assert 'maze:9x9:1: 9 x 9' in capsys.readouterr().out


# --- Dyna-AEQ learns only from transitions it experienced ----------------------------------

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
    for state, action in zip(*np.nonzero(trainer.model_terminal >= 0)):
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
    first = Trainer(grid, config)
    first.train()
    read = _read_cells(first)
    unread = [(r, c) for r in range(grid.rows) for c in range(grid.cols) if (r, c) not in read]
    assert len(unread) > 0.3 * grid.rows * grid.cols, 'the test needs cells left unexplored'
    # Another map: every cell the agent never tried flipped (free <-> occupied).
    flipped = grid.blocked.copy()
    for cell in unread:
        flipped[cell] = not flipped[cell]
    second = Trainer(Grid(flipped, grid.start, grid.goal, 'flipped'), config)
    second.train()
    assert np.array_equal(first.q, second.q)
    for name in ('model_next', 'model_reward', 'model_terminal', 'seen_pairs'):
        assert np.array_equal(getattr(first, name), getattr(second, name))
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
    third = Trainer(Grid(changed, grid.start, grid.goal, 'changed'), config)
    third.train()
    assert not np.array_equal(first.q, third.q)
    assert first.q.shape[1] == N_ACTIONS
