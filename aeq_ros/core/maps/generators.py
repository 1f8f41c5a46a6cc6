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

``office:WxH:SEED``
    An office floor drawn for 0.05 m cells: outer walls 4 cells thick, bands of rooms (80 cells
    deep, 60 to 120 wide) on both sides of corridors 36 cells wide, walls 3 cells thick, one
    door of 18 cells (0.9 m) from each room to its corridor and, for a third of the rooms,
    one to the next room; corridors at both ends join every corridor; desks (20 x 12) in about
    half the rooms. Widths and doors come from ``numpy.random.default_rng(SEED)``. Start and
    goal are the free cells nearest the top-left and bottom-right corners. Example:
    ``office:420x300:1`` (21 x 15 m).

``aisles:WxH:SEED``
    A warehouse drawn for 0.03 m cells: outer walls 4 cells thick, racks 34 cells deep (1 m)
    in columns with aisles of 80 cells (2.4 m) between them, each column cut into racks of
    250 to 450 cells with cross-aisles of 80 cells, and open dock areas of 150 cells at the top
    and bottom. Lengths come from ``numpy.random.default_rng(SEED)``; start and goal as for
    an office. Example: ``aisles:1006x1674:1`` (30 x 50 m, 1.3 million free cells).
"""

import math
import re
from typing import Optional, Tuple

from aeq_ros.core.maps.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Grid, SceneError
from aeq_ros.core.maps.search import fewest_obstacles_path, reachable
import numpy as np

RANDOM_PREFIX = 'random:'
MAZE_PREFIX = 'maze:'
OFFICE_PREFIX = 'office:'
AISLES_PREFIX = 'aisles:'
MAX_DRAWS = 100
MAX_CELLS = 4_000_000
# The four moves between rooms, in the actions' order (the maze depends on it).
ROOM_STEPS = tuple(zip(ACTION_ROW_OFFSETS.tolist(), ACTION_COL_OFFSETS.tolist()))
_SIZE = r'(\d+)x(\d+)'
_RANDOM = re.compile(r'random:' + _SIZE + r':([0-9]*\.?[0-9]+(?:[eE][-+]?\d+)?):(\d+)')
_MAZE = re.compile(r'maze:' + _SIZE + r':(\d+)')
_DRAWN = re.compile(r'(office|aisles):' + _SIZE + r':(\d+)')
RANDOM_SYNTAX = 'random:WxH:DENSITY:SEED (e.g. random:50x50:0.2:7)'
MAZE_SYNTAX = 'maze:WxH:SEED (e.g. maze:25x25:3)'
DRAWN_SYNTAX = 'office:WxH:SEED or aisles:WxH:SEED (e.g. office:420x300:1)'
# Office and warehouse measures, in cells (see the module docstring).
OUTER_WALL, WALL, DOOR, CORRIDOR, ROOM_DEPTH = 4, 3, 18, 36, 80
RACK_DEPTH, AISLE, DOCK, RACK_LENGTHS = 34, 80, 150, (250, 450)


def is_generated(spec: str) -> bool:
    """Whether a scene name is a generator spec (``random:``, ``maze:``, ``office:``, ...)."""
    return spec.startswith((RANDOM_PREFIX, MAZE_PREFIX, OFFICE_PREFIX, AISLES_PREFIX))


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
    if spec.startswith((OFFICE_PREFIX, AISLES_PREFIX)):
        match = _DRAWN.fullmatch(spec)
        if not match:
            raise SceneError(f'a drawn map is written {DRAWN_SYNTAX}', spec)
        width, height = _size(spec, match.group(2), match.group(3))
        draw = office if match.group(1) == 'office' else aisles
        return draw(width, height, int(match.group(4)), spec)
    raise SceneError(f'not a generated map: write {RANDOM_SYNTAX}, {MAZE_SYNTAX} or '
                     f'{DRAWN_SYNTAX}', spec)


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


def office(width: int, height: int, seed: int, name: Optional[str] = None) -> Grid:
    """Draw an office floor of rooms, doors and corridors (see the module docstring)."""
    name = name or f'office:{width}x{height}:{seed}'
    rng = np.random.default_rng(seed)
    blocked = _walled(height, width)
    left, right = OUTER_WALL + CORRIDOR, width - OUTER_WALL - CORRIDOR
    top = OUTER_WALL + WALL  # the first band's rooms begin below a wall
    while top + 2 * ROOM_DEPTH + CORRIDOR + 3 * WALL <= height - OUTER_WALL:
        # Rooms above the corridor (doors in their bottom wall), then rooms below it.
        corridor = top + ROOM_DEPTH + WALL
        _rooms(blocked, rng, top, top + ROOM_DEPTH, left, right, top + ROOM_DEPTH)
        below = corridor + CORRIDOR + WALL
        _rooms(blocked, rng, below, below + ROOM_DEPTH, left, right, corridor + CORRIDOR)
        top = below + ROOM_DEPTH + WALL
    return _endpoints(blocked, name)


def _rooms(blocked: np.ndarray, rng: np.random.Generator, top: int, bottom: int, left: int,
           right: int, door_row: int) -> None:
    """Wall in rooms over rows top..bottom, each with a door in the wall at ``door_row``."""
    blocked[top - WALL:top, left:right] = True
    blocked[bottom:bottom + WALL, left:right] = True
    room_left = left
    while room_left < right:
        room_right = room_left + int(rng.integers(60, 121))
        if room_right > right - 60:  # too little left for another room: this one takes it
            room_right = right
        blocked[top:bottom, room_left:room_left + WALL] = True  # its left wall
        door = int(rng.integers(room_left + WALL + 2, room_right - DOOR - 2))
        blocked[door_row:door_row + WALL, door:door + DOOR] = False
        if rng.random() < 1 / 3 and room_left > left:  # a door to the room on the left
            through = int(rng.integers(top + 2, bottom - DOOR - 2))
            blocked[through:through + DOOR, room_left:room_left + WALL] = False
        if rng.random() < 0.5:  # a desk, in the half away from the door
            desk_row = top + 15 if door_row >= bottom else bottom - 27
            desk_col = int(rng.integers(room_left + WALL + 5, room_right - 25))
            blocked[desk_row:desk_row + 12, desk_col:desk_col + 20] = True
        room_left = room_right
    blocked[top:bottom, right - WALL:right] = True  # the band's last wall


def aisles(width: int, height: int, seed: int, name: Optional[str] = None) -> Grid:
    """Draw a warehouse of rack columns and the ways between them, as the module docstring says."""
    name = name or f'aisles:{width}x{height}:{seed}'
    rng = np.random.default_rng(seed)
    blocked = _walled(height, width)
    col = OUTER_WALL + AISLE
    while col + RACK_DEPTH <= width - OUTER_WALL - AISLE:
        row = OUTER_WALL + DOCK
        while row < height - OUTER_WALL - DOCK:
            length = int(rng.integers(RACK_LENGTHS[0], RACK_LENGTHS[1] + 1))
            end = min(row + length, height - OUTER_WALL - DOCK)
            blocked[row:end, col:col + RACK_DEPTH] = True
            row = end + AISLE
        col += RACK_DEPTH + AISLE
    return _endpoints(blocked, name)


def _walled(height: int, width: int) -> np.ndarray:
    blocked = np.zeros((height, width), dtype=np.bool_)
    blocked[:OUTER_WALL, :] = blocked[-OUTER_WALL:, :] = True
    blocked[:, :OUTER_WALL] = blocked[:, -OUTER_WALL:] = True
    return blocked


def _endpoints(blocked: np.ndarray, name: str) -> Grid:
    """Return the grid with start and goal the free cells nearest its top-left and bottom-right."""
    free = np.argwhere(~blocked)
    if free.size == 0:
        raise SceneError('too small for a room or an aisle', name)
    rows, cols = blocked.shape
    start = free[np.argmin(free.sum(axis=1))]
    goal = free[np.argmin((rows - 1 - free[:, 0]) + (cols - 1 - free[:, 1]))]
    return Grid(blocked, (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1])), name)
