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
Draw what RViz shows of a learner's run, from the real messages: docs/views.png.

    python -m aeq_ros.rosenv python scripts/draw_views.py [--out docs/views.png]

Starts gridmap and a learner as processes (scene2 with AEQ, and a generated 60 x 40 map with
learner_real_maps.yaml), subscribes to map, plan, aeq/value and aeq/policy as RViz would, and
renders them with matplotlib: the map in grey, aeq/value in RViz's "costmap" colours (blue low,
red high; nothing where the agent never learned), the aeq/policy arrows, and the plan in green.
"""

import argparse
import os
import subprocess
import sys

from aeq_ros.topics import LATCHED
from diagnostic_msgs.msg import DiagnosticArray
import matplotlib
matplotlib.use('Agg')
from matplotlib.collections import LineCollection  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from nav_msgs.msg import OccupancyGrid, Path  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from visualization_msgs.msg import MarkerArray  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = (('scene2, aeq', ['-p', 'scene:=scene2'], ['-p', 'seed:=1']),
         ('random:60x40:0.2:5, prioritized_sweeping',
          ['-p', 'scene:=random:60x40:0.2:5', '-p', 'resolution:=0.05'],
          ['--params-file', os.path.join(REPO, 'msg_configs', 'learner_real_maps.yaml'),
           '-p', 'seed:=1']))


def collect(node, executor, gridmap_args, learner_args):
    """Run one case; return its last map, plan, value and policy messages."""
    got = {}
    topics = (('map', OccupancyGrid), ('plan', Path), ('aeq/value', OccupancyGrid),
              ('aeq/policy', MarkerArray))
    subscriptions = [node.create_subscription(
        kind, topic, lambda msg, name=topic: got.update({name: msg}), LATCHED)
        for topic, kind in topics]
    done = []
    subscriptions.append(node.create_subscription(DiagnosticArray, 'diagnostics', lambda msg: (
        done.extend(s for s in msg.status if s.name == 'learner'
                    and s.message.startswith('finished'))), 10))
    processes = [subprocess.Popen([sys.executable, '-P', '-m', f'aeq_ros.nodes.{name}',
                                   '--ros-args'] + arguments, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
                 for name, arguments in (('learner', learner_args), ('gridmap', gridmap_args))]
    try:
        while not (done and len(got) == 4 and got['aeq/value'].header.stamp ==
                   got['aeq/policy'].markers[0].header.stamp):
            executor.spin_once(timeout_sec=0.05)
    finally:
        for process in processes:
            process.terminate()
            process.wait()
        for subscription in subscriptions:
            node.destroy_subscription(subscription)
    return got


def extent(info):
    """Matplotlib extent of a grid with no yaw: left, right, bottom, top in metres."""
    x, y = info.origin.position.x, info.origin.position.y
    return (x, x + info.width * info.resolution, y, y + info.height * info.resolution)


def draw(axes, title, got) -> None:
    """Draw one case as RViz would show it."""
    grid_map, value, policy, plan = got['map'], got['aeq/value'], got['aeq/policy'], got['plan']
    shape = (grid_map.info.height, grid_map.info.width)
    cells = np.asarray(grid_map.data, dtype=np.int16).reshape(shape)
    shade = np.where(cells < 0, 0.6, 1.0 - np.clip(cells, 0, 100) / 100.0)
    axes.imshow(shade, cmap='gray', vmin=0, vmax=1, origin='lower',
                extent=extent(grid_map.info), interpolation='nearest')
    values = np.asarray(value.data, dtype=np.int16).reshape(value.info.height, value.info.width)
    axes.imshow(np.ma.masked_less(values, 0), cmap='jet', vmin=0, vmax=100, alpha=0.55,
                origin='lower', extent=extent(value.info), interpolation='nearest')
    points = np.array([(point.x, point.y) for point in policy.markers[0].points])
    if len(points):
        axes.add_collection(LineCollection(points.reshape(-1, 2, 2), colors='navy',
                                           linewidths=0.5))
    xy = np.array([(pose.pose.position.x, pose.pose.position.y) for pose in plan.poses])
    axes.plot(xy[:, 0], xy[:, 1], color='lime', linewidth=2.0)
    axes.set_title(f'{title}: plan of {len(xy) - 1} moves', fontsize=9)
    axes.set_aspect('equal')
    axes.set_xlabel('x (m)')
    axes.set_ylabel('y (m)')


def main() -> None:
    """Run the cases and write the picture."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', default=os.path.join(REPO, 'docs', 'views.png'))
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node('draw_views')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    results = [(title, collect(node, executor, gridmap_args, learner_args))
               for title, gridmap_args, learner_args in CASES]
    node.destroy_node()
    rclpy.try_shutdown()
    figure, axes = plt.subplots(1, len(results), figsize=(11, 4.2),
                                gridspec_kw={'width_ratios': [1, 2.2]})
    for each, (title, got) in zip(axes, results):
        draw(each, title, got)
    figure.suptitle('aeq/value (colour: greedy value, 0..100), aeq/policy (arrows) and plan '
                    '(green), drawn from the messages', fontsize=10)
    figure.tight_layout()
    figure.savefig(args.out, dpi=110)
    print(f'wrote {args.out}')


if __name__ == '__main__':
    main()
