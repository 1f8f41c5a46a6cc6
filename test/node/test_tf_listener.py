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

"""nodes/tf_listener.py and nodes/robot_pose.py: the robot's pose from /tf and /tf_static."""

import math

from aeq_ros.nodes.robot_pose import RobotPose
from aeq_ros.nodes.tf_listener import TF_QOS, TF_STATIC_QOS
from geometry_msgs.msg import TransformStamped
import pytest
from rclpy.node import Node
from tf2_msgs.msg import TFMessage


def transform(parent, child, x, y, yaw, stamp):
    msg = TransformStamped()
    msg.header.frame_id, msg.child_frame_id = parent, child
    msg.header.stamp = stamp
    msg.transform.translation.x, msg.transform.translation.y = x, y
    msg.transform.rotation.z, msg.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def test_the_robot_pose_comes_from_tf_through_map_odom_base_link(graph):
    node = graph.add(Node, node_name='tf_listener_under_test')
    robot = RobotPose(node, 'amcl_pose', 'base_link')
    client = graph.client()
    pose, why = robot.pose('map')
    assert pose is None and 'TF has no map to base_link: No Transform available' in why
    # /tf_static first, before anything listens for it again: transient local keeps it.
    static = client.node.create_publisher(TFMessage, '/tf_static', TF_STATIC_QOS)
    dynamic = client.node.create_publisher(TFMessage, '/tf', TF_QOS)
    now = client.node.get_clock().now().to_msg()
    static.publish(TFMessage(transforms=[transform('map', 'odom', 1.0, 2.0, math.pi / 2, now)]))
    client.wait_for(lambda: dynamic.get_subscription_count() > 0, what='a /tf subscriber')
    for step in range(3):
        later = client.node.get_clock().now().to_msg()
        dynamic.publish(TFMessage(transforms=[transform('odom', 'base_link', float(step), 0.0,
                                                        0.0, later)]))
        client.wait_for(lambda: robot.pose('map')[0] is not None and
                        abs(robot.pose('map')[0].y - (2.0 + step)) < 1e-9,
                        what=f'the robot at odom x {step}')
    pose, why = robot.pose('map')
    assert (pose.x, pose.y) == pytest.approx((1.0, 4.0)) and (pose.frame_id, why) == ('map', '')
    robot.close(node)
