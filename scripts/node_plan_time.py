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
Time a learner node from map arrival to final plan, with learner_real_maps.yaml.

    python -m aeq_ros.rosenv python scripts/node_plan_time.py SPEC REPEATS [--get-plan]

SPEC is a generated map (random:..., maze:...), a drawn one (office:..., aisles:..., at the
resolution it is drawn for, robot_radius 0.15), scene1 or scene2 (with AEQ, the learner's
defaults), or the name of a nav2 map in ../shared/maps (robot_radius 0.15 there). Each repeat
starts a fresh learner process, waits until it listens, publishes the map, start and goal, and
stops the clock when the learner says it finished; with --get-plan it publishes only the map
and times a get_plan request for the same start and goal instead. The median is printed, with
the learner's own training and setup time (from its 'finished' state) and what the node adds.
"""

import os
import re
import statistics
import subprocess
import sys
import time

from aeq_ros.core.maps.map_problems import (drawn_map_problem, drawn_map_values, DRAWN_RESOLUTION,
                                            ROBOT_RADIUS)
from aeq_ros.core.maps.mapfile import load_map_yaml
from aeq_ros.core.maps.planning_grid import build_planning_grid, GridGeometry
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import far_apart_cells
from aeq_ros.messages.maps import values_to_occupancy
from aeq_ros.topics import LATCHED
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetPlan
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PRESET = os.path.join(REPO, 'msg_configs', 'learner_real_maps.yaml')


def problem(spec: str):
    """Return (values bottom-up, resolution, origin, start xy, goal xy, robot radius)."""
    if spec.startswith(tuple(f'{kind}:' for kind in DRAWN_RESOLUTION)):
        values, resolution = drawn_map_values(spec)
        origin, radius = (0.0, 0.0, 0.0), ROBOT_RADIUS
        grid = drawn_map_problem(spec).grid
        start, goal = grid.start, grid.goal
    elif spec.startswith(('random:', 'maze:', 'scene')):
        grid = load_scene(spec)
        values = np.where(grid.blocked, 100, 0).astype(np.int8)[::-1]
        resolution, origin, radius = (1.0 if spec.startswith('scene') else 0.05), \
            (0.0, 0.0, 0.0), 0.0
        start, goal = grid.start, grid.goal
    else:
        data = load_map_yaml(os.path.join(REPO, os.pardir, 'shared', 'maps', spec + '.yaml'))
        values, resolution, origin, radius = np.asarray(data.values), data.resolution, \
            data.origin, ROBOT_RADIUS
        planning = build_planning_grid(values, resolution, origin, radius)
        rows, cols = planning.blocked.shape
        start, goal = far_apart_cells(planning.blocked, (rows // 2, cols // 2))
    geometry = GridGeometry(resolution, origin[0], origin[1], origin[2], *values.shape)
    return (np.ascontiguousarray(values), resolution, origin, geometry.centre_of(start),
            geometry.centre_of(goal), radius)


def pose_at(xy, stamp) -> PoseStamped:
    """Return a PoseStamped in the map frame."""
    pose = PoseStamped()
    pose.header.frame_id, pose.header.stamp = 'map', stamp
    pose.pose.position.x, pose.pose.position.y = xy
    pose.pose.orientation.w = 1.0
    return pose


# The learner's own times, in the first line of its 'finished' state (decisions.summary_line).
OWN_TIMES = re.compile(r'after ([0-9.]+) s of training and ([0-9.]+) s of setup')


def once(node, executor, values, resolution, origin, start, goal, radius, service=False,
         preset=True):
    """Start a learner, feed it; return seconds from the map to 'finished', and its own."""
    settings = ['--params-file', PRESET, '-p', f'robot_radius:={radius}'] if preset else []
    learner = subprocess.Popen(
        [sys.executable, '-m', 'aeq_ros.nodes.learner', '--ros-args'] + settings,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    map_pub = node.create_publisher(OccupancyGrid, 'map', LATCHED)
    start_pub = node.create_publisher(PoseStamped, 'aeq/start', LATCHED)
    goal_pub = node.create_publisher(PoseStamped, 'aeq/goal', LATCHED)
    states = []
    node.create_subscription(DiagnosticArray, 'diagnostics', lambda msg: states.extend(
        status.message for status in msg.status if status.name == 'learner'), 10)
    planner = node.create_client(GetPlan, 'get_plan')
    try:
        while map_pub.get_subscription_count() < 1 or not states or \
                not planner.service_is_ready():
            executor.spin_once(timeout_sec=0.05)
        stamp = node.get_clock().now().to_msg()
        if service:
            map_pub.publish(values_to_occupancy(values, resolution, origin, 'map',
                                                stamp))
            while not any(state.startswith('waiting for start') for state in states):
                executor.spin_once(timeout_sec=0.01)
            request = GetPlan.Request(start=pose_at(start, stamp), goal=pose_at(goal, stamp))
            began = time.perf_counter()
            answer = planner.call_async(request)
            while not answer.done():
                executor.spin_once(timeout_sec=0.01)
            took = time.perf_counter() - began
            while not any(state.startswith('finished') for state in states):
                executor.spin_once(timeout_sec=0.01)
            return took, own_time(states)
        for pub, xy in ((start_pub, start), (goal_pub, goal)):
            pub.publish(pose_at(xy, stamp))
        message = values_to_occupancy(values, resolution, origin, 'map', stamp)
        began = time.perf_counter()
        map_pub.publish(message)
        while not any(state.startswith('finished') for state in states):
            executor.spin_once(timeout_sec=0.01)
        return time.perf_counter() - began, own_time(states)
    finally:
        learner.terminate()
        learner.wait()
        for pub in (map_pub, start_pub, goal_pub):
            node.destroy_publisher(pub)
        node.destroy_client(planner)


def own_time(states) -> float:
    """Return the training and setup seconds the learner said it took (0 if it did not)."""
    for state in states:
        found = OWN_TIMES.search(state)
        if state.startswith('finished') and found:
            return float(found.group(1)) + float(found.group(2))
    return 0.0


def main() -> None:
    """Time the repeats and print the median."""
    spec, repeats, service = sys.argv[1], int(sys.argv[2]), '--get-plan' in sys.argv[3:]
    values, resolution, origin, start, goal, radius = problem(spec)
    rclpy.init()
    node = rclpy.create_node('node_plan_time')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    measured = [once(node, executor, values, resolution, origin, start, goal, radius, service,
                     preset=not spec.startswith('scene')) for _ in range(repeats)]
    times = [total for total, _ in measured]
    added = statistics.median(total - own for total, own in measured)
    node.destroy_node()
    rclpy.try_shutdown()
    free = int(((values < 50) & (values >= 0)).sum())
    what = 'a get_plan request to its answer' if service else 'map arrival to final plan'
    learner = 'aeq (defaults)' if spec.startswith('scene') else 'learner_real_maps.yaml'
    print(f'node, {spec} ({values.shape[1]} x {values.shape[0]} cells, {free} free, {learner}): '
          f'{what}, median of {repeats}: {statistics.median(times):.2f} s '
          f'(runs: {", ".join(f"{t:.2f}" for t in times)}); the learner\'s own training and '
          f'setup {statistics.median(own for _, own in measured):.3f} s, the node adds '
          f'{added:.2f} s')


if __name__ == '__main__':
    main()
