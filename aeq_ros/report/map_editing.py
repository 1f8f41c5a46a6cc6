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

"""Maps whose obstacles move, for the re-convergence runs: the map before and after."""

from typing import List, Optional, Sequence, Tuple

from aeq_ros.core.maps.grid import Cell, Grid

from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import shortest_path, shortest_path_length
import numpy as np

Move = Tuple[Cell, Cell]
# Obstacles moved on scene1 as (from, to), (row, column) from 0: (10, 8) and (9, 8) close the
# two rows every 22-move path takes from the gap under the wall to the goal, so the optimum
# becomes 24 moves and almost every learned path is blocked.
SCENE1_MOVES = (((7, 1), (10, 8)), ((3, 9), (9, 8)), ((2, 2), (10, 3)))
MOVED_OBSTACLES = 3
MOVES_SEED = 0


def apply_moves(grid: Grid, moves: Sequence[Move]) -> Optional[Grid]:
    """Return the map with each obstacle moved, or None when the goal is then out of reach."""
    blocked = grid.blocked.copy()
    for old, _ in moves:
        blocked[old] = False
    for _, new in moves:
        blocked[new] = True
    moved = Grid(blocked, grid.start, grid.goal, grid.name + ' (obstacles moved)')
    return moved if shortest_path_length(moved) is not None else None


def random_moves(grid: Grid, rng: np.random.Generator) -> List[Move]:
    """Draw moves of obstacles onto cells of the shortest path that leave the goal reachable."""
    path = shortest_path(grid)[1:-1]
    while True:
        obstacles = np.argwhere(grid.blocked)
        taken = rng.choice(len(obstacles), size=MOVED_OBSTACLES, replace=False)
        placed = rng.choice(len(path), size=MOVED_OBSTACLES, replace=False)
        moves = [(tuple(int(v) for v in obstacles[a]), path[b]) for a, b in zip(taken, placed)]
        if apply_moves(grid, moves) is not None:
            return moves


def moved_grid(key: str) -> Tuple[Grid, Grid, List[Move]]:
    """Return the map before and after a few obstacles move, and the moves (from, to)."""
    before = load_scene(key)
    if key == 'scene1':
        moves = [tuple(move) for move in SCENE1_MOVES]
    else:
        moves = random_moves(before, np.random.default_rng(MOVES_SEED))
    return before, apply_moves(before, moves), moves
