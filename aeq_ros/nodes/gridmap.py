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
The grid-map publisher: a built-in scene, a scene file or a map_server map, with start and goal.

Publishes map (OccupancyGrid), aeq/start and aeq/goal (PoseStamped at cell centres), all latched
as nav2's map_server latches its map, and again whenever its parameters change.
"""

from aeq_ros import conversions
from aeq_ros.core.config import GridmapConfig
from aeq_ros.core.grid import load_scene, SceneError
from aeq_ros.core.mapfile import load_map_yaml, MapFileError
from aeq_ros.nodes.entry import main_of
from aeq_ros.parameters import apply_changes, declare_settings, refusal
from aeq_ros.topics import LATCHED
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
import numpy as np
from rclpy.node import Node


class GridMap(Node):
    """Publish one grid map with its start and goal."""

    def __init__(self):
        super().__init__('gridmap')
        self.config = declare_settings(self, GridmapConfig)
        self.map_pub = self.create_publisher(OccupancyGrid, 'map', LATCHED)
        self.start_pub = self.create_publisher(PoseStamped, 'aeq/start', LATCHED)
        self.goal_pub = self.create_publisher(PoseStamped, 'aeq/goal', LATCHED)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.add_post_set_parameters_callback(lambda parameters: self.publish())
        self.publish()

    def load(self, config: GridmapConfig):
        """Return the map message and the start and goal poses (None where the source has none)."""
        stamp = self.get_clock().now().to_msg()
        if config.map_yaml:
            data = load_map_yaml(config.map_yaml)
            msg = conversions.values_to_occupancy(data.values, data.resolution, data.origin,
                                                  config.frame_id, stamp)
            scene_start = scene_goal = None
        else:
            grid = load_scene(config.scene)
            msg = conversions.grid_to_occupancy(grid, config.resolution, config.origin,
                                                config.frame_id, stamp)
            scene_start, scene_goal = grid.start, grid.goal
        poses = []
        for xy, cell in ((config.start, scene_start), (config.goal, scene_goal)):
            if xy:
                pose = PoseStamped()
                pose.header.frame_id, pose.header.stamp = config.frame_id, stamp
                pose.pose.position.x, pose.pose.position.y = xy
                pose.pose.orientation.w = 1.0
                poses.append(pose)
            else:
                poses.append(None if cell is None else conversions.cell_pose(
                    cell, msg.info, config.frame_id, stamp))
        return msg, poses[0], poses[1]

    def publish(self) -> None:
        try:
            msg, start, goal = self.load(self.config)
        except (SceneError, MapFileError) as error:
            self.get_logger().error(f'cannot publish a map: {error}')
            return
        self.map_pub.publish(msg)
        values = np.asarray(msg.data)
        summary = (f'{msg.info.width} x {msg.info.height} cells at {msg.info.resolution} m, '
                   f'{int(np.sum(values == 100))} at 100 (occupied), '
                   f'{int(np.sum((values > 0) & (values < 100)))} between 1 and 99, '
                   f'{int(np.sum(values < 0))} unknown')
        for pose, publisher, what in ((start, self.start_pub, 'start'),
                                      (goal, self.goal_pub, 'goal')):
            if pose is None:
                self.get_logger().warn(f'no {what}: set the {what} parameter or use RViz')
            else:
                publisher.publish(pose)
                summary += f'; {what} ({pose.pose.position.x:.2f}, {pose.pose.position.y:.2f})'
        self.get_logger().info(f'published {self.config.map_yaml or self.config.scene}: '
                               f'{summary}')

    def on_set_parameters(self, parameters):
        candidate, problems = apply_changes(self.config, parameters)
        if not problems:
            try:  # refuse a scene or map file that cannot be loaded, keeping the old one
                self.load(candidate)
            except (SceneError, MapFileError) as error:
                problems = [str(error)]
        if not problems:
            self.config = candidate
        return refusal(problems)


main = main_of(GridMap)

if __name__ == '__main__':
    main()
