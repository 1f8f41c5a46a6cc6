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
Grid maps: occupied and free cells, a start and a goal; the four actions.

Cells are ``(row, column)`` with row 0 the top row as a scene file or an image draws it. (An
OccupancyGrid stores row 0 at the origin, the bottom; the message conversion flips rows.)
"""

from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

Cell = Tuple[int, int]

# Actions in the paper's order (Section IV): left, right, up, down, as (row, column) offsets in
# drawing order, so "up" is towards row 0, which is +y in the map frame.
ACTIONS = ('left', 'right', 'up', 'down')
ACTION_ROW_OFFSETS = np.array([0, 0, -1, 1], dtype=np.int64)
ACTION_COL_OFFSETS = np.array([-1, 1, 0, 0], dtype=np.int64)
# The moves of an 8-connected learner (connectivity 8, an entry with costs): the four actions,
# then the diagonals up-left, up-right, down-left, down-right.
MOVE_ROW_OFFSETS = np.array([0, 0, -1, 1, -1, -1, 1, 1], dtype=np.int64)
MOVE_COL_OFFSETS = np.array([-1, 1, 0, 0, -1, 1, -1, 1], dtype=np.int64)
# nav2's costmap values: a cell nearer than the robot's radius is lethal (blocked here); this is
# the highest cost of a cell the robot may enter (INSCRIBED_INFLATED_OBSTACLE - 1).
MAX_COST = 252


class SceneError(ValueError):
    """A scene file or grid that cannot be used, with the line (1-based) it was found on."""

    def __init__(self, message: str, source: str = '<scene>', line: Optional[int] = None):
        self.reason = message
        self.source = source
        self.line = line
        where = f'{source}:{line}' if line is not None else source
        super().__init__(f'{where}: {message}')


@dataclass(frozen=True)
class Grid:
    """A 4-connected grid world: ``blocked[row, col]`` is True where the agent may not go."""

    blocked: np.ndarray
    start: Cell
    goal: Cell
    name: str = field(default='', compare=False)
    # Each cell's inflation cost, 0..MAX_COST as nav2's costmap has it (None: no costs).
    costs: Optional[np.ndarray] = field(default=None, compare=False)

    def __post_init__(self) -> None:
        blocked = np.ascontiguousarray(self.blocked, dtype=np.bool_)
        if blocked.ndim != 2 or blocked.shape[0] < 1 or blocked.shape[1] < 1:
            raise SceneError(f'a grid needs at least one row and one column, got shape '
                             f'{blocked.shape}', self.name or '<grid>')
        object.__setattr__(self, 'blocked', blocked)
        object.__setattr__(self, 'start', (int(self.start[0]), int(self.start[1])))
        object.__setattr__(self, 'goal', (int(self.goal[0]), int(self.goal[1])))

    @property
    def rows(self) -> int:
        """Return the number of rows."""
        return int(self.blocked.shape[0])

    @property
    def cols(self) -> int:
        """Return the number of columns."""
        return int(self.blocked.shape[1])

    def contains(self, cell: Cell) -> bool:
        """Whether a cell lies on the grid."""
        return 0 <= cell[0] < self.rows and 0 <= cell[1] < self.cols

    def is_free(self, cell: Cell) -> bool:
        """Whether a cell lies on the grid and is not blocked."""
        return self.contains(cell) and not self.blocked[cell[0], cell[1]]

    def with_endpoints(self, start: Cell, goal: Cell) -> 'Grid':
        """Return the same map with another start and goal."""
        return Grid(self.blocked, start, goal, self.name)
