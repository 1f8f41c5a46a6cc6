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

"""nodes/global_costmap.py: map, TF and a LaserScan in; costmaps and nav2's services out."""

import math

from aeq_ros.core.maps.planning_grid import LETHAL_OBSTACLE
from aeq_ros.core.serving.tf_buffer import TfBuffer
from aeq_ros.messages.maps import values_to_occupancy
from aeq_ros.nodes.global_costmap import GlobalCostmapNode
from aeq_ros.nodes.tf_listener import TF_QOS, TF_STATIC_QOS, TfListener
from aeq_ros.topics import LATCHED
from geometry_msgs.msg import TransformStamped
from nav2_msgs.msg import Costmap
from nav2_msgs.srv import ClearEntireCostmap, GetCostmap
from nav_msgs.msg import OccupancyGrid
import numpy as np
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage

PARAMETERS = {
    'robot_radius': 0.2, 'resolution': 0.1, 'track_unknown_space': True,
    'update_frequency': 20.0, 'publish_frequency': 20.0,
    'plugins': ['static_layer', 'obstacle_layer', 'voxel_layer', 'inflation_layer'],
    'static_layer.plugin': 'nav2_costmap_2d::StaticLayer',
    'obstacle_layer.plugin': 'nav2_costmap_2d::ObstacleLayer',
    'obstacle_layer.observation_sources': 'scan', 'obstacle_layer.scan.topic': '/scan',
    'obstacle_layer.scan.clearing': True, 'obstacle_layer.scan.marking': True,
    'voxel_layer.plugin': 'nav2_costmap_2d::VoxelLayer',
    'inflation_layer.plugin': 'nav2_costmap_2d::InflationLayer',
    'inflation_layer.inflation_radius': 0.5, 'inflation_layer.cost_scaling_factor': 3.0}


def transform(parent, child, x, stamp):
    msg = TransformStamped()
    msg.header.frame_id, msg.child_frame_id, msg.header.stamp = parent, child, stamp
    msg.transform.translation.x, msg.transform.rotation.w = x, 1.0
    return msg


def box_scan(stamp, distance):
    """Return a 360-beam scan from base_link: one beam straight ahead hits at ``distance``."""
    scan = LaserScan()
    scan.header.frame_id, scan.header.stamp = 'base_link', stamp
    scan.angle_min, scan.angle_increment = -math.pi, 2 * math.pi / 360
    scan.range_min, scan.range_max = 0.1, 10.0
    ranges = [math.inf] * 360
    ranges[180] = distance
    scan.ranges = ranges
    return scan


def test_a_scan_marks_the_costmap_and_clear_entirely_removes_it(graph):
    updates = []
    buffer = TfBuffer()
    node = graph.add(GlobalCostmapNode, PARAMETERS, buffer=buffer,
                     on_update=lambda *given: updates.append(given))
    TfListener(node, buffer)
    assert "plugin 'voxel_layer'" in graph.output()  # warned, not fatal
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert node.trigger_activate() == TransitionCallbackReturn.SUCCESS
    client = graph.client()
    grids = client.subscribe(OccupancyGrid, '/global_costmap/costmap', LATCHED)
    raws = client.subscribe(Costmap, '/global_costmap/costmap_raw', LATCHED)
    map_pub = client.node.create_publisher(OccupancyGrid, '/map', LATCHED)
    map_pub.publish(values_to_occupancy(np.zeros((40, 60), dtype=np.int8), 0.1,
                                        (0.0, 0.0, 0.0), 'map',
                                        client.node.get_clock().now().to_msg()))
    client.wait_for(lambda: updates, what='the costmap of the map')
    static = client.node.create_publisher(TFMessage, '/tf_static', TF_STATIC_QOS)
    dynamic = client.node.create_publisher(TFMessage, '/tf', TF_QOS)
    scans = client.node.create_publisher(LaserScan, '/scan', qos_profile_sensor_data)
    static.publish(TFMessage(transforms=[transform('map', 'odom', 1.0, client.node.get_clock()
                                                   .now().to_msg())]))
    client.wait_for(lambda: dynamic.get_subscription_count() and scans.get_subscription_count(),
                    what='the costmap subscribing')
    # The robot at map (1.05 + 1, 2.05): base_link 1 m along odom; the box 1.5 m ahead.
    marked = (20, 35)  # row 2.05 m, column 3.55 m

    def lethal_after_a_scan():  # the robot's pose and its scan, until the costmap has it
        now = client.node.get_clock().now().to_msg()
        moved = transform('odom', 'base_link', 1.05, now)
        moved.transform.translation.y = 2.05
        dynamic.publish(TFMessage(transforms=[moved]))
        scans.publish(box_scan(now, 1.5))
        return updates and updates[-1][3][marked] == LETHAL_OBSTACLE

    client.wait_for(lethal_after_a_scan, what='the box in the costmap')
    client.wait_for(lambda: grids and grids[-1].data[20 * 60 + 35] == 100 and raws and
                    raws[-1].data[20 * 60 + 35] == LETHAL_OBSTACLE, what='the costmaps')
    clear = client.node.create_client(ClearEntireCostmap,
                                      '/global_costmap/clear_entirely_global_costmap')
    getter = client.node.create_client(GetCostmap, '/global_costmap/get_costmap')
    # Scans still on their way when it cleared may mark it once more (as in nav2); none come
    # after them, so a clear after the last one leaves it clear.
    for _ in range(5):
        before = len(updates)
        future = clear.call_async(ClearEntireCostmap.Request())
        client.wait_for(future.done, what='clear_entirely_global_costmap')
        # Any update since the clear, not the last: a late scan may have marked it again.
        client.wait_for(lambda: any(update[3][marked] == 0 for update in updates[before:]),
                        what='the box cleared')
        answer = getter.call_async(GetCostmap.Request())
        client.wait_for(answer.done, what='get_costmap')
        got = answer.result().map
        if got.data[20 * 60 + 35] == 0:
            break
    assert (got.metadata.size_x, got.metadata.size_y, got.header.frame_id) == (60, 40, 'map')
    assert got.data[20 * 60 + 35] == 0
    assert node.trigger_deactivate() == TransitionCallbackReturn.SUCCESS
    assert node.trigger_cleanup() == TransitionCallbackReturn.SUCCESS


def test_bad_layer_parameters_refuse_configure_with_the_reason(graph):
    node = graph.add(GlobalCostmapNode, dict(PARAMETERS, **{
        'inflation_layer.inflation_radius': 0.1}))  # below robot_radius 0.2
    assert node.trigger_configure() == TransitionCallbackReturn.FAILURE
    assert 'inflation_radius (0.1 m) is below' in graph.output()
    source = graph.add(GlobalCostmapNode, dict(PARAMETERS, **{
        'obstacle_layer.scan.data_type': 'PointCloud2'}), namespace='/other')
    assert source.trigger_configure() == TransitionCallbackReturn.FAILURE
    assert 'only LaserScan is read' in graph.output()
