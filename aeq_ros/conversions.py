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
from typing import Dict, List, Optional, Sequence, Union

from aeq_ros.core import mapfile, validation, values
from aeq_ros.core.endpoints import endpoint_problem, frame_problem
from aeq_ros.core.grid import Cell, Grid, MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from aeq_ros.core.mapfile import FREE, OCCUPIED  # the OccupancyGrid values, defined once
from aeq_ros.core.planning_grid import GridGeometry, occupied_cells
from aeq_ros.core.session import PoseInput
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion
from nav_msgs.msg import MapMetaData, OccupancyGrid, Path
from nav_msgs.srv import LoadMap
import numpy as np
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray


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


def pose_problem(msg, map_frame: Optional[str], what: str = 'pose') -> Optional[str]:
    """Say what makes a start or goal pose unusable (None when it is usable)."""
    position = (msg.pose.pose if hasattr(msg.pose, 'pose') else msg.pose).position
    if not all(math.isfinite(value) for value in (position.x, position.y)):
        return f'its position ({position.x}, {position.y}) is not finite'
    problem = frame_problem(what, msg.header.frame_id, map_frame or '')
    return None if problem is None else str(problem)


# map_server's LoadMap results for each part of a map file that can fail (map_io.cpp: an empty
# name gives MAP_DOES_NOT_EXIST, the YAML's content INVALID_MAP_METADATA, the image's
# INVALID_MAP_DATA). A missing YAML file gives MAP_DOES_NOT_EXIST here, as its name says;
# map_server reports it as INVALID_MAP_METADATA (yaml-cpp's BadFile).
LOAD_MAP_RESULTS = {mapfile.MISSING: LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST,
                    mapfile.METADATA: LoadMap.Response.RESULT_INVALID_MAP_METADATA,
                    mapfile.IMAGE: LoadMap.Response.RESULT_INVALID_MAP_DATA}


def load_map_result(error: mapfile.MapFileError) -> int:
    """Return the LoadMap result code of a map file that failed to load."""
    return LOAD_MAP_RESULTS.get(error.part, LoadMap.Response.RESULT_UNDEFINED_FAILURE)


def pose_on_map_problem(pose: PoseStamped, msg: OccupancyGrid, occupied_from: int,
                        what: str) -> Optional[str]:
    """Say why a pose is not on a free cell of a map (None when it is), as the learner sees it."""
    x, y = pose.pose.position.x, pose.pose.position.y
    cell = xy_to_cell(x, y, msg.info)
    values = occupancy_values(msg)
    value = None if cell is None else int(values[cell])
    kind = 'unknown' if value is not None and value < 0 else 'occupied'
    problem = endpoint_problem(~((values >= FREE) & (values < occupied_from)), cell, what,
                               f'({x:.2f}, {y:.2f})', f'on an {kind} cell (value {value})')
    return None if problem is None else str(problem)


def occupancy_summary(msg: OccupancyGrid) -> str:
    """Describe a map in a line: its size and how many cells are occupied, between or unknown."""
    values = np.asarray(msg.data)
    return (f'{msg.info.width} x {msg.info.height} cells at {msg.info.resolution} m, '
            f'{int(np.sum(values == OCCUPIED))} at 100 (occupied), '
            f'{int(np.sum((values > FREE) & (values < OCCUPIED)))} between 1 and 99, '
            f'{int(np.sum(values < FREE))} unknown')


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


def pose_cell(pose: Optional[Pose], placement: Optional[Placement]) -> Optional[Cell]:
    """Find the cell of a pose; (-1, -1), which the session reports, when off the grid."""
    if pose is None or placement is None:
        return None
    cell = xy_to_cell(pose.position.x, pose.position.y, placement)
    return cell if cell is not None else (-1, -1)


def pose_input(msg) -> PoseInput:
    """Return the position and frame of a PoseStamped or PoseWithCovarianceStamped."""
    pose = msg.pose.pose if hasattr(msg.pose, 'pose') else msg.pose
    return PoseInput(pose.position.x, pose.position.y, msg.header.frame_id)


def occupancy_values(msg: OccupancyGrid) -> np.ndarray:
    """Return the cell values of a (validated) OccupancyGrid, drawn top row first."""
    values = np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
    return np.flipud(values)


def occupancy_values_bottom_up(msg: OccupancyGrid) -> np.ndarray:
    """Return the cell values of a (validated) OccupancyGrid in its own order (row 0 at origin)."""
    return np.asarray(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)


def blocked_cells(values: np.ndarray, unknown_is_free: bool, occupied_from: int) -> np.ndarray:
    """Return which cells the agent may not enter (READING 4), as the planning grid counts."""
    return occupied_cells(values, unknown_is_free, occupied_from)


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


def path_to_msg(cells: List[Cell], info: Placement, frame_id: str, stamp) -> Path:
    """
    One pose per cell centre from start to goal, each facing the direction of travel.

    The last pose keeps the direction of the last move; a one-cell plan faces the frame's x.
    Positions and headings are computed for the whole path at once (a plan on a large map
    has thousands of poses), and the poses share one header.
    """
    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    if not cells:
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


def value_grid(q: np.ndarray, learned: np.ndarray, info: MapMetaData, frame_id: str,
               stamp) -> OccupancyGrid:
    """
    aeq/value: each learned cell's greedy value max_a Q scaled to 0..100, -1 elsewhere.

    ``q`` is the Q-table of the grid ``info`` describes (one row per cell, top row first);
    ``learned`` says which cells the agent learned in (``Trainer.learned_cells``); the others
    (blocked, the goal, unexplored) are -1, so RViz's Map display with the "costmap" colour
    scheme shows only what was learned.
    """
    shape = (info.height, info.width)
    scaled = values.scaled_values(values.greedy_values(q, shape),
                                  np.asarray(learned).reshape(shape))
    msg = OccupancyGrid()
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    msg.info = MapMetaData(map_load_time=stamp, resolution=info.resolution, width=info.width,
                           height=info.height, origin=info.origin)
    msg.data = np.flipud(scaled).ravel().tolist()
    return msg


# A policy arrow, in cell sizes along its direction (forward, sideways): shaft, then head.
_ARROW_TIP = 0.4
_ARROW_HEAD = (0.25, 0.12)
POLICY_COLOUR = ColorRGBA(r=0.1, g=0.45, b=1.0, a=1.0)
# More arrows than this cost seconds to build (rclpy makes one Point object per end) and are too
# dense to read in RViz.
MAX_ARROWS = 10_000


def _cell_centres(rows: np.ndarray, cols: np.ndarray, info: MapMetaData):
    """Map-frame x and y of many cell centres at once (as cell_to_xy does for one)."""
    yaw = quaternion_to_yaw(info.origin.orientation)
    local_x = (cols + 0.5) * info.resolution
    local_y = (info.height - 1 - rows + 0.5) * info.resolution
    return (info.origin.position.x + local_x * math.cos(yaw) - local_y * math.sin(yaw),
            info.origin.position.y + local_x * math.sin(yaw) + local_y * math.cos(yaw))


def policy_markers(q: np.ndarray, learned: np.ndarray, info: MapMetaData, frame_id: str,
                   stamp, max_arrows: int = MAX_ARROWS) -> MarkerArray:
    """
    aeq/policy: one LINE_LIST of arrows, the greedy action of every learned cell.

    Each arrow starts at the cell's centre and points to the neighbour its greedy action moves
    to (ties to the first of left, right, up, down, as the greedy path); it is three segments, a
    shaft and two head strokes. With more than ``max_arrows`` learned cells, only those of every
    k-th row and column get one, k the smallest that leaves at most ``max_arrows``. Without a
    learned cell the array holds one DELETEALL.
    """
    shape = (info.height, info.width)
    learned = np.asarray(learned).reshape(shape)
    stride = max(1, math.isqrt(int(np.count_nonzero(learned)) // max(1, max_arrows)))
    while np.count_nonzero(learned[::stride, ::stride]) > max_arrows:
        stride += 1
    shown = np.zeros_like(learned)
    shown[::stride, ::stride] = learned[::stride, ::stride]
    rows, cols = np.nonzero(shown)
    marker = Marker(ns='aeq/policy', id=0, type=Marker.LINE_LIST, color=POLICY_COLOUR)
    marker.header.frame_id, marker.header.stamp = frame_id, stamp
    if rows.size == 0:
        marker.action = Marker.DELETEALL
        return MarkerArray(markers=[marker])
    actions = values.greedy_actions(q, shape)[rows, cols]
    yaw = quaternion_to_yaw(info.origin.orientation)
    # The action's direction in the map frame: a column is +x, a row up is +y, then the yaw.
    # (MOVE_* are the four actions, then go_explore's diagonals; arrows have unit length.)
    length = np.hypot(MOVE_COL_OFFSETS[actions], MOVE_ROW_OFFSETS[actions])
    local_x, local_y = MOVE_COL_OFFSETS[actions] / length, -MOVE_ROW_OFFSETS[actions] / length
    forward = np.stack([local_x * math.cos(yaw) - local_y * math.sin(yaw),
                        local_x * math.sin(yaw) + local_y * math.cos(yaw)], axis=1)
    side = np.stack([-forward[:, 1], forward[:, 0]], axis=1)
    centre = np.stack(_cell_centres(rows, cols, info), axis=1)
    size = info.resolution
    tip = centre + _ARROW_TIP * size * forward
    back = tip - _ARROW_HEAD[0] * size * forward
    ends = [centre, tip, tip, back + _ARROW_HEAD[1] * size * side,
            tip, back - _ARROW_HEAD[1] * size * side]
    points = np.stack(ends, axis=1).reshape(-1, 2)
    marker.action = Marker.ADD
    marker.pose.orientation.w = 1.0
    marker.scale.x = 0.06 * size  # line width
    marker.points = [Point(x=x, y=y) for x, y in points.tolist()]
    return MarkerArray(markers=[marker])


def path_cells(msg: Path, info: Placement) -> List[Optional[Cell]]:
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
