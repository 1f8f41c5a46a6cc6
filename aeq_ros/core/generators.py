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
Seeded benchmark maps, usable wherever a scene name is: ``random:...`` and ``maze:...`` specs.

Syntax (W is the width in columns, H the height in rows, both at least 2; SEED an integer
from 0; the spec is also the name of the Grid returned):

``random:WxH:DENSITY:SEED``
    An H x W grid with ``round(DENSITY * W * H)`` occupied cells (so the obstacle fraction is
    DENSITY to within half a cell), DENSITY in [0, 1). The start is the top-left cell (row 0,
    column 0) and the goal the bottom-right cell (row H - 1, column W - 1); both are always
    free. The obstacles are the first cells of a random permutation of the other cells, drawn
    by ``numpy.random.default_rng(SEED)``; if the goal cannot be reached, a new permutation is
    drawn, up to 100 draws in all. If none of them connects, the last draw is repaired: the
    obstacles on a path from start to goal crossing the fewest obstacles are moved to random
    free cells off that path, which keeps both the count and the connection. Example:
    ``random:50x50:0.2:7``.

``maze:WxH:SEED``
    A perfect maze (exactly one path between any two free cells) on an H x W grid, carved by
    the recursive backtracker (depth-first search with a random neighbour order from
    ``numpy.random.default_rng(SEED)``). The maze's rooms are the cells with an even row and an
    even column, ``ceil(H / 2)`` rows by ``ceil(W / 2)`` columns of them; the cells between two
    rooms are walls unless the carving opened them; cells with an odd row and an odd column are
    always walls. The map border is the maze's outer wall (a move off the map leaves the agent
    in place, READING 4), so when W (or H) is even the last column (row) is solid wall. The
    start is the top-left room (0, 0), the goal the bottom-right room
    (2 * (ceil(H / 2) - 1), 2 * (ceil(W / 2) - 1)). Example: ``maze:25x25:3`` has 13 x 13 rooms.
"""

import math
import re
from typing import Optional, Tuple

from aeq_ros.core.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Grid, SceneError
from aeq_ros.core.search import fewest_obstacles_path, reachable
import numpy as np

RANDOM_PREFIX = 'random:'
MAZE_PREFIX = 'maze:'
MAX_DRAWS = 100
MAX_CELLS = 4_000_000
# The four moves between rooms, in the actions' order (the maze depends on it).
ROOM_STEPS = tuple(zip(ACTION_ROW_OFFSETS.tolist(), ACTION_COL_OFFSETS.tolist()))
_SIZE = r'(\d+)x(\d+)'
_RANDOM = re.compile(r'random:' + _SIZE + r':([0-9]*\.?[0-9]+(?:[eE][-+]?\d+)?):(\d+)')
_MAZE = re.compile(r'maze:' + _SIZE + r':(\d+)')
RANDOM_SYNTAX = 'random:WxH:DENSITY:SEED (e.g. random:50x50:0.2:7)'
MAZE_SYNTAX = 'maze:WxH:SEED (e.g. maze:25x25:3)'


def is_generated(spec: str) -> bool:
    """Whether a scene name is a generator spec (``random:...`` or ``maze:...``)."""
    return spec.startswith(RANDOM_PREFIX) or spec.startswith(MAZE_PREFIX)


def generate(spec: str) -> Grid:
    """Build the Grid a ``random:`` or ``maze:`` spec describes; raise SceneError if it is bad."""
    if spec.startswith(RANDOM_PREFIX):
        match = _RANDOM.fullmatch(spec)
        if not match:
            raise SceneError(f'a random map is written {RANDOM_SYNTAX}', spec)
        width, height = _size(spec, match.group(1), match.group(2))
        return random_map(width, height, float(match.group(3)), int(match.group(4)), spec)
    if spec.startswith(MAZE_PREFIX):
        match = _MAZE.fullmatch(spec)
        if not match:
            raise SceneError(f'a maze is written {MAZE_SYNTAX}', spec)
        width, height = _size(spec, match.group(1), match.group(2))
        return maze(width, height, int(match.group(3)), spec)
    raise SceneError(f'not a generated map: write {RANDOM_SYNTAX} or {MAZE_SYNTAX}', spec)


def _size(spec: str, width_text: str, height_text: str) -> Tuple[int, int]:
    width, height = int(width_text), int(height_text)
    if width < 2 or height < 2:
        raise SceneError(f'width and height must be at least 2, got {width}x{height}', spec)
    if width * height > MAX_CELLS:
        raise SceneError(f'at most {MAX_CELLS} cells, got {width}x{height} = '
                         f'{width * height}', spec)
    return width, height


def random_map(width: int, height: int, density: float, seed: int,
               name: Optional[str] = None) -> Grid:
    """
    Draw random obstacles at ``density`` with start top-left and goal bottom-right, connected.

    See the module docstring for the exact rule; ``name`` defaults to the spec.
    """
    name = name or f'random:{width}x{height}:{density:g}:{seed}'
    if not 0.0 <= density < 1.0:
        raise SceneError(f'the density must be in [0, 1), got {density:g}', name)
    cells = width * height
    count = int(round(density * cells))
    start, goal = (0, 0), (height - 1, width - 1)
    # A repaired map keeps a free path of at least W + H - 1 cells.
    if count > cells - (width + height - 1):
        raise SceneError(f'density {density:g} leaves no room for a path: {count} obstacles '
                         f'in {cells} cells, at most {cells - (width + height - 1)}', name)
    rng = np.random.default_rng(seed)
    others = np.arange(1, cells - 1, dtype=np.int64)  # every cell but the start and the goal
    blocked = np.zeros(cells, dtype=np.bool_)
    for _ in range(MAX_DRAWS):
        blocked[:] = False
        blocked[rng.permutation(others)[:count]] = True
        grid = Grid(blocked.reshape(height, width), start, goal, name)
        if reachable(grid):
            return grid
    return Grid(_repair(blocked.reshape(height, width), start, goal, rng), start, goal, name)


def _repair(blocked: np.ndarray, start: Tuple[int, int], goal: Tuple[int, int],
            rng: np.random.Generator) -> np.ndarray:
    """Clear a fewest-obstacles path and put its obstacles on random free cells off it."""
    blocked = blocked.copy()
    path = fewest_obstacles_path(blocked, start, goal)
    on_path = np.zeros_like(blocked)
    for cell in path:
        on_path[cell] = True
    moved = int(np.count_nonzero(blocked & on_path))
    blocked[on_path] = False
    candidates = np.flatnonzero(~blocked & ~on_path)
    chosen = rng.choice(candidates, size=moved, replace=False)
    blocked.reshape(-1)[chosen] = True
    return blocked


def maze(width: int, height: int, seed: int, name: Optional[str] = None) -> Grid:
    """
    Carve a perfect maze by the recursive backtracker (an explicit stack, no recursion limit).

    See the module docstring for how W and H map to rooms and walls.
    """
    name = name or f'maze:{width}x{height}:{seed}'
    room_rows, room_cols = math.ceil(height / 2), math.ceil(width / 2)
    blocked = np.ones((height, width), dtype=np.bool_)
    rng = np.random.default_rng(seed)
    seen = np.zeros((room_rows, room_cols), dtype=np.bool_)
    seen[0, 0] = True
    blocked[0, 0] = False
    stack = [(0, 0)]
    while stack:
        row, col = stack[-1]
        options = [(row + d_row, col + d_col) for d_row, d_col in ROOM_STEPS
                   if 0 <= row + d_row < room_rows and 0 <= col + d_col < room_cols
                   and not seen[row + d_row, col + d_col]]
        if not options:
            stack.pop()
            continue
        n_row, n_col = options[int(rng.integers(len(options)))]
        seen[n_row, n_col] = True
        blocked[row + n_row, col + n_col] = False  # the wall between the two rooms
        blocked[2 * n_row, 2 * n_col] = False
        stack.append((n_row, n_col))
    return Grid(blocked, (0, 0), (2 * (room_rows - 1), 2 * (room_cols - 1)), name)
