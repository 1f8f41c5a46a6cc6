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

"""Cells, poses and paths to and from metres in the map frame (aeq_ros.messages)."""

import math
from typing import List, Optional, Sequence, Tuple, Union

from aeq_ros.core.maps.grid import Cell
from aeq_ros.core.maps.inputs import GridGeometry, PoseInput
from geometry_msgs.msg import Pose, PoseStamped, Quaternion
from nav_msgs.msg import MapMetaData, Path
import numpy as np
from std_msgs.msg import Header


def yaw_to_quaternion(yaw: float) -> Quaternion:
    """Return a quaternion rotating by ``yaw`` about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_to_yaw(orientation: Quaternion) -> float:
    """Return the rotation about z of a quaternion (map origins are planar)."""
    return math.atan2(2.0 * (orientation.w * orientation.z + orientation.x * orientation.y),
                      1.0 - 2.0 * (orientation.y ** 2 + orientation.z ** 2))


def info_of(geometry: GridGeometry, stamp=None) -> MapMetaData:
    """Return the metadata of a grid placed as ``geometry`` (a planning grid's, for its views)."""
    info = MapMetaData(resolution=float(geometry.resolution), width=int(geometry.cols),
                       height=int(geometry.rows))
    if stamp is not None:
        info.map_load_time = stamp
    info.origin.position.x, info.origin.position.y = geometry.origin_x, geometry.origin_y
    info.origin.orientation = yaw_to_quaternion(geometry.origin_yaw)
    return info


def geometry_of(info: MapMetaData) -> GridGeometry:
    """Return where the cells of a map lie, from its metadata."""
    return GridGeometry(float(info.resolution), info.origin.position.x, info.origin.position.y,
                        quaternion_to_yaw(info.origin.orientation), int(info.height),
                        int(info.width))


Placement = Union[GridGeometry, MapMetaData]


def _geometry(placement: Placement) -> GridGeometry:
    return placement if isinstance(placement, GridGeometry) else geometry_of(placement)


def pose_input(msg) -> PoseInput:
    """Return the position and frame of a PoseStamped or PoseWithCovarianceStamped."""
    pose = msg.pose.pose if hasattr(msg.pose, 'pose') else msg.pose
    return PoseInput(pose.position.x, pose.position.y, msg.header.frame_id)


def cell_to_xy(cell: Cell, placement: Placement) -> List[float]:
    """Return the map-frame position of a cell's centre."""
    return list(_geometry(placement).centre_of(cell))


def xy_to_cell(x: float, y: float, placement: Placement) -> Optional[Cell]:
    """Return the cell holding a map-frame position, or None when it lies outside the grid."""
    return _geometry(placement).cell_of(x, y)


def cell_pose(cell: Cell, info: Placement, frame_id: str, stamp,
              yaw: Optional[float] = None) -> PoseStamped:
    """Return a stamped pose at a cell's centre, facing ``yaw`` (identity if None)."""
    pose = PoseStamped()
    pose.header.frame_id = frame_id
    pose.header.stamp = stamp
    pose.pose = Pose()
    pose.pose.position.x, pose.pose.position.y = cell_to_xy(cell, info)
    pose.pose.orientation = yaw_to_quaternion(yaw) if yaw is not None else Quaternion(w=1.0)
    return pose


def path_to_msg(cells: Union[Sequence[Cell], np.ndarray], info: Placement, frame_id: str,
                stamp) -> Path:
    """
    One pose per cell centre from start to goal, each facing the direction of travel.

    The last pose keeps the direction of the last move; a one-cell plan faces the frame's x.
    Positions and headings are computed for the whole path at once (a plan on a large map
    has thousands of poses), and the poses share one header.
    """
    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    if len(cells) == 0:
        return msg
    centres = _geometry(info).centres_of(np.asarray(cells, dtype=np.float64).reshape(-1, 2))
    moves = np.diff(centres, axis=0)
    yaws = np.arctan2(moves[:, 1], moves[:, 0]) if len(moves) else np.zeros(0)
    yaws = np.append(yaws, yaws[-1]) if len(yaws) else None
    header = Header(frame_id=frame_id, stamp=stamp)
    for index, (x, y) in enumerate(centres.tolist()):
        pose = PoseStamped(header=header)
        pose.pose.position.x, pose.pose.position.y = x, y
        if yaws is not None:
            half = float(yaws[index]) / 2.0
            pose.pose.orientation.z, pose.pose.orientation.w = math.sin(half), math.cos(half)
        msg.poses.append(pose)
    return msg


class PlanMessages:
    """
    Plans as Path messages, the poses a plan shares with the last one built taken from it.

    A driving robot asks again from a little further along: its new plan is the old one's
    tail, or ends on it after a detour. The poses of that common tail are the same messages
    (the same positions and headings: a pose faces the move that leaves it), so only the
    poses before it are built; the result equals :func:`path_to_msg`'s but for the stamps of
    the shared poses (the path's own header has the new one).
    """

    def __init__(self):
        self._cells: Optional[np.ndarray] = None
        self._poses: list = []
        self._key = None
        self._last = None  # (cells, info, frame_id) and the Path of the last plan served

    def served(self, cells: Sequence[Cell], info: Placement, frame_id: str,
               stamp) -> Tuple[Path, bool]:
        """
        Return a served plan's Path, stamped ``stamp``, and whether it differs from the last one.

        A repeat is the last Path restamped: a path of many poses costs tens of ms to build,
        more than a replan takes.
        """
        key = (cells, info, frame_id)
        new = self._last is None or self._last[0] != key
        if new:
            self._last = (key, self.message(cells, info, frame_id, stamp))
        self._last[1].header.stamp = stamp
        return self._last[1], new

    def message(self, cells: Union[Sequence[Cell], np.ndarray], info: Placement,
                frame_id: str, stamp) -> Path:
        """Return the plan of ``cells`` as a Path stamped ``stamp``, as path_to_msg builds it."""
        array = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        key = (_geometry(info), frame_id)
        shared = self._shared_tail(array) if key == self._key else 0
        if shared < 2:  # nothing to share: build it whole, and keep it for the next
            msg = path_to_msg(array, info, frame_id, stamp)
            self._cells, self._poses, self._key = array, list(msg.poses), key
            return msg
        msg = Path(header=Header(frame_id=frame_id, stamp=stamp))
        own = len(array) - shared
        head = path_to_msg(array[:own + 1], info, frame_id, stamp).poses[:own] if own else []
        msg.poses = head + self._poses[len(self._poses) - shared:]
        return msg

    def _shared_tail(self, array: np.ndarray) -> int:
        """Return how many cells ``array`` ends with that the kept plan ends with too."""
        kept = self._cells
        if kept is None or len(array) == 0:
            return 0
        length = min(len(kept), len(array))
        same = np.all(kept[len(kept) - length:] == array[len(array) - length:], axis=1)[::-1]
        return length if same.all() else int(np.argmin(same))


def path_cells(msg: Path, info: Placement) -> List[Optional[Cell]]:
    """Return the cells a Path's poses lie in (None for a pose off the map)."""
    return [xy_to_cell(pose.pose.position.x, pose.pose.position.y, info) for pose in msg.poses]
