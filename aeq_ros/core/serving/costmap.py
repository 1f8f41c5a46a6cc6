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
nav2's global costmap without ROS: a static layer, an obstacle layer, then inflation.

The master costmap holds nav2's values (uint8, row 0 at the origin, as nav2_msgs/Costmap):
0..252 free space with its inflation cost, INSCRIBED_INFLATED_OBSTACLE (253) within the
robot's inscribed radius of an obstacle, LETHAL_OBSTACLE (254), NO_INFORMATION (255). The
layers combine as nav2's with their defaults: the static layer first (``map``: 100 lethal, -1
unknown when ``track_unknown_space``, the rest free: trinary), the obstacle layer by maximum
(its unknown cells leave the static value; a cleared cell clears an unknown one), then the
inflation the learners use (aeq_ros.core.maps.planning_grid: :func:`inflation_costs` around each
lethal cell; unknown cells stay unknown unless within the inscribed radius, inflate_unknown
false). An update recomputes only the window the new observations touched, widened by the
inflation radius, as nav2's updateBounds does.
"""

import ast
from dataclasses import dataclass
import math
from typing import Any, Callable, List, Optional, Sequence, Tuple

from aeq_ros.core.config import _setting
from aeq_ros.core.maps.planning_grid import (GridGeometry, inflation_costs,
                                             INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE,
                                             NO_INFORMATION, RADIUS_SLACK, squared_distances)
from aeq_ros.core.serving.obstacle_layer import ObservationSource, raytrace_and_mark
import numpy as np

FREE_SPACE = 0
KNOWN_PLUGINS = {'nav2_costmap_2d::StaticLayer': 'static',
                 'nav2_costmap_2d::ObstacleLayer': 'obstacle',
                 'nav2_costmap_2d::InflationLayer': 'inflation'}
Bounds = Tuple[int, int, int, int]  # rows [r0, r1) and columns [c0, c1), row 0 at the origin


@dataclass
class CostmapSettings:
    """The global costmap's own parameters, nav2's names and defaults (Costmap2DROS)."""

    global_frame: str = _setting('map', 'frame of the costmap (the map frame)')
    robot_base_frame: str = _setting('base_link', "the robot's frame, looked up in TF")
    update_frequency: float = _setting(5.0, 'Hz: costmap updates from the observations', 0.0,
                                       1000.0, open_low=True)
    publish_frequency: float = _setting(1.0, 'Hz: costmap and costmap_raw published', 0.0,
                                        1000.0, open_low=True)
    robot_radius: float = _setting(0.1, "metres: the robot's radius, when footprint is '[]'",
                                   0.0, 100.0)
    footprint: str = _setting('[]', "the robot's polygon '[[x, y], ...]' (metres); its "
                              "inscribed radius replaces robot_radius; '[]': a circle")
    resolution: float = _setting(0.1, "metres per cell (the static layer takes the map's)",
                                 0.0, 100.0, open_low=True)
    track_unknown_space: bool = _setting(False, 'keep unknown cells unknown (255); false: free')
    transform_tolerance: float = _setting(0.3, 'seconds a transform may lag the time asked',
                                          0.0, 100.0)
    always_send_full_costmap: bool = _setting(False, 'accepted for nav2; the full costmap is '
                                              'always published')


@dataclass
class InflationSettings:
    """The inflation layer's parameters (nav2's names and defaults)."""

    inflation_radius: float = 0.55
    cost_scaling_factor: float = 10.0


@dataclass
class StaticSettings:
    """The static layer's parameters (nav2's names and defaults)."""

    lethal_cost_threshold: int = 100
    map_topic: str = 'map'


PLUGINS = ['static_layer', 'obstacle_layer', 'inflation_layer']  # nav2's default layers
# The plugin of each default layer when ``plugins`` is not given (Costmap2DROS's defaults).
DEFAULT_TYPES = dict(zip(PLUGINS, KNOWN_PLUGINS))
SOURCE_FIELDS = ('topic', 'sensor_frame', 'data_type', 'marking', 'clearing',
                 'obstacle_max_range', 'obstacle_min_range', 'raytrace_max_range',
                 'raytrace_min_range')


@dataclass
class Layers:
    """What ``plugins`` and their namespaces ask for; None: that layer is not used."""

    static: Optional[StaticSettings]
    sources: List[ObservationSource]
    inflation: Optional[InflationSettings]
    warnings: List[str]


def layers_of(plugins: Sequence[str], read: Callable[[str, Any], Any]) -> Layers:
    """
    Read the layers from nav2's parameters: ``read(name, default)`` returns one's value.

    Each plugin name is a namespace whose ``plugin`` names nav2's class; the static, obstacle
    and inflation layers are built, any other (or a disabled one) is warned about and left out.
    Raise ValueError for an observation source that cannot be read.
    """
    static, sources, inflation, warnings = None, [], None, []
    for name in plugins:
        plugin = read(f'{name}.plugin', DEFAULT_TYPES.get(name, ''))
        kind = KNOWN_PLUGINS.get(plugin)
        if kind is None:
            warnings.append(f'plugin {name!r} ({plugin!r}) is not one of '
                            f'{", ".join(KNOWN_PLUGINS)}: left out')
            continue
        if not read(f'{name}.enabled', True):
            warnings.append(f'plugin {name!r} is disabled: left out')
            continue
        if kind == 'static':
            defaults = StaticSettings()
            static = StaticSettings(int(read(f'{name}.lethal_cost_threshold',
                                             defaults.lethal_cost_threshold)),
                                    str(read(f'{name}.map_topic', defaults.map_topic)))
        elif kind == 'inflation':
            defaults = InflationSettings()
            inflation = InflationSettings(
                float(read(f'{name}.inflation_radius', defaults.inflation_radius)),
                float(read(f'{name}.cost_scaling_factor', defaults.cost_scaling_factor)))
        else:
            for source in str(read(f'{name}.observation_sources', '')).split():
                fallback = ObservationSource(source, topic=source)
                values = {field: type(getattr(fallback, field))(
                    read(f'{name}.{source}.{field}', getattr(fallback, field)))
                    for field in SOURCE_FIELDS}
                made = ObservationSource(source, **values)
                if made.problems():
                    raise ValueError(made.problems())
                sources.append(made)
    return Layers(static, sources, inflation, warnings)


def inscribed_radius(footprint: str, robot_radius: float) -> float:
    """
    Return the robot's inscribed radius.

    That is robot_radius, or with a polygon (nav2's footprint string) its least distance from
    the centre to an edge.
    """
    text = footprint.strip()
    if text in ('', '[]'):
        return robot_radius
    try:
        points = np.array(ast.literal_eval(text), dtype=float)
    except Exception as error:  # noqa: B902 (any malformed text)
        raise ValueError(f'footprint {footprint!r} is not [[x, y], ...]: {error}') from None
    if points.ndim != 2 or points.shape[1] != 2 or len(points) < 3:
        raise ValueError(f'footprint {footprint!r} needs at least three [x, y] points')
    least = math.inf
    for a, b in zip(points, np.roll(points, -1, axis=0)):
        edge = b - a
        t = np.clip(-a.dot(edge) / max(edge.dot(edge), 1e-12), 0.0, 1.0)
        least = min(least, float(np.hypot(*(a + t * edge))))
    return least


def static_costs(values_bottom_up: np.ndarray, track_unknown_space: bool,
                 lethal_cost_threshold: int = 100) -> np.ndarray:
    """Return the static layer of OccupancyGrid values (nav2's interpretValue, trinary)."""
    values = np.asarray(values_bottom_up)
    costs = np.full(values.shape, FREE_SPACE, dtype=np.uint8)
    costs[values >= lethal_cost_threshold] = LETHAL_OBSTACLE
    if track_unknown_space:
        costs[values == -1] = NO_INFORMATION
    return costs


def occupancy_of_costs(costs: np.ndarray) -> np.ndarray:
    """Return costmap values as OccupancyGrid values (nav2's Costmap2DPublisher table)."""
    table = np.empty(256, dtype=np.int8)
    table[0] = 0
    table[1:253] = 1 + (97 * (np.arange(1, 253) - 1)) // 251
    table[INSCRIBED_INFLATED_OBSTACLE], table[LETHAL_OBSTACLE] = 99, 100
    table[NO_INFORMATION] = -1
    return table[costs]


class GlobalCostmap:
    """The layers and the master costmap of nav2's global costmap, on the static map's grid."""

    def __init__(self, settings: CostmapSettings, inflation: Optional[InflationSettings],
                 sources: Sequence[ObservationSource] = (),
                 static: Optional[StaticSettings] = None):
        self.settings, self.inflation = settings, inflation
        self.sources, self.static_settings = list(sources), static or StaticSettings()
        self.radius = inscribed_radius(settings.footprint, settings.robot_radius)
        if inflation is not None and inflation.inflation_radius < self.radius:
            raise ValueError(f'inflation_radius ({inflation.inflation_radius:g} m) is below '
                             f"the robot's inscribed radius ({self.radius:g} m)")
        self.geometry: Optional[GridGeometry] = None
        self.static = self.obstacles = self.costs = None
        self.map_values = None

    @property
    def unknown(self) -> int:
        """Return the obstacle layer's value of a cell it has not seen."""
        return NO_INFORMATION if self.settings.track_unknown_space else FREE_SPACE

    def set_map(self, values_bottom_up: np.ndarray, geometry: GridGeometry) -> None:
        """Take a new static map: the costmap takes its size and resolution, and is rebuilt."""
        self.map_values, self.geometry = np.asarray(values_bottom_up), geometry
        self.static = static_costs(self.map_values, self.settings.track_unknown_space,
                                   self.static_settings.lethal_cost_threshold)
        self.obstacles = np.full(self.static.shape, self.unknown, dtype=np.uint8)
        self.costs = np.empty(self.static.shape, dtype=np.uint8)
        self.refresh()

    def cell_xy(self, xy: np.ndarray) -> np.ndarray:
        """Return map-frame points (n, 2) in cell units from the origin corner (col, row)."""
        g = self.geometry
        shifted = np.asarray(xy, dtype=np.float64).reshape(-1, 2) - (g.origin_x, g.origin_y)
        cos_yaw, sin_yaw = math.cos(g.origin_yaw), math.sin(g.origin_yaw)
        return np.stack((shifted[:, 0] * cos_yaw + shifted[:, 1] * sin_yaw,
                         -shifted[:, 0] * sin_yaw + shifted[:, 1] * cos_yaw),
                        axis=1) / g.resolution

    def add_scan(self, origin_xy: Tuple[float, float], points_xy: np.ndarray,
                 source: ObservationSource) -> Optional[Bounds]:
        """
        Clear along each beam and mark its end (map-frame metres).

        Return the cells touched (None: nothing of it on the costmap).
        """
        if self.geometry is None:
            raise ValueError('no map yet: the global costmap needs the static layer first')
        col, row = self.cell_xy(origin_xy)[0]
        ends = self.cell_xy(points_xy)
        bounds = raytrace_and_mark(self.obstacles, col, row, np.ascontiguousarray(ends),
                                   source.ranges_in_cells(self.geometry.resolution),
                                   source.clearing, source.marking, FREE_SPACE)
        return None if bounds[0] >= bounds[1] else tuple(int(v) for v in bounds)

    def clear(self, bounds: Optional[Bounds] = None, invert: bool = False) -> None:
        """
        Reset the obstacle layer (nav2's clearable_layers), then rebuild the master.

        Everywhere, inside ``bounds`` or, ``invert``, outside them.
        """
        if self.obstacles is None:
            return
        if bounds is None:
            self.obstacles[:] = self.unknown
        else:
            r0, r1, c0, c1 = bounds
            keep = self.obstacles[r0:r1, c0:c1].copy()
            if invert:
                self.obstacles[:] = self.unknown
                self.obstacles[r0:r1, c0:c1] = keep
            else:
                self.obstacles[r0:r1, c0:c1] = self.unknown
        self.refresh()

    def square_around(self, x: float, y: float, side: float) -> Bounds:
        """Return the cells strictly inside a square of ``side`` m about (x, y) (clearArea)."""
        col, row = self.cell_xy((x, y))[0]
        half = side / 2.0 / self.geometry.resolution
        rows, cols = self.static.shape
        return (max(0, math.floor(row - half) + 1), min(rows, max(0, math.ceil(row + half))),
                max(0, math.floor(col - half) + 1), min(cols, max(0, math.ceil(col + half))))

    def refresh(self, bounds: Optional[Bounds] = None) -> None:
        """Recompute the master costmap where the layers changed (None: everywhere)."""
        rows, cols = self.static.shape
        pad = 0 if self.inflation is None else \
            int(math.ceil(self.inflation.inflation_radius / self.geometry.resolution)) + 1
        r0, r1, c0, c1 = (0, rows, 0, cols) if bounds is None else bounds
        # Costs may change within pad of the cells that changed; they depend on lethal cells
        # within pad of those.
        out = (max(0, r0 - pad), min(rows, r1 + pad), max(0, c0 - pad), min(cols, c1 + pad))
        ctx = (max(0, out[0] - pad), min(rows, out[1] + pad), max(0, out[2] - pad),
               min(cols, out[3] + pad))
        window = (slice(ctx[0], ctx[1]), slice(ctx[2], ctx[3]))
        static, obstacles = self.static[window], self.obstacles[window]
        combined = np.where((obstacles == NO_INFORMATION), static,
                            np.where((static == NO_INFORMATION) | (static < obstacles),
                                     obstacles, static))
        inner = (slice(out[0] - ctx[0], out[1] - ctx[0]), slice(out[2] - ctx[2], out[3] - ctx[2]))
        if self.inflation is not None:
            combined = self._inflated(combined, inner)
        else:
            combined = combined[inner]
        self.costs[out[0]:out[1], out[2]:out[3]] = combined

    def _inflated(self, combined: np.ndarray, inner: Tuple[slice, slice]) -> np.ndarray:
        """Inflate the lethal cells of ``combined``; return the ``inner`` part of it."""
        lethal = combined == LETHAL_OBSTACLE
        if not lethal.any():
            return combined[inner]
        resolution = self.geometry.resolution
        squared = squared_distances(lethal)[inner]  # exact within pad of the window's edge
        combined, lethal = combined[inner], lethal[inner]
        radius_cells = self.radius / resolution
        inscribed = squared <= radius_cells * radius_cells * (1.0 + RADIUS_SLACK)
        costs = inflation_costs(squared, resolution, self.radius,
                                self.inflation.inflation_radius,
                                self.inflation.cost_scaling_factor)
        result = np.where(combined != NO_INFORMATION, np.maximum(combined, costs), combined)
        result[inscribed & ~lethal] = INSCRIBED_INFLATED_OBSTACLE
        return result.astype(np.uint8)
