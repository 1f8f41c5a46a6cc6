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

"""The goal-rooted tree: least costs from moved starts, repairs, blindness, determinism."""

from aeq_ros.core.learning.goal_tree import CERTAIN, GoalTree, MORE, move_values, UNREACHABLE
from aeq_ros.core.maps.environment import step_cost
from aeq_ros.core.maps.generators import generate
from aeq_ros.core.maps.grid import Grid, MAX_COST, MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from aeq_ros.core.maps.planning_grid import inflation_costs, squared_distances
from aeq_ros.core.maps.search import least_cost_path
from hypothesis import given, HealthCheck, settings, strategies
import numpy as np
import pytest

MULTIPLIER = 2.0
RELATIVE = 1e-9
MAPS = ('random:30x24:0.25:3', 'maze:21x17:5', 'office:90x60:1')


def travel_of(costs):
    """Return the travel costs as Trainer.travel forms them (trainer_arrays.travel_costs)."""
    return None if costs is None else MULTIPLIER * costs.astype(np.float64) / MAX_COST


def cost_kind(kind, blocked, rng):
    """Return no costs, random uint8 costs or nav2's inflation costs of the map."""
    if kind == 'none':
        return None
    if kind == 'random':
        return rng.integers(0, MAX_COST + 1, blocked.shape).astype(np.uint8)
    return inflation_costs(squared_distances(blocked), 0.05, 0.0, 0.55, 3.0)


def dijkstra(blocked, costs, moves, start, goal):
    """Return the least cost by search.least_cost_path, inf when there is no path."""
    found = least_cost_path(Grid(blocked, start, goal, 'test', costs), moves, travel_of(costs))
    return np.inf if found is None else found[0]


def free_cells(blocked, rng, count):
    """Return ``count`` free cells drawn at random, as (row, col) tuples."""
    free = np.argwhere(~blocked)
    return [tuple(int(value) for value in free[index])
            for index in rng.choice(len(free), size=count)]


def assert_valid_path(tree, blocked, costs, start):
    """Check that the path leads to the goal by legal moves and costs what the tree says."""
    path = tree.path(start)
    assert path.dtype == np.int32 and tuple(path[0]) == start and tuple(path[-1]) == tree.goal
    travel = np.zeros((1, 1)) if costs is None else travel_of(costs)
    total = 0.0
    for (row, col), (next_row, next_col) in zip(path[:-1], path[1:]):
        moves = [move for move in range(tree.moves)
                 if step_cost(blocked, travel, row, col, move, -1, -1)[:2] ==
                 (next_row, next_col)]
        assert moves, f'no legal move from {(row, col)} to {(next_row, next_col)}'
        total += step_cost(blocked, travel, row, col, moves[0], -1, -1)[2]
    assert total == pytest.approx(tree.cost(start), rel=RELATIVE, abs=1e-12)


def assert_same_arrays(first, second):
    for name, one, other in zip(first.arrays._fields, first.arrays, second.arrays):
        assert np.array_equal(one, other), name


@pytest.mark.parametrize('spec', MAPS)
@pytest.mark.parametrize('moves', [4, 8])
@pytest.mark.parametrize('kind', ['none', 'random', 'inflation'])
def test_moved_starts_get_dijkstras_least_cost_and_a_valid_path(spec, moves, kind):
    grid = generate(spec)
    rng = np.random.default_rng(7)
    costs = cost_kind(kind, grid.blocked, rng)
    tree = GoalTree(grid.blocked, costs, MULTIPLIER, moves, grid.goal)
    for start in [grid.start] + free_cells(grid.blocked, rng, 5):
        assert tree.plan(start) == CERTAIN
        expected = dijkstra(grid.blocked, costs, moves, start, grid.goal)
        assert tree.cost(start) == pytest.approx(expected, rel=RELATIVE, abs=1e-12)
        assert_valid_path(tree, grid.blocked, costs, start)
    assert tree.nbytes <= 48 * grid.blocked.size


def changed_map(blocked, costs, path, rng):
    """Block, free, raise and lower cells at random, some on ``path``; the goal stays free."""
    blocked, costs = blocked.copy(), None if costs is None else costs.copy()
    cells = blocked.size
    flat = blocked.reshape(-1)
    on_path = path[1:-1, 0] * blocked.shape[1] + path[1:-1, 1]
    for cell in np.concatenate([rng.choice(cells, 6), rng.choice(on_path, min(2, len(on_path)))
                                if len(on_path) else np.zeros(0, dtype=np.int64)]):
        flat[cell] = not flat[cell]
    if costs is not None:
        changed = np.concatenate([rng.choice(cells, 20), rng.choice(on_path, len(on_path) // 2)
                                  if len(on_path) else np.zeros(0, dtype=np.int64)])
        costs.reshape(-1)[changed] = rng.integers(0, MAX_COST + 1, len(changed))
    return blocked, costs


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=strategies.integers(0, 2 ** 32 - 1))
def test_a_repaired_tree_answers_as_a_fresh_one(seed):
    rng = np.random.default_rng(seed)
    moves = int(rng.choice([4, 8]))
    grid = generate(f'random:{int(rng.integers(8, 25))}x{int(rng.integers(8, 25))}:0.2:'
                    f'{int(rng.integers(1000))}')
    blocked = grid.blocked
    costs = cost_kind(str(rng.choice(['none', 'random', 'inflation'])), blocked, rng)
    tree = GoalTree(blocked, costs, MULTIPLIER, moves, grid.goal)
    starts = [grid.start] + free_cells(blocked, rng, 2)
    for start in starts:
        tree.plan(start)
    for _ in range(2):
        blocked, costs = changed_map(blocked, costs, tree.path(grid.start) if
                                     tree.cost(grid.start) < np.inf else
                                     np.zeros((0, 2), dtype=np.int32), rng)
        blocked[grid.goal] = False
        summary = tree.update_map(blocked, costs)
        fresh = GoalTree(blocked, costs, MULTIPLIER, moves, grid.goal)
        for start in starts + [tuple(cell) for cell in free_cells(blocked, rng, 2)]:
            status = tree.plan(start)
            assert status == fresh.plan(start)
            assert tree.cost(start) == pytest.approx(fresh.cost(start), rel=RELATIVE,
                                                     abs=1e-12), summary
            assert tree.cost(start) == pytest.approx(
                dijkstra(blocked, costs, moves, start, grid.goal), rel=RELATIVE, abs=1e-12)
            if status == CERTAIN:
                assert_valid_path(tree, blocked, costs, start)


def test_a_box_on_the_path_drops_only_the_cells_behind_it():
    grid = generate('office:90x60:1')
    tree = GoalTree(grid.blocked, None, 0.0, 8, grid.goal)
    tree.plan(grid.start)
    path = tree.path(grid.start)
    blocked = grid.blocked.copy()
    row, col = path[len(path) // 2]
    blocked[row - 1:row + 2, col - 1:col + 2] = True
    blocked[grid.goal] = blocked[grid.start] = False
    before = tree.cells_made_certain
    summary = tree.update_map(blocked, None)
    assert summary.dearer_cells > 0 and summary.cheaper_cells == 0 and not summary.rebuilt
    assert summary.threshold == np.inf and 0 < summary.dropped and summary.kept > 0
    assert tree.plan(grid.start) == CERTAIN
    assert tree.cost(grid.start) == pytest.approx(
        dijkstra(blocked, None, 8, grid.start, grid.goal), rel=RELATIVE)
    fresh = GoalTree(blocked, None, 0.0, 8, grid.goal)
    fresh.plan(grid.start)
    # What was kept is not learned again: far fewer cells made certain than from nothing.
    assert tree.cells_made_certain - before < fresh.cells_made_certain / 2


def touched(tree):
    """Return the cells a tried move may have read: the certain cells and their neighbours."""
    certain = (tree.arrays.state == 2).reshape(tree.shape)
    padded = np.pad(certain, 1)
    near = np.zeros_like(certain)
    for d_row in (-1, 0, 1):
        for d_col in (-1, 0, 1):
            near |= padded[1 + d_row:1 + d_row + certain.shape[0],
                           1 + d_col:1 + d_col + certain.shape[1]]
    return near


@pytest.mark.parametrize('moves', [4, 8])
def test_cells_no_tried_move_touched_change_nothing(moves):
    grid = generate('random:40x30:0.2:9')
    rng = np.random.default_rng(3)
    costs = cost_kind('random', grid.blocked, rng)
    tree = GoalTree(grid.blocked, costs, MULTIPLIER, moves, grid.goal)
    starts = [cell for cell in [(20, 30), (26, 25), (15, 38), (18, 33)]
              if not grid.blocked[cell]]
    for start in starts:
        assert tree.plan(start) == CERTAIN
    away = ~touched(tree)
    assert away.sum() > 100  # the test means something only if much was never reached
    blocked, other_costs = grid.blocked.copy(), costs.copy()
    blocked[away] = rng.random(int(away.sum())) < 0.5
    other_costs[away] = rng.integers(0, MAX_COST + 1, int(away.sum()))
    other = GoalTree(blocked, other_costs, MULTIPLIER, moves, grid.goal)
    for start in starts:
        assert other.plan(start) == CERTAIN
        assert np.array_equal(other.path(start), tree.path(start))
    for name in ('cost_to_goal', 'toward', 'state', 'heap', 'key'):
        assert np.array_equal(getattr(other.arrays, name), getattr(tree.arrays, name)), name
    assert other.moves_tried == tree.moves_tried


def run_requests(seed):
    """Play a fixed sequence of requests and map changes; return the tree."""
    rng = np.random.default_rng(seed)
    grid = generate('random:30x30:0.2:4')
    costs = cost_kind('inflation', grid.blocked, rng)
    tree = GoalTree(grid.blocked, costs, MULTIPLIER, 8, grid.goal)
    blocked = grid.blocked
    for _ in range(3):
        for start in free_cells(blocked, rng, 3):
            tree.plan(start)
        blocked, costs = changed_map(blocked, costs, tree.path(grid.start), rng)
        blocked[grid.goal] = False
        tree.update_map(blocked, costs)
    return tree


def test_the_same_requests_give_bit_identical_arrays():
    assert_same_arrays(run_requests(11), run_requests(11))


def test_a_walled_in_start_is_unreachable_until_the_wall_goes():
    blocked = np.zeros((12, 15), dtype=np.bool_)
    blocked[3:8, 3] = blocked[3:8, 7] = blocked[3, 3:8] = blocked[7, 3:8] = True
    start, goal = (5, 5), (11, 14)
    for moves in (4, 8):
        tree = GoalTree(blocked, None, 0.0, moves, goal)
        assert tree.plan(start) == UNREACHABLE and tree.cost(start) == np.inf
        assert tree.path(start).shape == (0, 2)
        assert tree.plan((4, 4), 1) == UNREACHABLE  # everything reachable is certain now
        freed = blocked.copy()
        freed[5, 7] = False
        summary = tree.update_map(freed, None)
        assert summary.changed_cells == 1 and summary.cheaper_cells == 1
        assert tree.plan(start) == CERTAIN
        assert tree.cost(start) == pytest.approx(dijkstra(freed, None, moves, start, goal),
                                                 rel=RELATIVE)
        assert_valid_path(tree, freed, None, start)


def test_a_blocked_goal_rebuilds_and_a_freed_one_is_found_again():
    grid = generate('random:20x20:0.2:2')
    tree = GoalTree(grid.blocked, None, 0.0, 8, grid.goal)
    tree.plan(grid.start)
    blocked = grid.blocked.copy()
    blocked[grid.goal] = True
    summary = tree.update_map(blocked, None)
    assert summary.rebuilt and summary.kept == 0 and tree.plan(grid.start) == UNREACHABLE
    tree.update_map(grid.blocked, None)
    assert tree.plan(grid.start) == CERTAIN
    assert tree.cost(grid.start) == pytest.approx(
        dijkstra(grid.blocked, None, 8, grid.start, grid.goal), rel=RELATIVE)


def test_start_at_the_goal_on_the_border_and_blocked():
    grid = generate('random:20x16:0.2:5')
    tree = GoalTree(grid.blocked, None, 0.0, 8, grid.goal)
    assert tree.plan(grid.goal) == CERTAIN and tree.cost(grid.goal) == 0.0
    assert tree.path(grid.goal).tolist() == [list(grid.goal)]
    border = next(cell for cell in [(0, col) for col in range(20)] if not grid.blocked[cell])
    assert tree.plan(border) == CERTAIN
    assert tree.cost(border) == pytest.approx(dijkstra(grid.blocked, None, 8, border,
                                                       grid.goal), rel=RELATIVE)
    wall = tuple(int(value) for value in np.argwhere(grid.blocked)[0])
    assert tree.plan(wall) == UNREACHABLE
    with pytest.raises(ValueError, match='off the map'):
        tree.plan((16, 0))
    with pytest.raises(ValueError, match='shape'):
        tree.update_map(np.zeros((3, 3), dtype=np.bool_), None)


@pytest.mark.parametrize('budget', [1, 7])
def test_budgeted_calls_equal_one_unbudgeted_call(budget):
    grid = generate('maze:15x15:2')
    costs = cost_kind('random', grid.blocked, np.random.default_rng(1))
    whole = GoalTree(grid.blocked, costs, MULTIPLIER, 8, grid.goal)
    pieces = GoalTree(grid.blocked, costs, MULTIPLIER, 8, grid.goal)
    for start in [grid.start] + free_cells(grid.blocked, np.random.default_rng(4), 2):
        assert whole.plan(start) == CERTAIN
        calls = 1
        while pieces.plan(start, budget) == MORE:
            calls += 1
        assert calls > 1 or start != grid.start
    assert_same_arrays(whole, pieces)


def test_move_values_of_the_tree_moves_are_the_values_of_the_cells():
    grid = generate('random:20x20:0.2:6')
    costs = cost_kind('random', grid.blocked, np.random.default_rng(2))
    tree = GoalTree(grid.blocked, costs, MULTIPLIER, 8, grid.goal)
    tree.plan(grid.start)
    q_values = np.zeros((grid.blocked.size, 8))
    move_values(tree, 100.0, q_values)
    cols = grid.blocked.shape[1]
    state, toward = tree.arrays.state, tree.arrays.toward
    for row, col in tree.path(grid.start)[:-1]:
        cell = row * cols + col
        value = 100.0 - tree.cost((row, col))
        assert q_values[cell, toward[cell]] == pytest.approx(value, rel=1e-12)
        for move, (d_row, d_col) in enumerate(zip(MOVE_ROW_OFFSETS, MOVE_COL_OFFSETS)):
            inside = 0 <= row + d_row < grid.blocked.shape[0] and 0 <= col + d_col < cols
            if inside and state[(row + d_row) * cols + col + d_col] == 2:  # a tried move
                assert q_values[cell, move] <= value + 1e-9
