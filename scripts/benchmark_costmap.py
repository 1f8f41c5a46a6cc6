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
Time a global costmap update from one laser scan against a full rebuild of its layers.

    .venv/bin/python scripts/benchmark_costmap.py [--runs N]

A 1000 x 1000 costmap (10^6 cells at 0.05 m, 2 % random obstacles) with nav2_params.yaml's
global_costmap (robot_radius 0.22, inflation_radius 0.7, cost_scaling_factor 3.0, a LaserScan
source marking and clearing, obstacle_max_range 2.5, raytrace_max_range 3.0). Each run takes a
360-beam scan from a new random pose (ranges 0.3 to 4 m), then times:

- the update: the beams' end points from the scan and its transform, raytrace clearing and
  marking, and the master recomputed in the window the scan touched (what the node does at
  each update_frequency tick);
- the full rebuild: the master recomputed from every layer (what a new map or a clear costs).

Medians of the runs, and their ratio. The first run, which compiles, is not counted.
"""

import argparse
import math
import statistics
import time

from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.serving.costmap import CostmapSettings, GlobalCostmap, InflationSettings
from aeq_ros.core.serving.obstacle_layer import ObservationSource, scan_points
from aeq_ros.core.serving.tf_buffer import yaw_quaternion
import numpy as np

SIDE, RESOLUTION, BEAMS = 1000, 0.05, 360


def main() -> None:
    """Print the medians of the update and of the full rebuild, and their ratio."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=21, help='timed runs (default 21)')
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    values = np.where(rng.random((SIDE, SIDE)) < 0.02, 100, 0).astype(np.int8)
    source = ObservationSource('scan', clearing=True, marking=True)
    costmap = GlobalCostmap(CostmapSettings(robot_radius=0.22, track_unknown_space=True),
                            InflationSettings(0.7, 3.0), [source])
    costmap.set_map(values, GridGeometry(RESOLUTION, 0.0, 0.0, 0.0, SIDE, SIDE))
    updates, rebuilds = [], []
    for run in range(args.runs + 1):
        x, y = rng.uniform(5.0, SIDE * RESOLUTION - 5.0, 2)
        ranges = rng.uniform(0.3, 4.0, BEAMS)
        began = time.perf_counter()
        origin, points = scan_points(ranges, -math.pi, 2 * math.pi / BEAMS, 0.1, 10.0,
                                     (x, y, 0.0), yaw_quaternion(rng.uniform(-math.pi,
                                                                             math.pi)))
        costmap.refresh(costmap.add_scan(origin, points, source))
        middle = time.perf_counter()
        costmap.refresh()
        ended = time.perf_counter()
        if run:
            updates.append(middle - began)
            rebuilds.append(ended - middle)
    update, rebuild = statistics.median(updates), statistics.median(rebuilds)
    print(f'costmap {SIDE} x {SIDE} cells, {BEAMS}-beam scan, {args.runs} runs')
    print(f'  update (scan, raytrace, window): median {update * 1e3:.2f} ms')
    print(f'  full rebuild of the layers:      median {rebuild * 1e3:.2f} ms')
    print(f'  ratio rebuild / update: {rebuild / update:.1f}')


if __name__ == '__main__':
    main()
