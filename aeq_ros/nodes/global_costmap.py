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
nav2's global costmap: a lifecycle node ``global_costmap/global_costmap`` the planner owns.

As nav2's Costmap2DROS in planner_server: created and configured with the planner, in its
executor. Its parameters are nav2's (the ``global_costmap`` section of nav2_params.yaml);
the layers are aeq_ros.core.serving.costmap's. It subscribes the map (reliable, transient local)
and each LaserScan of ``observation_sources`` (sensor data QoS), updates at ``update_frequency``
(each update handed to ``on_update``: the planner's new map input), publishes ``costmap``
(OccupancyGrid) and ``costmap_raw`` (nav2_msgs/Costmap) at ``publish_frequency``, and serves
``clear_entirely_global_costmap``, ``clear_around_global_costmap``,
``clear_except_global_costmap`` and ``get_costmap``.
"""

import threading

from aeq_ros.core.config import LearnerNodeConfig
from aeq_ros.core.serving.costmap import CostmapSettings, GlobalCostmap, layers_of, PLUGINS
from aeq_ros.core.serving.tf_buffer import robot_pose, TfBuffer, TransformError
from aeq_ros.messages.costmaps import costmap_msg, costmap_occupancy, scan_in_frame
from aeq_ros.messages.geometry import geometry_of
from aeq_ros.messages.maps import map_problem, occupancy_values_bottom_up
from aeq_ros.parameters import declare_settings
from aeq_ros.topics import LATCHED
from nav2_msgs.msg import Costmap
from nav2_msgs.srv import (ClearCostmapAroundRobot, ClearCostmapExceptRegion,
                           ClearEntireCostmap, GetCostmap)
from nav_msgs.msg import OccupancyGrid
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan


class GlobalCostmapNode(LifecycleNode):
    """The global costmap's layers on ROS: map, scans, TF in; costmaps and services out."""

    def __init__(self, parent_namespace: str = '', buffer: TfBuffer = None, on_update=None,
                 namespace: str = '', **kwargs):
        super().__init__('global_costmap',
                         namespace=namespace or f'{parent_namespace}/global_costmap', **kwargs)
        self.parent, self.buffer = parent_namespace, buffer or TfBuffer()
        self.on_update, self.lock = on_update, threading.Lock()
        self.settings = declare_settings(self, CostmapSettings)
        plugins = self.declare_parameter('plugins', PLUGINS).value
        self.problem = ''
        try:
            self.layers = layers_of(plugins, self._read)
        except ValueError as error:  # refused at configure, with the reason
            self.layers, self.problem = layers_of([], self._read), str(error)
        for warning in self.layers.warnings:
            self.get_logger().warn(warning)
        self.costmap, self.scans, self.pending, self.made = None, {}, None, []
        # A new map must reach a goal that plans now, whatever else the costmap is doing.
        self.map_group = MutuallyExclusiveCallbackGroup()
        # The planner that owns it sets its own bound and hears of a refused map.
        self.max_cells, self.on_refused = LearnerNodeConfig().max_cells, None

    def _read(self, name, default):
        if not self.has_parameter(name):
            self.declare_parameter(name, default, ParameterDescriptor(dynamic_typing=True))
        return self.get_parameter(name).value

    def _topic(self, topic: str) -> str:
        return topic if topic.startswith('/') else f'{self.parent}/{topic}'  # nav2's join

    def on_configure(self, state) -> TransitionCallbackReturn:
        static = self.layers.static
        if static is None and not self.problem:
            self.problem = 'the global costmap needs static_layer'
        if not self.problem:
            try:
                self.costmap = GlobalCostmap(self.settings, self.layers.inflation,
                                             self.layers.sources, static)
            except ValueError as error:
                self.problem = str(error)
        if self.problem:
            self.get_logger().error(f'cannot configure: {self.problem}')
            return TransitionCallbackReturn.FAILURE
        self.made = [self.create_subscription(OccupancyGrid, self._topic(static.map_topic),
                                              self.on_map, LATCHED,
                                              callback_group=self.map_group)]
        for source in self.layers.sources:
            self.made.append(self.create_subscription(
                LaserScan, self._topic(source.topic),
                lambda msg, source=source: self.scans.__setitem__(source.name, (source, msg)),
                qos_profile_sensor_data))
        self.costmap_pub = self.create_publisher(OccupancyGrid, 'costmap', LATCHED)
        self.raw_pub = self.create_publisher(Costmap, 'costmap_raw', LATCHED)
        name = self.get_name()
        self.made += [
            self.create_service(ClearEntireCostmap, f'clear_entirely_{name}', self.clear_all),
            self.create_service(ClearCostmapAroundRobot, f'clear_around_{name}',
                                lambda request, response: self.clear_square(request, response,
                                                                            False)),
            self.create_service(ClearCostmapExceptRegion, f'clear_except_{name}',
                                lambda request, response: self.clear_square(request, response,
                                                                            True)),
            self.create_service(GetCostmap, 'get_costmap', self.get_costmap)]
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        self.update_timers = [
            self.create_timer(1.0 / self.settings.update_frequency, self.update),
            self.create_timer(1.0 / self.settings.publish_frequency, self.publish)]
        return super().on_activate(state)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        for timer in getattr(self, 'update_timers', []):
            self.destroy_timer(timer)
        self.update_timers = []
        return super().on_deactivate(state)

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        for timer in getattr(self, 'update_timers', []):  # from active, inactive or unconfigured
            self.destroy_timer(timer)
        self.update_timers = []
        return self.on_cleanup(state) if self.costmap is not None else \
            TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        for made in self.made:
            if hasattr(made, 'topic_name'):
                self.destroy_subscription(made)
            else:
                self.destroy_service(made)
        self.destroy_publisher(self.costmap_pub)
        self.destroy_publisher(self.raw_pub)
        self.made, self.costmap, self.scans = [], None, {}
        return TransitionCallbackReturn.SUCCESS

    def on_map(self, msg: OccupancyGrid) -> None:
        problem = map_problem(msg, self.max_cells)
        if problem:  # the last good map stays
            if self.on_refused is not None:
                self.on_refused(f'the map on {self.made[0].topic_name} was refused: {problem}')
            return self.get_logger().error(f'map refused: {problem}')
        with self.lock:
            self.costmap.set_map(occupancy_values_bottom_up(msg), geometry_of(msg.info))
        self.changed()

    def update(self) -> None:
        """Take the latest scan of each source into the obstacle layer; hand the result on."""
        if not self.ready() or not self.scans:
            return
        scans, self.scans = list(self.scans.values()), {}
        with self.lock:
            for source, scan in scans:
                try:
                    origin, points = scan_in_frame(scan, self.buffer,
                                                   self.settings.global_frame,
                                                   self.settings.transform_tolerance,
                                                   source.sensor_frame)
                except TransformError as error:
                    if error.kind == 'extrapolation' and 'future' in str(error):
                        # Its transform has not come yet: kept for the next update unless a
                        # newer scan comes first (nav2's tf2 message filter waits likewise).
                        self.scans.setdefault(source.name, (source, scan))
                        continue
                    self.get_logger().warn(f'{source.name} dropped: {error.nav2_message()}',
                                           throttle_duration_sec=5.0)
                    continue
                self.costmap.refresh(self.costmap.add_scan(origin, points, source))
        self.changed()

    def changed(self) -> None:
        """Hand the new costmap on (a copy: the next update does not change it)."""
        if self.on_update is not None:
            with self.lock:
                costs, geometry = self.costmap.costs.copy(), self.costmap.geometry
                values = self.costmap.map_values
            self.on_update(values, geometry, self.settings.global_frame, costs)

    def publish(self) -> None:
        """Publish costmap and costmap_raw (nav2's publish_frequency)."""
        if not self.ready():
            return
        stamp = self.get_clock().now().to_msg()
        with self.lock:
            grid, raw = costmap_occupancy(self.costmap, stamp), costmap_msg(self.costmap, stamp)
        self.costmap_pub.publish(grid)
        self.raw_pub.publish(raw)

    def ready(self) -> bool:
        """Say whether there is a costmap yet (configured, and a map received)."""
        return self.costmap is not None and self.costmap.geometry is not None

    def clear_all(self, request, response):
        if not self.ready():
            return response
        with self.lock:
            self.costmap.clear()
            self.scans = {}  # a scan taken before the clear is not marked after it
        self.changed()
        return response

    def clear_square(self, request, response, invert: bool):
        if not self.ready():
            return response
        try:
            pose = robot_pose(self.buffer, self.settings.global_frame,
                              self.settings.robot_base_frame, self.settings.transform_tolerance)
        except TransformError as error:
            self.get_logger().error(f'cannot clear around the robot: {error.nav2_message()}')
            return response
        with self.lock:
            self.costmap.clear(self.costmap.square_around(pose.x, pose.y,
                                                          request.reset_distance), invert)
        self.changed()
        return response

    def get_costmap(self, request, response):
        if not self.ready():
            return response
        with self.lock:  # nav2 ignores the specs and answers the whole costmap
            response.map = costmap_msg(self.costmap, self.get_clock().now().to_msg())
        return response
