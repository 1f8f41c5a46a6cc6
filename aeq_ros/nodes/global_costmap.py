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
``clear_except_global_costmap`` and ``get_costmap``. What each callback decides is
aeq_ros.core.serving.costmap_updates'.
"""

from aeq_ros.core.config import LearnerNodeConfig
from aeq_ros.core.serving.costmap import CostmapSettings, PLUGINS
from aeq_ros.core.serving.costmap_updates import CostmapUpdates, layers_or_problem
from aeq_ros.core.serving.tf_buffer import TfBuffer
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
        self.on_update, self.settings = on_update, declare_settings(self, CostmapSettings)
        self.layers, self.problem = layers_or_problem(
            self.declare_parameter('plugins', PLUGINS).value, self._read)
        for warning in self.layers.warnings:
            self.get_logger().warn(warning)
        self.updates, self.made, self.update_timers = CostmapUpdates(), [], []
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
        self.problem = self.updates.configure(self.settings, self.layers, self.problem)
        if self.problem:
            self.get_logger().error(f'cannot configure: {self.problem}')
            return TransitionCallbackReturn.FAILURE
        self.made = [self.create_subscription(
            OccupancyGrid, self._topic(self.layers.static.map_topic), self.on_map, LATCHED,
            callback_group=self.map_group)]
        for source in self.layers.sources:
            self.made.append(self.create_subscription(
                LaserScan, self._topic(source.topic),
                lambda msg, source=source: self.updates.take_scan(source, msg),
                qos_profile_sensor_data))
        self.costmap_pub = self.create_publisher(OccupancyGrid, 'costmap', LATCHED)
        self.raw_pub = self.create_publisher(Costmap, 'costmap_raw', LATCHED)
        name = self.get_name()
        self.made += [self.create_service(kind, service, callback) for kind, service, callback in (
            (ClearEntireCostmap, f'clear_entirely_{name}', self.clear_all),
            (ClearCostmapAroundRobot, f'clear_around_{name}',
             lambda request, response: self.clear_square(request, response, False)),
            (ClearCostmapExceptRegion, f'clear_except_{name}',
             lambda request, response: self.clear_square(request, response, True)),
            (GetCostmap, 'get_costmap', self.get_costmap))]
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        self.update_timers = [
            self.create_timer(1.0 / self.settings.update_frequency, self.update),
            self.create_timer(1.0 / self.settings.publish_frequency, self.publish)]
        return super().on_activate(state)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self._stop_timers()
        return super().on_deactivate(state)

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self._stop_timers()  # from active, inactive or unconfigured
        return self.on_cleanup(state) if self.updates.costmap is not None else \
            TransitionCallbackReturn.SUCCESS

    def _stop_timers(self) -> None:
        for timer in self.update_timers:
            self.destroy_timer(timer)
        self.update_timers = []

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        for made in self.made:  # subscriptions, then services
            (self.destroy_subscription if hasattr(made, 'topic_name') else
             self.destroy_service)(made)
        self.destroy_publisher(self.costmap_pub)
        self.destroy_publisher(self.raw_pub)
        self.made = []
        self.updates.cleanup()
        return TransitionCallbackReturn.SUCCESS

    def on_map(self, msg: OccupancyGrid) -> None:
        problem = map_problem(msg, self.max_cells)
        if problem:  # the last good map stays
            if self.on_refused is not None:
                self.on_refused(f'the map on {self.made[0].topic_name} was refused: {problem}')
            return self.get_logger().error(f'map refused: {problem}')
        self.updates.set_map(occupancy_values_bottom_up(msg), geometry_of(msg.info))
        self.changed()

    def update(self) -> None:
        """Take the latest scan of each source into the obstacle layer; hand the result on."""
        settings = self.settings
        dropped = self.updates.update(lambda source, scan: scan_in_frame(
            scan, self.buffer, settings.global_frame, settings.transform_tolerance,
            source.sensor_frame))
        if dropped is None:
            return
        for source, error in dropped:
            self.get_logger().warn(f'{source.name} dropped: {error.nav2_message()}',
                                   throttle_duration_sec=5.0)
        self.changed()

    def changed(self) -> None:
        """Hand the new costmap on (a copy: the next update does not change it)."""
        if self.on_update is not None:
            values, geometry, costs = self.updates.snapshot()
            self.on_update(values, geometry, self.settings.global_frame, costs)

    def publish(self) -> None:
        """Publish costmap and costmap_raw (nav2's publish_frequency)."""
        if not self.updates.ready:
            return
        stamp, costmap = self.get_clock().now().to_msg(), self.updates.costmap
        with self.updates.lock:
            grid, raw = costmap_occupancy(costmap, stamp), costmap_msg(costmap, stamp)
        self.costmap_pub.publish(grid)
        self.raw_pub.publish(raw)

    def clear_all(self, request, response):
        if self.updates.ready:
            self.updates.clear_all()
            self.changed()
        return response

    def clear_square(self, request, response, invert: bool):
        if not self.updates.ready:
            return response
        error = self.updates.clear_around_robot(self.buffer, request.reset_distance, invert)
        if error is not None:
            self.get_logger().error(f'cannot clear around the robot: {error.nav2_message()}')
        else:
            self.changed()
        return response

    def get_costmap(self, request, response):
        if self.updates.ready:
            with self.updates.lock:  # nav2 ignores the specs and answers the whole costmap
                response.map = costmap_msg(self.updates.costmap, self.get_clock().now().to_msg())
        return response
