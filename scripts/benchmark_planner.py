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
Time the planner node as bt_navigator meets it: a first answer, a repeat, a cancel.

    python -m aeq_ros.rosenv python scripts/benchmark_planner.py [--runs N]

A planner process (default settings, bond off) is configured and activated over its lifecycle
services and given a 316 x 316 random map (10^5 cells, 10 % obstacles) at 1 m. Each run sends a
ComputePathToPose goal between two far-apart free cells it has not planned yet (the first
answer: the learner trains), then the same goal again (the repeat: answered from what was
learned); the times are from sending the goal to its result, and for the repeat also to the
status topic's SUCCEEDED (the planner's own time, without this Python client's reading of the
result). Then a 1501 x 1501 maze (2.25 x 10^6 cells), which takes the learner far longer
than the cancel, and one goal per run canceled 0.05 s after it was accepted: the time from the
cancel request to the canceled result. Last, a driving robot on a
drawn office of 420 x 300 cells at 0.05 m (126,000 cells, nav2's inflation costs): a first
goal, then the start moved along the plan 0.5 m at a time, goal fixed, as bt_navigator asks
while the robot drives: the result's planning_time and the time to SUCCEEDED, beside a compiled
A* from scratch on the same planning grid in the same run (scripts/benchmark_replanning.py's).
Medians of the runs.
"""

import argparse
import statistics
import subprocess
import sys
import time

from action_msgs.msg import GoalStatus, GoalStatusArray
from aeq_ros.core.maps.generators import maze, random_map
from aeq_ros.core.maps.map_problems import drawn_map_values
from aeq_ros.core.maps.planning_grid import build_planning_grid, GridGeometry
from aeq_ros.core.maps.search import far_apart_cells
from aeq_ros.core.serving.costmap import CostmapSettings, InflationSettings
from aeq_ros.messages.maps import values_to_occupancy
from aeq_ros.topics import LATCHED
from geometry_msgs.msg import PoseStamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from nav2_msgs.action import ComputePathToPose
from nav_msgs.msg import OccupancyGrid
import numpy as np
import rclpy
from rclpy.action import ActionClient
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import qos_profile_action_status_default

from benchmark_replanning import astar, index, travel_of  # noqa: I100 (this folder's own)

DRIVE_MAP = 'office:420x300:1'
COSTMAP, INFLATION = CostmapSettings(), InflationSettings()
MAZE_SIDE = 1501
CANCEL_AFTER_S = 0.05
DRIVE_STEP_M = 0.5


class Bench:
    """A node that drives one planner process."""

    def __init__(self):
        self.node = rclpy.create_node('benchmark_planner')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.map_pub = self.node.create_publisher(OccupancyGrid, 'map', LATCHED)
        self.action = ActionClient(self.node, ComputePathToPose, 'compute_path_to_pose')
        self.change = self.node.create_client(ChangeState, '/planner_server/change_state')
        self.ended = {}  # goal id -> when the status topic first said it ended
        self.node.create_subscription(GoalStatusArray, 'compute_path_to_pose/_action/status',
                                      self.on_status, qos_profile_action_status_default)

    def on_status(self, msg: GoalStatusArray) -> None:
        now = time.perf_counter()
        for status in msg.status_list:
            if status.status >= GoalStatus.STATUS_SUCCEEDED:
                self.ended.setdefault(bytes(status.goal_info.goal_id.uuid), now)

    def until(self, condition, timeout=120.0):
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise TimeoutError('the planner did not answer in time')
            self.executor.spin_once(timeout_sec=0.002)

    def bring_up(self):
        for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
            self.until(self.change.service_is_ready)
            future = self.change.call_async(ChangeState.Request(
                transition=Transition(id=transition)))
            self.until(future.done)
            assert future.result().success, 'a lifecycle transition failed'
        self.until(self.action.server_is_ready)

    def publish(self, blocked: np.ndarray, values=None, resolution=1.0) -> GridGeometry:
        values = (np.flipud(blocked) * 100).astype(np.int8) if values is None else values
        self.until(lambda: self.map_pub.get_subscription_count() > 0)
        self.map_pub.publish(values_to_occupancy(
            values, resolution, (0.0, 0.0, 0.0), 'map', self.node.get_clock().now().to_msg()))
        return GridGeometry(resolution, 0.0, 0.0, 0.0, *values.shape)

    def send(self, geometry, start, goal):
        request = ComputePathToPose.Goal(start=pose(geometry, start), goal=pose(geometry, goal),
                                         use_start=True)
        future = self.action.send_goal_async(request)
        self.until(future.done)
        return future.result()

    def plan(self, geometry, start, goal):
        """Return the seconds from sending a goal to its result and to its end, and the result."""
        began = time.perf_counter()
        handle = self.send(geometry, start, goal)
        future = handle.get_result_async()
        self.until(future.done)
        took = time.perf_counter() - began
        key = bytes(handle.goal_id.uuid)
        self.until(lambda: key in self.ended)
        return took, self.ended[key] - began, future.result().result

    def cancel(self, geometry, start, goal) -> float:
        """Return the seconds from a cancel request to the canceled result."""
        handle = self.send(geometry, start, goal)
        result = handle.get_result_async()
        wait = time.monotonic() + CANCEL_AFTER_S
        self.until(lambda: time.monotonic() > wait)
        began = time.perf_counter()
        handle.cancel_goal_async()
        self.until(result.done)
        took = time.perf_counter() - began
        assert result.result().status == 5, 'the goal ended before the cancel'  # CANCELED
        assert result.result().status == GoalStatus.STATUS_CANCELED, 'it ended before the cancel'
        return took


def pose(geometry, cell) -> PoseStamped:
    msg = PoseStamped()
    msg.header.frame_id = 'map'
    msg.pose.position.x, msg.pose.position.y = geometry.centre_of(cell)
    msg.pose.orientation.w = 1.0
    return msg


def goal_pairs(blocked, runs):
    """Far-apart (start, goal) pairs, each begun near another point of the map."""
    rows, cols = blocked.shape
    pairs = []
    for run in range(runs):
        near = (rows * (run + 1) // (runs + 1), cols * (runs - run) // (runs + 1))
        pairs.append(far_apart_cells(blocked, near))
    return pairs


def drive(bench: Bench, runs: int, before: np.ndarray):
    """Return the driving robot's medians: planning_time, to SUCCEEDED, A*, and the first."""
    values, resolution = drawn_map_values(DRIVE_MAP)
    # The planning grid of the planner's global costmap with nav2's defaults (CostmapSettings).
    planning = build_planning_grid(values, resolution, (0.0, 0.0, 0.0),
                                   robot_radius=COSTMAP.robot_radius,
                                   inflation_radius=INFLATION.inflation_radius,
                                   cost_scaling_factor=INFLATION.cost_scaling_factor)
    geometry = bench.publish(planning.blocked, values, resolution)
    travel, cols = travel_of(planning.costs), planning.blocked.shape[1]
    step = int(round(DRIVE_STEP_M / resolution))
    # The office is there once a wall of it, free on the map before, is said to be occupied.
    rows, cols = min(before.shape[0], planning.blocked.shape[0]), \
        min(before.shape[1], planning.blocked.shape[1])
    walls = np.argwhere(planning.blocked[:rows, :cols] & ~before[:rows, :cols])
    probe = (int(walls[0][0]), int(walls[0][1]))
    while bench.plan(geometry, probe, probe)[2].error_code != \
            ComputePathToPose.Result.START_OCCUPIED:
        pass
    planned, ended, scratch, first = [], [], [], []
    for start, goal in goal_pairs(planning.blocked, runs):
        took, _, result = bench.plan(geometry, start, goal)
        assert result.error_code == 0, result.error_msg
        first.append(took)
        cells = [geometry.cell_of(p.pose.position.x, p.pose.position.y)
                 for p in result.path.poses]
        for along in range(step, len(cells) - 1, step):
            _, to_end, again = bench.plan(geometry, cells[along], goal)
            assert again.error_code == 0, again.error_msg
            planned.append(again.planning_time.sec + again.planning_time.nanosec * 1e-9)
            ended.append(to_end)
            began = time.perf_counter()
            astar(planning.blocked, travel, index(cols, cells[along]), index(cols, goal), 8)
            scratch.append(time.perf_counter() - began)
    return (statistics.median(planned), statistics.median(ended), statistics.median(scratch),
            statistics.median(first), len(planned))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--runs', type=int, default=5, help='runs of each (default 5)')
    runs = parser.parse_args().runs
    planner = subprocess.Popen(
        [sys.executable, '-m', 'aeq_ros.nodes.planner', '--ros-args', '-p',
         'bond_heartbeat_period:=0.0'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rclpy.init()
    bench = Bench()
    try:
        bench.bring_up()
        blocked = random_map(316, 316, 0.1, 2).blocked
        geometry = bench.publish(blocked)
        first, repeat, repeat_end = [], [], []
        for start, goal in goal_pairs(blocked, runs):
            took, _, result = bench.plan(geometry, start, goal)
            assert result.error_code == 0, result.error_msg
            first.append(took)
            took, ended, again = bench.plan(geometry, start, goal)
            assert [p.pose.position for p in again.path.poses] == \
                [p.pose.position for p in result.path.poses]
            repeat.append(took)
            repeat_end.append(ended)
        maze_grid = maze(MAZE_SIDE, MAZE_SIDE, 5)
        geometry = bench.publish(maze_grid.blocked)
        # The maze is there once a wall of it, free on the random map, is said to be occupied.
        rows, cols = min(MAZE_SIDE, blocked.shape[0]), min(MAZE_SIDE, blocked.shape[1])
        walls = np.argwhere(maze_grid.blocked[:rows, :cols] & ~blocked[:rows, :cols])
        probe = (int(walls[0][0]), int(walls[0][1]))
        while bench.plan(geometry, probe, probe)[2].error_code != \
                ComputePathToPose.Result.START_OCCUPIED:
            pass
        cancel = [bench.cancel(geometry, maze_grid.start, maze_grid.goal) for _ in range(runs)]
        planned, ended, scratch, drive_first, replans = drive(bench, runs, maze_grid.blocked)
    finally:
        planner.terminate()
        planner.wait()
    cells = blocked.size
    print(f'planner on a 316 x 316 random map ({cells} cells, {int((~blocked).sum())} free), '
          f'{runs} runs, medians:')
    print(f'  first answer (a new far-apart goal, trained): {statistics.median(first):.3f} s '
          f'(each: {", ".join(f"{t:.3f}" for t in first)})')
    print(f'  repeat (the same goal again, from what was learned): '
          f'{statistics.median(repeat_end) * 1e3:.1f} ms to its SUCCEEDED status, '
          f'{statistics.median(repeat) * 1e3:.1f} ms to its result in this Python client '
          '(which alone takes about 45 ms to read a path of 600 poses; a C++ client, as '
          'bt_navigator, does not)')
    print(f'  cancel ({MAZE_SIDE} x {MAZE_SIDE} maze, cancel request to canceled result): '
          f'{statistics.median(cancel) * 1e3:.1f} ms')
    print(f'  driving on {DRIVE_MAP} at 0.05 m ({replans} replans, the start {DRIVE_STEP_M:g} m '
          f'further along each time): planning_time {planned * 1e3:.2f} ms, '
          f'{ended * 1e3:.1f} ms to SUCCEEDED; compiled A* from scratch {scratch * 1e3:.2f} ms '
          f'(planning_time / A*: {planned / scratch:.2f}x); the first goal {drive_first:.3f} s')


if __name__ == '__main__':
    main()
