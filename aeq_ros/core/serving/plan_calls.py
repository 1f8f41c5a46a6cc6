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
The planner_server calls beside ComputePathToPose, decided without ROS.

- ComputePathThroughPoses: one plan through the goals in order, each leg planned as a
  ComputePathToPose goal from the end of the one before, the legs joined without repeating
  the cell where they meet (nav2's concatenation); no goals: NO_VIAPOINTS_GIVEN.
- IsPathValid, as nav2 jazzy's planner_server with a robot radius: from the pose nearest the
  robot (the first if its pose is unknown), invalid at the first pose on a lethal or inscribed
  cell of the current costmap or off it; an empty path is invalid, and any path before the
  costmap has a map.
- A start or goal in another frame than the map's is moved into it with TF at its stamp; one
  TF cannot move is kept as given, and refused (TF_ERROR).
- A goal that was canceled ends canceled; one with an error code or stopped otherwise
  (preempted) is aborted; the rest succeed.
- The last pose of a plan faces the goal's orientation (NavFn's
  use_final_approach_orientation false); a goal slower than ``expected_planner_frequency``
  is warned about in nav2's words.
"""

from dataclasses import dataclass
import math
from typing import Callable, List, Optional, Sequence, Tuple

from aeq_ros.core.config import _setting
from aeq_ros.core.maps.planning_grid import (GridGeometry, INSCRIBED_INFLATED_OBSTACLE,
                                             LETHAL_OBSTACLE)
from aeq_ros.core.serving.costmap_updates import CostmapUpdates
from aeq_ros.core.serving.goals import CANCELED, PlanAnswer
from aeq_ros.core.serving.session import PoseInput
from aeq_ros.core.serving.tf_buffer import (Pose2D, robot_pose, TfBuffer, transform_pose,
                                            TransformError)
import numpy as np

NO_VIAPOINTS_GIVEN = 'NO_VIAPOINTS_GIVEN'
BLOCKING = (LETHAL_OBSTACLE, INSCRIBED_INFLATED_OBSTACLE)  # what makes a pose invalid


def plan_through(goals: Sequence[PoseInput], start: Optional[PoseInput],
                 leg: Callable[[Optional[PoseInput], PoseInput], PlanAnswer],
                 end_of: Callable[[PlanAnswer], PoseInput]) -> PlanAnswer:
    """
    Return one plan through ``goals`` in order from ``start``.

    ``leg(start, goal)`` answers one leg as a ComputePathToPose goal would be; ``end_of``
    gives the pose where a leg's plan ends (its last cell's centre), the next leg's start.
    The first leg that fails or stops is the answer.
    """
    if not goals:
        return PlanAnswer(code=NO_VIAPOINTS_GIVEN,
                          message=f'{NO_VIAPOINTS_GIVEN}: the goal has no poses')
    cells: List = []
    seconds, learned = 0.0, True
    for index, goal in enumerate(goals):
        answer = leg(start, goal)
        seconds += answer.seconds
        learned = learned and answer.learned
        if answer.code or answer.stopped:
            if answer.code:
                answer.message = f'{answer.message} (leg {index + 1} of {len(goals)})'
            return answer
        cells.extend(answer.cells if not cells else answer.cells[1:])
        start = end_of(answer)
    return PlanAnswer(cells=cells, learned=learned, seconds=seconds)


def path_validity(costs_bottom_up: np.ndarray, geometry: GridGeometry,
                  positions: Sequence[Tuple[float, float]],
                  robot_xy: Optional[Tuple[float, float]]) -> bool:
    """Return whether a path (map-frame (x, y) of its poses) is valid on a costmap (nav2's)."""
    if len(positions) == 0:
        return False
    points = np.asarray(positions, dtype=np.float64).reshape(-1, 2)
    first = 0
    if robot_xy is not None:
        first = int(np.argmin(np.hypot(points[:, 0] - robot_xy[0],
                                       points[:, 1] - robot_xy[1])))
    rows = costs_bottom_up.shape[0]
    for x, y in points[first:]:
        cell = geometry.cell_of(float(x), float(y))  # row 0 at the top
        if cell is None:
            return False
        if costs_bottom_up[rows - 1 - cell[0], cell[1]] in BLOCKING:
            return False
    return True


def costmap_path_validity(updates: CostmapUpdates, buffer: TfBuffer,
                          positions: Sequence[Tuple[float, float]]) -> bool:
    """Return whether a path is valid on the current global costmap (none yet: invalid)."""
    costmap = updates.costmap
    if costmap is None or costmap.costs is None:
        return False
    settings = costmap.settings
    try:
        robot = robot_pose(buffer, settings.global_frame, settings.robot_base_frame,
                           settings.transform_tolerance)
        robot_xy = (robot.x, robot.y)
    except TransformError:  # checked from the first pose
        robot_xy = None
    with updates.lock:
        return path_validity(costmap.costs, costmap.geometry, positions, robot_xy)


def in_frame(buffer: TfBuffer, given: PoseInput, yaw: float, stamp: float, frame: str,
             tolerance: float) -> Tuple[PoseInput, Optional[TransformError]]:
    """
    Return a start or goal in ``frame``, moved with TF at its ``stamp`` if need be.

    A pose TF cannot move is returned as given, with the error: its frame is not the map's,
    so the plan is refused as TF_ERROR.
    """
    if given.frame_id in ('', frame):
        return given, None
    try:
        moved = transform_pose(buffer, Pose2D(given.x, given.y, yaw, given.frame_id, stamp),
                               frame, tolerance)
    except TransformError as error:
        return given, error
    return PoseInput(moved.x, moved.y, frame), None


def goal_ending(answer: PlanAnswer) -> str:
    """Return how a plan goal ends, as its handle's method: 'canceled', 'abort' or 'succeed'."""
    if answer.stopped == CANCELED:
        return 'canceled'
    return 'abort' if answer.code or answer.stopped else 'succeed'


def rate_warning(seconds: float, expected_planner_frequency: float) -> Optional[str]:
    """Return nav2's warning when a plan took longer than the expected period, else None."""
    if expected_planner_frequency <= 0 or seconds <= 1.0 / expected_planner_frequency:
        return None
    rate = 1.0 / seconds if seconds > 0 else math.inf
    return (f'Planner loop missed its desired rate of {expected_planner_frequency:.4f} Hz. '
            f'Current loop rate is {rate:.4f} Hz')


@dataclass
class PlanCallsConfig:
    """The planner_server settings of these calls (nav2's names and defaults)."""

    expected_planner_frequency: float = _setting(
        1.0, 'Hz: a plan slower than this is warned about, as nav2 does; 0: never', 0.0,
        1000.0)
    transform_tolerance: float = _setting(
        0.3, 'seconds a transform from TF may lag the stamp of a start or goal in another '
        "frame (nav2's costmap default)", 0.0, 100.0)
