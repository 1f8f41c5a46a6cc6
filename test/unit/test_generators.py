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

"""Generated maps: connected, seeded, as dense as asked; perfect mazes; bad specs named."""

from collections import deque
import math

from aeq_ros.core.maps.generators import generate, maze, random_map
from aeq_ros.core.maps.grid import SceneError
from aeq_ros.core.maps.scenes import load_scene
import numpy as np
import pytest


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


@pytest.mark.parametrize('spec', ['office:420x300:1', 'office:300x500:7', 'aisles:400x700:2'])
def test_offices_and_warehouses_are_seeded_and_connected(spec):
    grid = load_scene(spec)
    assert grid.name == spec and np.array_equal(grid.blocked, load_scene(spec).blocked)
    assert not grid.blocked[grid.start] and not grid.blocked[grid.goal]
    assert grid.blocked[:4].all() and grid.blocked[:, -4:].all()  # the outer walls
    seen = np.zeros_like(grid.blocked)
    seen[grid.start] = True
    frontier = deque([grid.start])
    while frontier:  # every free cell is reachable from the start: doors join every room
        row, col = frontier.popleft()
        for d_row, d_col in ((0, 1), (1, 0), (0, -1), (-1, 0)):
            cell = (row + d_row, col + d_col)
            if not grid.blocked[cell] and not seen[cell]:
                seen[cell] = True
                frontier.append(cell)
    assert seen[grid.goal]
    other = spec.rsplit(':', 1)[0] + ':' + str(int(spec.rsplit(':', 1)[1]) + 1)
    assert not np.array_equal(grid.blocked, load_scene(other).blocked)


@pytest.mark.parametrize('spec, words', [
    ('random:50x50:0.2', 'random:WxH:DENSITY:SEED'), ('office:50x50', 'office:WxH:SEED'),
    ('random:5x5:1.5:1', '[0, 1)'),
    ('random:10x10:0.95:1', 'no room'), ('maze:1x5:3', 'at least 2'),
    ('maze:axb:1', 'maze:WxH:SEED'), ('maze:5x5:-1', 'maze:WxH:SEED'),
    ('random:3000x3000:0.1:1', 'at most')])
def test_bad_specs_raise_scene_error(spec, words):
    with pytest.raises(SceneError) as error:
        load_scene(spec)
    assert words in str(error.value) and spec in str(error.value)
