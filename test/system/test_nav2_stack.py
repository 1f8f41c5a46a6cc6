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
The planner in a nav2 stack: bt_navigator's calls over real DDS, the robot's pose on /tf only.

The planner process reads nav2_bringup's jazzy nav2_params.yaml (test/data, its planner_server
and global_costmap sections unchanged) and is brought up as nav2's lifecycle_manager does
(configure, activate, bond). The test then plays bt_navigator and a robot: map -> odom ->
base_link on /tf (odom moving), ComputePathToPose with use_start false while the robot follows
each plan, a goal stamped in odom, a LaserScan from base_link that shows a box on the path
(the next plan goes around it), clear_entirely_global_costmap (the box goes),
ComputePathThroughPoses through two poses and IsPathValid on the plan made before the box.
Each plan is least-cost on the costmap it was planned on (core.maps.search.least_cost_path on the
costmap_raw of that moment).
"""

import math
import os

from aeq_ros.core.learning.trainer import travel_costs
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.plan_measures import plan_measures
from aeq_ros.core.maps.planning_grid import GridGeometry, planning_grid_from_costs
from aeq_ros.core.maps.search import least_cost_path
from aeq_ros.core.serving.goals import PlannerTrainingConfig
from aeq_ros.messages.geometry import path_cells
from aeq_ros.messages.maps import values_to_occupancy
from aeq_ros.topics import LATCHED
from conftest import REPO  # noqa: I100 (the tests' own module)
from geometry_msgs.msg import PoseStamped, TransformStamped
import numpy as np
import pytest
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan

pytest.importorskip('nav2_msgs.action', reason='nav2_msgs is not built: `make interfaces`')
pytest.importorskip('tf2_msgs.msg', reason='tf2_msgs is not built: `make interfaces`')

from nav2_msgs.action import ComputePathThroughPoses  # noqa: E402, I100 (these need the builds)
from nav2_msgs.msg import Costmap  # noqa: E402
from nav2_msgs.srv import ClearEntireCostmap, IsPathValid  # noqa: E402
from nav_msgs.msg import OccupancyGrid  # noqa: E402
from rclpy.action import ActionClient  # noqa: E402
from test_planner_node import Manager, Navigator  # noqa: E402
from tf2_msgs.msg import TFMessage  # noqa: E402

PARAMS = os.path.join(REPO, 'test', 'data', 'nav2_params_jazzy.yaml')
RESOLUTION = 0.05
ROOM = np.zeros((60, 120), dtype=np.int8)  # 6 m x 3 m, row 0 at the origin, walls around
ROOM[[0, -1], :] = ROOM[:, [0, -1]] = 100
GOAL = (5.0, 1.5)
BOX = (3.0, 1.5)  # the box's centre, map frame; 0.3 m a side


def goal_pose(x, y, yaw=0.0):
    msg = PoseStamped()
    msg.header.frame_id = 'map'
    msg.pose.position.x, msg.pose.position.y = x, y
    msg.pose.orientation.z, msg.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


class Robot:
    """A robot on /tf: odom drifting in the map (localization), base_link moving in odom."""

    def __init__(self, test):
        self.test, self.x, self.y, self.odom = test, 1.0, 1.5, (0.5, 0.0)
        self.tf = test.node.create_publisher(TFMessage, '/tf', 100)
        self.scans = test.node.create_publisher(LaserScan, '/scan', qos_profile_sensor_data)

    def transform(self, parent, child, x, y, stamp):
        msg = TransformStamped()
        msg.header.frame_id, msg.child_frame_id, msg.header.stamp = parent, child, stamp
        msg.transform.translation.x, msg.transform.translation.y = x, y
        msg.transform.rotation.w = 1.0
        return msg

    def publish(self, box=False):
        stamp = self.test.node.get_clock().now().to_msg()
        self.tf.publish(TFMessage(transforms=[
            self.transform('map', 'odom', *self.odom, stamp),
            self.transform('odom', 'base_link', self.x - self.odom[0], self.y - self.odom[1],
                           stamp)]))
        if box:
            self.scans.publish(self.box_scan(stamp))

    def box_scan(self, stamp):
        """Return a 360-beam scan from base_link (facing +x) whose beams hit the box's face."""
        scan = LaserScan()
        scan.header.frame_id, scan.header.stamp = 'base_link', stamp
        scan.angle_min, scan.angle_increment = -math.pi, 2 * math.pi / 360
        scan.range_min, scan.range_max = 0.1, 10.0
        face = BOX[0] - 0.15 - self.x
        ranges = []
        for beam in range(360):
            angle = scan.angle_min + beam * scan.angle_increment
            hit = face / math.cos(angle) if math.cos(angle) > 0 else math.inf
            across = self.y + hit * math.sin(angle)
            ranges.append(hit if abs(across - BOX[1]) <= 0.15 else math.inf)
        scan.ranges = ranges
        return scan


def least_cost_check(plan, costmap):
    """Assert the plan is least-cost on a costmap_raw, for the learner's moves and costs."""
    costs = np.asarray(costmap.data, dtype=np.uint8).reshape(costmap.metadata.size_y,
                                                             costmap.metadata.size_x)
    config = PlannerTrainingConfig()
    origin = (costmap.metadata.origin.position.x, costmap.metadata.origin.position.y, 0.0)
    planning = planning_grid_from_costs(costs, costmap.metadata.resolution, origin,
                                        config.planning_resolution, config.unknown_is_free)
    cells = path_cells(plan, planning.geometry)
    assert None not in cells and all(not planning.blocked[cell] for cell in cells)
    grid = Grid(planning.blocked, cells[0], cells[-1], 'costmap', planning.costs)
    travel = travel_costs(grid, config)  # the moves' costs the learner plans on
    best, _ = least_cost_path(grid, config.connectivity, travel if travel.shape[0] > 1 else None)
    unit = GridGeometry(1.0, 0.0, 0.0, 0.0, *planning.blocked.shape)
    assert plan_measures(cells, unit, travel, np.zeros((0, 2)))['path_cost'] == \
        pytest.approx(best, rel=1e-6)
    return cells


def box_blocked(costmap):
    """Return whether the box's centre is blocked (inscribed or lethal) on a costmap_raw."""
    col = int((BOX[0] - costmap.metadata.origin.position.x) / costmap.metadata.resolution)
    row = int((BOX[1] - costmap.metadata.origin.position.y) / costmap.metadata.resolution)
    return costmap.data[row * costmap.metadata.size_x + col] >= 253


def near_box(plan):
    """Return whether a plan comes within 0.1 m of the box's face the laser sees."""
    face_x = BOX[0] - 0.15
    return any(math.hypot(p.pose.position.x - face_x,
                          max(0.0, abs(p.pose.position.y - BOX[1]) - 0.15)) < 0.1
               for p in plan.poses)


def test_bt_navigators_calls_with_the_pose_on_tf_a_box_seen_and_cleared(start_node, client):
    planner = start_node('planner_server', module='aeq_ros.nodes.planner', params_file=PARAMS)
    test = client()
    robot = Robot(test)
    rooms = test.node.create_publisher(OccupancyGrid, '/map', LATCHED)
    rooms.publish(values_to_occupancy(ROOM, RESOLUTION, (0.0, 0.0, 0.0), 'map',
                                      test.node.get_clock().now().to_msg()))
    raws = test.subscribe(Costmap, '/global_costmap/costmap_raw', LATCHED)
    Manager(test).startup()
    navigator = Navigator(test)
    test.wait_for(lambda: raws, what='the global costmap')
    plans = []
    for _ in range(3):  # bt_navigator's replanning while the robot follows the plan
        robot.publish()
        status, result = navigator.plan(goal_pose(*GOAL, yaw=1.0))  # use_start false
        assert result.error_code == 0, result.error_msg
        plan = result.path
        first, last = plan.poses[0].pose.position, plan.poses[-1].pose
        assert math.hypot(first.x - robot.x, first.y - robot.y) < 0.1  # from the robot (TF)
        assert math.hypot(last.position.x - GOAL[0], last.position.y - GOAL[1]) < 0.1
        assert last.orientation.z == pytest.approx(math.sin(0.5))  # the goal's heading
        least_cost_check(plan, raws[-1])
        plans.append(plan)
        ahead = plan.poses[min(8, len(plan.poses) - 1)].pose.position
        robot.x, robot.y = ahead.x, ahead.y
        robot.odom = (robot.odom[0] + 0.03, robot.odom[1] - 0.02)  # odom moves in the map
    # A goal stamped in odom is moved into the map's frame with TF.
    robot.publish()
    in_odom = goal_pose(GOAL[0] - robot.odom[0], GOAL[1] - robot.odom[1])
    in_odom.header.frame_id = 'odom'
    status, result = navigator.plan(in_odom)
    assert result.error_code == 0, result.error_msg
    last = result.path.poses[-1].pose.position
    assert math.hypot(last.x - GOAL[0], last.y - GOAL[1]) < 0.1
    assert result.path.header.frame_id == 'map'
    assert near_box(plans[-1])  # the straight way, where the box will be
    # The box, seen by the laser, comes into the costmap at its next update.
    test.wait_for(lambda: robot.publish(box=True) or box_blocked(raws[-1]), 30.0,
                  'the box in the costmap')
    seen = raws[-1]
    robot.publish()
    status, result = navigator.plan(goal_pose(*GOAL))
    assert result.error_code == 0, result.error_msg
    least_cost_check(result.path, seen)
    assert not near_box(result.path), 'the plan goes around the box'
    validity = test.node.create_client(IsPathValid, '/is_path_valid')
    test.wait_for(validity.service_is_ready, what='is_path_valid')
    for path, valid in ((plans[-1], False), (result.path, True)):
        future = validity.call_async(IsPathValid.Request(path=path))
        test.wait_for(future.done, what='is_path_valid')
        assert future.result().is_valid == valid
    clear = test.node.create_client(ClearEntireCostmap,
                                    '/global_costmap/clear_entirely_global_costmap')
    test.wait_for(clear.service_is_ready, what='clear_entirely_global_costmap')
    future = clear.call_async(ClearEntireCostmap.Request())
    test.wait_for(future.done, what='clear_entirely_global_costmap')
    test.wait_for(lambda: not box_blocked(raws[-1]), what='the box cleared')
    status, result = navigator.plan(goal_pose(*GOAL))
    assert result.error_code == 0 and near_box(result.path), 'straight again'
    through = ActionClient(test.node, ComputePathThroughPoses, '/compute_path_through_poses')
    test.wait_for(through.server_is_ready, what='compute_path_through_poses')
    via, end = goal_pose(2.0, 2.5), goal_pose(4.5, 0.5)
    sent = through.send_goal_async(ComputePathThroughPoses.Goal(goals=[via, end],
                                                                planner_id='GridBased'))
    test.wait_for(sent.done, what='the goal accepted')
    answer = sent.result().get_result_async()
    test.wait_for(answer.done, 60.0, 'the path through two poses')
    path = answer.result().result.path
    assert answer.result().result.error_code == 0, answer.result().result.error_msg
    assert min(math.hypot(p.pose.position.x - 2.0, p.pose.position.y - 2.5)
               for p in path.poses) < 0.1
    assert math.hypot(path.poses[-1].pose.position.x - 4.5,
                      path.poses[-1].pose.position.y - 0.5) < 0.1
    assert planner.alive()
