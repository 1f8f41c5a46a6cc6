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
Whether a start and goal can be planned between, with the error names of nav2.

The one owner of that rule: the learner's session, the planner, the experiment command, the
gridmap node's warning and the scene files all ask :func:`endpoints_grid` or
:func:`endpoint_problem`. The names are those of nav2_msgs' ComputePathToPose result codes;
the nodes turn a name into nav2's number through the action's own constants.
"""

from typing import Optional, Sequence, Tuple

from aeq_ros.core.maps.grid import Cell, Grid
from aeq_ros.core.maps.search import shortest_path_length
import numpy as np

START_OUTSIDE_MAP = 'START_OUTSIDE_MAP'
GOAL_OUTSIDE_MAP = 'GOAL_OUTSIDE_MAP'
START_OCCUPIED = 'START_OCCUPIED'
GOAL_OCCUPIED = 'GOAL_OCCUPIED'
NO_VALID_PATH = 'NO_VALID_PATH'
TF_ERROR = 'TF_ERROR'
TIMEOUT = 'TIMEOUT'
UNKNOWN = 'UNKNOWN'
INVALID_PLANNER = 'INVALID_PLANNER'
# What a blocked cell of a planning grid is, in the words of a refusal.
PLANNING_BLOCKED = 'an obstacle, unknown, or closer than robot_radius to one'


class PlanError(ValueError):
    """Why no run can start: a code as nav2 names it, a sentence, and the cell at fault."""

    def __init__(self, code: str, message: str, cell: Optional[Cell] = None):
        self.code = code
        self.cell = cell
        super().__init__(f'{code}: {message}')


def _where(cell: Cell) -> str:
    """Say where a planning cell is, as the refusals do: row and column counted from the top."""
    return f'(row {cell[0]}, column {cell[1]} from the top)'


def frame_problem(what: str, frame_id: str, map_frame: str) -> Optional[PlanError]:
    """Return TF_ERROR when a start or goal is stamped in another frame than the map's."""
    if not frame_id or not map_frame or frame_id == map_frame:
        return None
    return PlanError(TF_ERROR, f'the {what} is in frame {frame_id!r} and the map in '
                     f"{map_frame!r}; poses are not transformed, send it in the map's frame")


def endpoint_problem(blocked: np.ndarray, cell: Optional[Cell], what: str, place: str = '',
                     blocked_means: str = PLANNING_BLOCKED) -> Optional[PlanError]:
    """
    Return why one endpoint cannot be used: off the grid (None too) or on a blocked cell.

    ``what`` is 'start' or 'goal'; ``place`` says where it was given (metres, a scene's line),
    by default its cell; ``blocked_means`` what a blocked cell is on this grid.
    """
    rows, cols = blocked.shape
    if cell is None or not (0 <= cell[0] < rows and 0 <= cell[1] < cols):
        return PlanError(f'{what.upper()}_OUTSIDE_MAP', f'the {what} {place or ""}'
                         f'{" " if place else ""}is not on the {cols} x {rows} map')
    if blocked[cell]:
        return PlanError(f'{what.upper()}_OCCUPIED', f'the {what} '
                         f'{place or _where(cell)} is {blocked_means}', cell)
    return None


def endpoints_grid(blocked: np.ndarray, start: Optional[Cell], goal: Optional[Cell],
                   costs: Optional[np.ndarray] = None, name: str = '',
                   places: Sequence[str] = ('', ''),
                   blocked_means: str = PLANNING_BLOCKED,
                   labels: Optional[np.ndarray] = None) -> Tuple[Grid, Optional[int]]:
    """
    Return the grid to plan on and its shortest 4-connected path's moves; raise PlanError.

    The start is checked before the goal, then whether a free path joins them: any
    8-connected path (no corner cutting) has a 4-connected one beside it, so one search
    says whether the goal can be reached, whatever the moves. Given the map's
    ``search.component_labels``, the labels say it in O(1) and the moves are not counted
    (None): a session that answers many requests on one map labels it once.
    """
    for cell, what, place in ((start, 'start', places[0]), (goal, 'goal', places[1])):
        problem = endpoint_problem(blocked, cell, what, place, blocked_means)
        if problem is not None:
            raise problem
    grid = Grid(blocked, start, goal, name, costs=costs)
    cols = blocked.shape[1]
    if labels is not None:
        joined = labels[start[0] * cols + start[1]] == labels[goal[0] * cols + goal[1]]
        shortest = None
    else:
        shortest = shortest_path_length(grid)
        joined = shortest is not None
    if not joined:
        raise PlanError(NO_VALID_PATH, 'no free 4-connected path joins the start '
                        f'{places[0] or _where(grid.start)} to the goal '
                        f'{places[1] or _where(grid.goal)}', grid.goal)
    return grid, shortest
