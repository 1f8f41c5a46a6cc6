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
Planning problems on real maps, as the benchmark and the report pose them.

One place for their shared choices: which nav2 maps, the robot's radius, start and goal far
apart (two breadth-first sweeps; the learner never sees them), a preset's training settings,
and the time of the compiled breadth-first search that every learner time is compared with.
"""

from dataclasses import dataclass
import os
import statistics
import time
from typing import Any, Optional, Tuple

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.map_source import load_source, MAP_FILE
from aeq_ros.core.maps.mapfile import MapData
from aeq_ros.core.maps.plan_measures import occupied_centres
from aeq_ros.core.maps.planning_grid import (build_planning_grid, GridGeometry, occupied_cells,
                                             PlanningGrid)
from aeq_ros.core.maps.search import _breadth_first, far_apart_cells
from aeq_ros.core.params_file import node_parameters_of
import numpy as np

# A TurtleBot3's radius, used on every nav2 map; nav2's inflation defaults (the preset's).
ROBOT_RADIUS = 0.15
INFLATION_RADIUS = 0.55
COST_SCALING_FACTOR = 3.0
# name, map file (in the maps folder), planning resolution (0: the map's own)
NAV2_MAPS = (('tb3_sandbox', 'tb3_sandbox.yaml', 0.0), ('depot', 'depot.yaml', 0.0),
             ('depot at 0.1 m', 'depot.yaml', 0.1))
# The metres per cell the drawn maps (core.maps.generators) are drawn for.
DRAWN_RESOLUTION = {'office': 0.05, 'aisles': 0.03}
# The preset changed to plan the 4-connected shortest path: the paper's moves, no costs.
SHORTEST_CHANGES = {'connectivity': 4, 'inflation_radius': 0.0}


@dataclass(frozen=True)
class MapProblem:
    """A planning grid with start and goal far apart; ``data`` and ``planning`` for map files."""

    grid: Grid
    geometry: GridGeometry
    data: Optional[MapData] = None
    planning: Optional[PlanningGrid] = None


def far_apart_grid(blocked: np.ndarray, name: str,
                   costs: Optional[np.ndarray] = None) -> Grid:
    """Return the grid with start and goal far apart, in the free region nearest its centre."""
    rows, cols = blocked.shape
    found = far_apart_cells(blocked, (rows // 2, cols // 2))
    if found is None:
        raise ValueError(f'{name}: no free cell to start from')
    return Grid(blocked, found[0], found[1], name, costs)


def map_file_problem(yaml_path: str, planning_resolution: float = 0.0,
                     robot_radius: float = ROBOT_RADIUS, name: str = '',
                     inflation_radius: float = INFLATION_RADIUS) -> MapProblem:
    """
    Build a map file's planning grid with far-apart endpoints, as the preset plans on it.

    That is the robot's radius and nav2's inflation costs (``inflation_radius``, 0: none, with
    the preset's cost_scaling_factor).
    """
    data = load_source(yaml_path, kind=MAP_FILE).data
    planning = build_planning_grid(data.values, data.resolution, data.origin, robot_radius,
                                   planning_resolution, inflation_radius=inflation_radius,
                                   cost_scaling_factor=COST_SCALING_FACTOR)
    grid = far_apart_grid(planning.blocked, name or os.path.basename(yaml_path), planning.costs)
    return MapProblem(grid, planning.geometry, data, planning)


def drawn_map_values(spec: str) -> Tuple[np.ndarray, float]:
    """Return a drawn map's OccupancyGrid values (bottom row first) and its resolution."""
    values = np.where(load_source(spec).grid.blocked[::-1], 100, 0).astype(np.int8)
    return np.ascontiguousarray(values), DRAWN_RESOLUTION[spec.split(':')[0]]


def drawn_map_problem(spec: str, robot_radius: float = ROBOT_RADIUS,
                      planning_resolution: float = 0.0,
                      inflation_radius: float = INFLATION_RADIUS) -> MapProblem:
    """
    Build the planning grid of a drawn map (``office:``, ``aisles:``) read as a map file.

    Its blocked cells become occupied map cells at the resolution it is drawn for (``data``,
    as a map file's, origin at 0, 0), inflated by the robot's radius and costed as a map file's
    are, with start and goal far apart.
    """
    values, resolution = drawn_map_values(spec)
    values.flags.writeable = False  # as a loaded map's
    planning = build_planning_grid(values, resolution, (0.0, 0.0, 0.0), robot_radius,
                                   planning_resolution, inflation_radius=inflation_radius,
                                   cost_scaling_factor=COST_SCALING_FACTOR)
    return MapProblem(far_apart_grid(planning.blocked, spec, planning.costs), planning.geometry,
                      MapData(values, resolution, (0.0, 0.0, 0.0), spec), planning)


def obstacle_centres(problem: MapProblem) -> np.ndarray:
    """
    Return the map-frame centres (metres, n x 2) of the obstacles a plan's clearance is from.

    Those are the map cells the planning grid is inflated from (occupied, and unknown, as the
    learner's defaults read them), or a scene's blocked cells when there is no map.
    """
    if problem.data is None:
        return occupied_centres(problem.grid.blocked[::-1], problem.geometry)
    values = np.asarray(problem.data.values)
    origin = tuple(problem.data.origin) + (0.0,) * (3 - len(problem.data.origin))
    geometry = GridGeometry(problem.data.resolution, float(origin[0]), float(origin[1]),
                            float(origin[2]), *values.shape)
    return occupied_centres(occupied_cells(values, LearnerConfig.unknown_is_free,
                                           LearnerNodeConfig.occupied_from), geometry)


def preset_config(path: str, **changes: Any) -> LearnerConfig:
    """Return the training settings of a learner parameters file, with changes."""
    values = node_parameters_of(path, 'learner')
    names = set(LearnerConfig.__dataclass_fields__)
    values = {name: value for name, value in values.items() if name in names}
    values.update(changes)
    return LearnerConfig(**values)


def bfs_seconds(grid: Grid, repeats: int) -> Tuple[float, bool]:
    """Median time of the compiled breadth-first search from start to goal, and if it reached."""
    parent = np.empty(grid.rows * grid.cols, dtype=np.int64)
    distance = np.empty(grid.rows * grid.cols, dtype=np.int64)
    start = grid.start[0] * grid.cols + grid.start[1]
    goal = grid.goal[0] * grid.cols + grid.goal[1]
    reached = _breadth_first(grid.blocked, start, goal, parent, distance) == goal
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        _breadth_first(grid.blocked, start, goal, parent, distance)
        times.append(time.perf_counter() - began)
    return statistics.median(times), bool(reached)
