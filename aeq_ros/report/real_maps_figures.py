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

"""The real-maps section's pictures: the map image, the planning grid, the learned path."""

import os
import re
from typing import Any, Dict

from aeq_ros.report.real_maps import ALGORITHMS, load_problem, SHARED_MAPS
from matplotlib.figure import Figure
import numpy as np

DPI = 90
BLOCKED_RGBA = (1.0, 0.55, 0.0, 0.45)  # planning cells the robot may not use, over the map


def figure_name(map_name: str) -> str:
    """Return the picture's file name: real_map_<map, in safe characters>.png."""
    return 'real_map_' + re.sub(r'[^A-Za-z0-9.]+', '_', map_name).strip('_') + '.png'


def map_image(problem) -> np.ndarray:
    """Grey levels of the map, top row first: free white, occupied black, unknown grey."""
    if problem.data is None:
        return np.where(problem.grid.blocked, 0.0, 1.0)
    values = np.asarray(problem.data.values)[::-1]
    return np.where(values < 0, 0.7, 1.0 - np.clip(values, 0, 100) / 100.0)


def figure_real_map(result: Dict[str, Any], out: str, maps_dir: str = SHARED_MAPS) -> str:
    """Draw the map in grey, the planning grid's blocked cells, and seed 0's path in colour."""
    problem = load_problem(result['scene'], maps_dir)
    geometry, grid = problem.geometry, problem.grid
    left, bottom = geometry.origin_x, geometry.origin_y
    figure = Figure(figsize=(8, 8 * min(1.6, max(0.4, grid.rows / grid.cols))))
    axes = figure.add_subplot(1, 1, 1)
    if problem.data is not None:
        data = problem.data
        extent = (left, left + data.width * data.resolution, bottom,
                  bottom + data.height * data.resolution)
    else:
        extent = (left, left + grid.cols, bottom, bottom + grid.rows)
    axes.imshow(map_image(problem), cmap='gray', vmin=0.0, vmax=1.0, extent=extent,
                interpolation='nearest')
    overlay = np.zeros(grid.blocked.shape + (4,))
    overlay[grid.blocked] = BLOCKED_RGBA
    axes.imshow(overlay, extent=(left, left + grid.cols * geometry.resolution, bottom,
                                 bottom + grid.rows * geometry.resolution),
                interpolation='nearest')
    run = result['runs'][0]
    if run['path'] is not None:
        points = np.array([geometry.centre_of(tuple(cell)) for cell in run['path']])
        axes.plot(points[:, 0], points[:, 1], color='#1f77b4', linewidth=1.5)
    for cell, colour in ((grid.start, '#2ca02c'), (grid.goal, '#d62728')):
        x, y = geometry.centre_of(cell)
        axes.plot([x], [y], 'o', color=colour, markersize=7)
    words = 'no plan to the goal' if run['path'] is None else \
        f'{run["path_length"]} moves (shortest {result["optimal_length"]})'
    axes.set_title(f'{result["scene"]}: {grid.cols} x {grid.rows} planning cells of '
                   f'{geometry.resolution:g} m\n{ALGORITHMS[result["variant"]][0]}, seed '
                   f'{run["seed"]}: {words}\nmap in grey, blocked planning cells orange, start '
                   'green, goal red', fontsize=9)
    axes.set_xlabel('x (m)')
    axes.set_ylabel('y (m)')
    figure.tight_layout()
    name = figure_name(result['scene'])
    figure.savefig(os.path.join(out, name), dpi=DPI)
    return name
