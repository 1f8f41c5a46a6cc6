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

"""The real-maps pictures: the map image, the planning grid (its costs), the learned paths."""

import os
import re
from typing import Any, Dict

from aeq_ros.core.maps.grid import MAX_COST
from aeq_ros.report.real_map_plans import plan_config, plan_row, PLANS
from aeq_ros.report.real_maps import ALGORITHMS, load_problem, SHARED_MAPS
from matplotlib.figure import Figure
from matplotlib.transforms import offset_copy
import numpy as np

DPI = 90
BLOCKED_RGBA = (1.0, 0.55, 0.0, 0.45)  # planning cells the robot may not use, over the map
COST_RGB, COST_ALPHA = (0.45, 0.2, 0.65), 0.35  # the costs, faint purple: alpha up to 0.35
START_COLOUR, GOAL_COLOUR = '#2ca02c', '#d62728'
PLAN_COLOURS = {'shortest': '#1f77b4', 'cost_aware': '#e6007e'}


def figure_name(map_name: str) -> str:
    """Return the picture's file name: real_map_<map, in safe characters>.png."""
    return 'real_map_' + re.sub(r'[^A-Za-z0-9.]+', '_', map_name).strip('_') + '.png'


def map_image(problem) -> np.ndarray:
    """Grey levels of the map, top row first: free white, occupied black, unknown grey."""
    if problem.data is None:
        return np.where(problem.grid.blocked, 0.0, 1.0)
    values = np.asarray(problem.data.values)[::-1]
    return np.where(values < 0, 0.7, 1.0 - np.clip(values, 0, 100) / 100.0)


def _free_window(grid, geometry, extent):
    """Return (x0, x1, y0, y1): the free planning cells' box and a margin, within the map."""
    free = ~grid.blocked
    rows, cols = np.flatnonzero(free.any(axis=1)), np.flatnonzero(free.any(axis=0))
    size = geometry.resolution
    x0, x1 = geometry.origin_x + cols[0] * size, geometry.origin_x + (cols[-1] + 1) * size
    y0 = geometry.origin_y + (grid.rows - 1 - rows[-1]) * size
    y1 = geometry.origin_y + (grid.rows - rows[0]) * size
    margin = 0.05 * max(x1 - x0, y1 - y0)
    return (max(extent[0], x0 - margin), min(extent[1], x1 + margin),
            max(extent[2], y0 - margin), min(extent[3], y1 + margin))


def _map_axes(problem, title: str, costs: bool = False):
    """Draw the map in grey, the planning grid's costs faintly (if asked) and blocked cells."""
    geometry, grid = problem.geometry, problem.grid
    left, bottom = geometry.origin_x, geometry.origin_y
    if problem.data is not None:
        data = problem.data
        extent = (left, left + data.width * data.resolution, bottom,
                  bottom + data.height * data.resolution)
    else:
        extent = (left, left + grid.cols, bottom, bottom + grid.rows)
    window = _free_window(grid, geometry, extent)
    ratio = (window[3] - window[2]) / (window[1] - window[0])
    figure = Figure(figsize=(8, 8 * min(1.6, max(0.4, ratio))))
    axes = figure.add_subplot(1, 1, 1)
    axes.imshow(map_image(problem), cmap='gray', vmin=0.0, vmax=1.0, extent=extent,
                interpolation='nearest')
    planned = (left, left + grid.cols * geometry.resolution, bottom,
               bottom + grid.rows * geometry.resolution)
    if costs and grid.costs is not None:
        shade = np.zeros(grid.blocked.shape + (4,))
        shade[..., :3] = COST_RGB
        shade[..., 3] = COST_ALPHA * grid.costs / MAX_COST
        axes.imshow(shade, extent=planned, interpolation='nearest')
    overlay = np.zeros(grid.blocked.shape + (4,))
    overlay[grid.blocked] = BLOCKED_RGBA
    axes.imshow(overlay, extent=planned, interpolation='nearest')
    axes.set_xlim(window[0], window[1])
    axes.set_ylim(window[2], window[3])
    axes.set_title(title, fontsize=9)
    axes.set_xlabel('x (m)')
    axes.set_ylabel('y (m)')
    return figure, axes


def _draw_path(axes, geometry, path, colour: str, label: str = None) -> None:
    if path is not None:
        points = np.array([geometry.centre_of(tuple(cell)) for cell in path])
        axes.plot(points[:, 0], points[:, 1], color=colour, linewidth=1.5, label=label)


def _draw_ends(axes, problem) -> None:
    for cell, colour in ((problem.grid.start, START_COLOUR), (problem.grid.goal, GOAL_COLOUR)):
        x, y = problem.geometry.centre_of(cell)
        axes.plot([x], [y], 'o', color=colour, markersize=7)


def _save(figure: Figure, map_name: str, out: str) -> str:
    figure.tight_layout()
    name = figure_name(map_name)
    figure.savefig(os.path.join(out, name), dpi=DPI, bbox_inches='tight')
    return name


def figure_real_map(result: Dict[str, Any], out: str, maps_dir: str = SHARED_MAPS) -> str:
    """Draw the map in grey, the planning grid's blocked cells, and seed 0's path in colour."""
    problem = load_problem(result['scene'], maps_dir)
    geometry, grid = problem.geometry, problem.grid
    run = result['runs'][0]
    words = 'no plan to the goal' if run['path'] is None else \
        f'{run["path_length"]} moves (shortest {result["optimal_length"]})'
    figure, axes = _map_axes(problem, (
        f'{result["scene"]}: {grid.cols} x {grid.rows} planning cells of '
        f'{geometry.resolution:g} m\n{ALGORITHMS[result["variant"]].label}, seed {run["seed"]}: '
        f'{words}\nmap in grey, blocked planning cells orange, start green, goal red'))
    _draw_path(axes, geometry, run['path'], '#1f77b4')
    _draw_ends(axes, problem)
    return _save(figure, result['scene'], out)


def figure_plans(result: Dict[str, Any], out: str, maps_dir: str = SHARED_MAPS) -> str:
    """Draw a map with its costs faintly, and both plans of seed 0, each in its colour."""
    problem = load_problem(result['scene'], maps_dir)
    geometry, grid = problem.geometry, problem.grid
    learner = plan_config(next(iter(PLANS))).algorithm  # the preset's, for every plan
    figure, axes = _map_axes(problem, (
        f'{result["scene"]}: {grid.cols} x {grid.rows} planning cells of '
        f'{geometry.resolution:g} m, {learner}\nmap in grey, inflation costs faint purple, '
        'blocked planning cells orange, start green, goal red'), costs=True)
    for plan, (label, _) in PLANS.items():
        row = plan_row(result, plan)
        words = 'no plan' if row['path_length_m'] is None else \
            f'{row["path_length_m"]:.2f} m, cost {row["path_cost"]:.2f} m, mean clearance ' \
            f'{row["mean_clearance_m"]:.2f} m'
        _draw_path(axes, geometry, result['plans'][plan][0]['path'], PLAN_COLOURS[plan],
                   f'{label}: {words}')
    _draw_ends(axes, problem)
    below = offset_copy(axes.transAxes, fig=figure, y=-32, units='points')  # past the x label
    axes.legend(loc='upper center', bbox_to_anchor=(0.5, 0.0), bbox_transform=below, fontsize=8)
    return _save(figure, result['scene'], out)
