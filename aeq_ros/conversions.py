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
Every conversion between ROS messages and the core's types lives here.

Grids in the core are drawn top row first (row 0 at the top, as a scene file or image shows
them); an OccupancyGrid stores row 0 at its origin, the bottom-left. Converting flips the rows.
Cell centres map to the map frame through the grid's resolution and origin (position and yaw).
"""

import math
from typing import Dict, List, Optional, Sequence

from aeq_ros.core import validation
from aeq_ros.core.grid import Cell, Grid
from aeq_ros.core.mapfile import FREE, OCCUPIED  # the OccupancyGrid values, defined once
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose, PoseStamped, Quaternion
from nav_msgs.msg import MapMetaData, OccupancyGrid, Path
import numpy as np


EPISODE_KEYS = ('run_id', 'episode', 'success', 'steps', 'return', 'epsilon', 'alpha',
                'path_length', 'optimal_length', 'converged', 'first_episode', 'episodes')
# The episode a run began at (above 0 when it resumed from a checkpoint) and its budget: what a
# subscriber needs to tell a resume or a lost episode from a gap. Optional, so that a message
# without them (an older learner, a hand-made one) still reads: first 0, budget unknown.
OPTIONAL_EPISODE_KEYS = {'first_episode': '0', 'episodes': ''}


def yaw_to_quaternion(yaw: float) -> Quaternion:
    """Return a quaternion rotating by ``yaw`` about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_to_yaw(orientation: Quaternion) -> float:
    """Return the rotation about z of a quaternion (map origins are planar)."""
    return math.atan2(2.0 * (orientation.w * orientation.z + orientation.x * orientation.y),
                      1.0 - 2.0 * (orientation.y ** 2 + orientation.z ** 2))


def values_to_occupancy(values_bottom_up: np.ndarray, resolution: float,
                        origin: Sequence[float], frame_id: str, stamp) -> OccupancyGrid:
    """Build an OccupancyGrid from cell values already in its order (row 0 at the origin)."""
    height, width = values_bottom_up.shape
    msg = OccupancyGrid()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    msg.info = MapMetaData(resolution=float(resolution), width=int(width), height=int(height))
    msg.info.map_load_time = stamp
    msg.info.origin.position.x = float(origin[0])
    msg.info.origin.position.y = float(origin[1])
    msg.info.origin.orientation = yaw_to_quaternion(float(origin[2]) if len(origin) > 2 else 0.0)
    msg.data = np.ascontiguousarray(values_bottom_up, dtype=np.int8).ravel().tolist()
    return msg


def grid_to_occupancy(grid: Grid, resolution: float, origin: Sequence[float], frame_id: str,
                      stamp) -> OccupancyGrid:
    """Build the OccupancyGrid of a scene: 100 where blocked, 0 where free."""
    values = np.where(grid.blocked, OCCUPIED, FREE).astype(np.int8)
    return values_to_occupancy(np.flipud(values), resolution, origin, frame_id, stamp)


def map_problem(msg: OccupancyGrid, max_cells: int) -> Optional[str]:
    """Say what makes a received map unusable (None when it is usable)."""
    origin, orientation = msg.info.origin.position, msg.info.origin.orientation
    return validation.map_problem(
        msg.info.width, msg.info.height, len(msg.data), msg.info.resolution,
        (origin.x, origin.y, origin.z), (orientation.x, orientation.y, orientation.z,
                                         orientation.w), msg.header.frame_id, max_cells)


def pose_problem(msg, map_frame: Optional[str]) -> Optional[str]:
    """Say what makes a start or goal pose unusable (None when it is usable)."""
    position = (msg.pose.pose if hasattr(msg.pose, 'pose') else msg.pose).position
    if not all(math.isfinite(value) for value in (position.x, position.y)):
        return f'its position ({position.x}, {position.y}) is not finite'
    if msg.header.frame_id and map_frame and msg.header.frame_id != map_frame:
        return f'it is in frame {msg.header.frame_id!r}; the map is in {map_frame!r}'
    return None


def pose_cell(pose: Optional[Pose], info: Optional[MapMetaData]) -> Optional[Cell]:
    """Find the map cell of a pose; (-1, -1), which the session reports, when off the map."""
    if pose is None or info is None:
        return None
    cell = xy_to_cell(pose.position.x, pose.position.y, info)
    return cell if cell is not None else (-1, -1)


def occupancy_values(msg: OccupancyGrid) -> np.ndarray:
    """Return the cell values of a (validated) OccupancyGrid, drawn top row first."""
    values = np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
    return np.flipud(values)


def blocked_cells(values: np.ndarray, unknown_is_free: bool, occupied_from: int) -> np.ndarray:
    """
    Return which cells the agent may not enter: occupied, and unknown unless told otherwise.

    READING 4: unknown (-1) counts as occupied unless ``unknown_is_free``.
    """
    blocked = values >= occupied_from
    if not unknown_is_free:
        blocked |= values < 0
    return blocked


def cell_to_xy(cell: Cell, info: MapMetaData) -> List[float]:
    """Return the map-frame position of a cell's centre."""
    rows = info.height
    local_x = (cell[1] + 0.5) * info.resolution
    local_y = (rows - 1 - cell[0] + 0.5) * info.resolution
    yaw = quaternion_to_yaw(info.origin.orientation)
    return [info.origin.position.x + local_x * math.cos(yaw) - local_y * math.sin(yaw),
            info.origin.position.y + local_x * math.sin(yaw) + local_y * math.cos(yaw)]


def xy_to_cell(x: float, y: float, info: MapMetaData) -> Optional[Cell]:
    """Return the cell holding a map-frame position, or None when it lies outside the map."""
    yaw = quaternion_to_yaw(info.origin.orientation)
    dx, dy = x - info.origin.position.x, y - info.origin.position.y
    local_x = dx * math.cos(yaw) + dy * math.sin(yaw)
    local_y = -dx * math.sin(yaw) + dy * math.cos(yaw)
    if not (math.isfinite(local_x / info.resolution) and math.isfinite(local_y / info.resolution)):
        return None
    col = math.floor(local_x / info.resolution)
    row_from_bottom = math.floor(local_y / info.resolution)
    if not (0 <= col < info.width and 0 <= row_from_bottom < info.height):
        return None
    return (info.height - 1 - row_from_bottom, col)


def cell_pose(cell: Cell, info: MapMetaData, frame_id: str, stamp,
              yaw: Optional[float] = None) -> PoseStamped:
    """Return a stamped pose at a cell's centre, facing ``yaw`` (identity if None)."""
    pose = PoseStamped()
    pose.header.frame_id = frame_id
    pose.header.stamp = stamp
    pose.pose = Pose()
    pose.pose.position.x, pose.pose.position.y = cell_to_xy(cell, info)
    pose.pose.orientation = yaw_to_quaternion(yaw) if yaw is not None else Quaternion(w=1.0)
    return pose


def path_to_msg(cells: List[Cell], info: MapMetaData, frame_id: str, stamp) -> Path:
    """One pose per cell centre from start to goal, each facing the direction of travel."""
    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    yaw = None
    for index, cell in enumerate(cells):
        if index + 1 < len(cells):
            here, there = cell_to_xy(cell, info), cell_to_xy(cells[index + 1], info)
            yaw = math.atan2(there[1] - here[1], there[0] - here[0])
        msg.poses.append(cell_pose(cell, info, frame_id, stamp, yaw))
    return msg


def path_cells(msg: Path, info: MapMetaData) -> List[Optional[Cell]]:
    """Return the cells a Path's poses lie in (None for a pose off the map)."""
    return [xy_to_cell(pose.pose.position.x, pose.pose.position.y, info) for pose in msg.poses]


def _word(value) -> str:
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if value is None:
        return ''
    if isinstance(value, float):
        return f'{value:.6g}'
    return str(value)


def episode_status(node_name: str, run_id: str, result, optimal_length: Optional[int],
                   algorithm: str, first_episode: int = 0,
                   episodes: Optional[int] = None) -> DiagnosticStatus:
    """One aeq/episode message: the keys of EPISODE_KEYS as strings, and a readable line."""
    values = {
        'run_id': run_id, 'episode': result.episode, 'success': result.success,
        'steps': result.steps, 'return': result.episode_return, 'epsilon': result.epsilon,
        'alpha': result.alpha, 'path_length': result.path_length,
        'optimal_length': optimal_length, 'converged': result.converged,
        'first_episode': first_episode, 'episodes': episodes}
    path = 'no path yet' if result.path_length is None else \
        f'greedy path {result.path_length} moves (optimum {optimal_length})'
    message = (f'{algorithm} run {run_id} episode {result.episode}: '
               f"{'reached the goal' if result.success else 'missed'} in {result.steps} steps, "
               f'epsilon {result.epsilon:.3f}, {path}'
               f"{', converged' if result.converged else ''}")
    return DiagnosticStatus(
        level=DiagnosticStatus.OK, name=node_name, message=message, hardware_id='',
        values=[KeyValue(key=key, value=_word(values[key])) for key in EPISODE_KEYS])


def episode_fields(status: DiagnosticStatus) -> Dict[str, object]:
    """Parse an aeq/episode message back into typed values; raises ValueError if malformed."""
    raw = dict(OPTIONAL_EPISODE_KEYS, **{pair.key: pair.value for pair in status.values})
    missing = [key for key in EPISODE_KEYS if key not in raw]
    if missing:
        raise ValueError(f'episode message from {status.name!r} lacks {", ".join(missing)}')

    kinds = {'run_id': str, 'episode': int, 'success': bool, 'steps': int, 'return': float,
             'epsilon': float, 'alpha': float, 'path_length': Optional[int],
             'optimal_length': Optional[int], 'converged': bool, 'first_episode': int,
             'episodes': Optional[int]}
    fields = {}
    for key, kind in kinds.items():
        text = raw[key]
        try:
            if kind is bool:
                if text not in ('true', 'false'):
                    raise ValueError
                fields[key] = text == 'true'
            elif kind is Optional[int]:
                fields[key] = int(text) if text else None
            else:
                fields[key] = kind(text)
        except ValueError:
            raise ValueError(f'episode message from {status.name!r}: {key} {text!r} is not '
                             f'{_KIND_WORDS[kind]}') from None
    return fields


_KIND_WORDS = {str: 'text', int: 'a whole number', bool: "'true' or 'false'",
               float: 'a number', Optional[int]: 'a whole number or empty'}


def state_array(node_name: str, level: bytes, message: str, values: Dict[str, object],
                stamp) -> DiagnosticArray:
    """Build a one-status DiagnosticArray for the diagnostics topic."""
    array = DiagnosticArray()
    array.header.stamp = stamp
    array.status.append(DiagnosticStatus(
        level=level, name=node_name, message=message, hardware_id='',
        values=[KeyValue(key=key, value=_word(value)) for key, value in values.items()]))
    return array
