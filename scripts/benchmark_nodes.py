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
Benchmark the nodes: time from a map's arrival to the final plan, and the whole `make run`.

    python -m aeq_ros.rosenv python scripts/benchmark_nodes.py [--repeats 7] [--make-runs 3]

A learner process (AEQ, 300 episodes) is sent scene1 again and again by this script, with
another map between two repeats (the learner keeps its run when a map is republished unchanged),
and each scene1 map's publication is timed to the arrival of that run's final plan (the learner
says 'finished' on diagnostics). The baseline, measured in the same invocation, is the same
training in-process through the core alone. Then `make run` is timed end to end. Medians are
printed.
"""

import argparse
import os
import statistics
import subprocess
import sys
import time

from aeq_ros.rosenv import ensure_local_ros_env

ensure_local_ros_env()

from aeq_ros.core.config import LearnerConfig  # noqa: E402,I100 (ROS after the environment)
from aeq_ros.core.learning.trainer import new_trainer, warm_up  # noqa: E402
from aeq_ros.core.maps.scenes import load_scene  # noqa: E402
from aeq_ros.messages.geometry import cell_pose  # noqa: E402
from aeq_ros.messages.maps import grid_to_occupancy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402
from nav_msgs.msg import OccupancyGrid, Path  # noqa: E402
import rclpy  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def spin_until(node, condition, timeout=30.0):
    """Spin ``node`` until ``condition()`` holds; raise after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError('the learner did not answer in time')
        rclpy.spin_once(node, timeout_sec=0.01)


def map_to_plan_times(repeats: int) -> list:
    """Time map publication to final plan, ``repeats`` times, against one learner process."""
    # Default settings, but every run cold, so that each repeat trains the same way.
    learner = subprocess.Popen([sys.executable, '-m', 'aeq_ros.nodes.learner', '--ros-args',
                                '-p', 'warm_start:=false'],
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    node = rclpy.create_node('benchmark_nodes')
    grid = load_scene('scene1')
    other = grid.blocked.copy()
    other[11, 0] = True  # any other map will do between two timed runs
    state = {'finished': set(), 'plan_at': None}

    def on_state(array):  # the runs that have finished (the state is republished every second)
        for status in array.status:
            if status.name == 'learner' and status.message.startswith('finished'):
                state['finished'].add({pair.key: pair.value for pair in status.values}['run_id'])

    def on_plan(msg):
        state['plan_at'] = time.perf_counter()

    node.create_subscription(DiagnosticArray, 'diagnostics', on_state, 100)
    node.create_subscription(Path, 'plan', on_plan, LATCHED)
    map_pub = node.create_publisher(OccupancyGrid, 'map', LATCHED)
    start_pub = node.create_publisher(PoseStamped, 'aeq/start', LATCHED)
    goal_pub = node.create_publisher(PoseStamped, 'aeq/goal', LATCHED)
    times = []
    try:
        spin_until(node, lambda: map_pub.get_subscription_count() >= 1)
        stamp = node.get_clock().now().to_msg()
        msg = grid_to_occupancy(grid, 1.0, [0.0, 0.0, 0.0], 'map', stamp)
        other_msg = grid_to_occupancy(
            grid.__class__(other, grid.start, grid.goal), 1.0, [0.0, 0.0, 0.0], 'map', stamp)
        map_pub.publish(other_msg)
        start_pub.publish(cell_pose(grid.start, msg.info, 'map', stamp))
        goal_pub.publish(cell_pose(grid.goal, msg.info, 'map', stamp))
        spin_until(node, lambda: len(state['finished']) >= 1)  # the first run, on the other map
        for _ in range(repeats):
            done = len(state['finished'])
            sent = time.perf_counter()
            map_pub.publish(msg)
            spin_until(node, lambda: len(state['finished']) > done)
            spin_until(node, lambda: state['plan_at'] is not None and state['plan_at'] > sent)
            times.append(state['plan_at'] - sent)
            done = len(state['finished'])
            map_pub.publish(other_msg)  # untimed: scene1 again would be the same run, kept
            spin_until(node, lambda: len(state['finished']) > done)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        learner.terminate()
        learner.wait(10)
    return times


def core_times(repeats: int) -> list:
    """Time the same training through the core alone, in this process."""
    warm_up()
    grid, times = load_scene('scene1'), []
    for _ in range(repeats):
        began = time.perf_counter()
        trainer = new_trainer(grid, LearnerConfig())
        trainer.train()
        trainer.results()
        times.append(time.perf_counter() - began)
    return times


def make_run_times(runs: int) -> list:
    """Time `make run` end to end."""
    times = []
    for _ in range(runs):
        began = time.perf_counter()
        subprocess.run(['make', '-s', 'run'], cwd=REPO, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - began)
    return times


def main() -> None:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--repeats', type=int, default=7)
    parser.add_argument('--make-runs', type=int, default=3)
    args = parser.parse_args()
    node = map_to_plan_times(args.repeats)
    core = core_times(args.repeats)
    median_node, median_core = statistics.median(node), statistics.median(core)
    print(f'scene1, AEQ, 300 episodes; medians of {args.repeats} runs')
    print(f'map arrival to final plan (learner node, including its default 50 ms '
          f'restart_delay_s): {median_node * 1e3:.1f} ms '
          f'(runs: {", ".join(f"{t * 1e3:.0f}" for t in node)} ms)')
    print(f'the same training in the core alone:      {median_core * 1e3:.2f} ms '
          f'(node / core: {median_node / median_core:.0f}x)')
    if args.make_runs:
        make = make_run_times(args.make_runs)
        print(f'make run, end to end (median of {args.make_runs}): '
              f'{statistics.median(make):.1f} s (runs: {", ".join(f"{t:.1f}" for t in make)} s)')


if __name__ == '__main__':
    main()
