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
The grid-map publisher: a scene, a generated map or a map_server map, with start and goal.

Publishes map (OccupancyGrid), aeq/start and aeq/goal (PoseStamped at cell centres), all latched
as nav2's map_server latches its map, and again whenever its parameters change. Serves
map_server's services under its own name: ~/map (GetMap) answers the map last published, and
~/load_map (LoadMap) loads a map_server YAML by setting map_yaml, so the start and goal
parameters stay in force; on any failure the old map stays. A map file named at run time must
lie in the folder the node was started with (core.files.start_up_folder); load_map answers
MAP_DOES_NOT_EXIST otherwise, as map_server does for a map_url it cannot use.
"""

from dataclasses import replace

from aeq_ros.core.config import GridmapConfig, LearnerNodeConfig
from aeq_ros.core.files import start_up_folder
from aeq_ros.core.maps.grid import SceneError
from aeq_ros.core.maps.map_source import (changed_map_problems, load_source, MAP_FILE,
                                          named_file, run_time_map_problem)
from aeq_ros.core.maps.mapfile import MapFileError, MISSING
from aeq_ros.messages.geometry import cell_pose
from aeq_ros.messages.load_map import load_map_result
from aeq_ros.messages.maps import grid_to_occupancy, occupancy_summary, values_to_occupancy
from aeq_ros.messages.pose_checks import pose_on_map_problem
from aeq_ros.nodes.entry import main_of
from aeq_ros.parameters import SettingsNode
from aeq_ros.topics import LATCHED
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap, LoadMap
from rclpy.node import Node
from rclpy.parameter import Parameter


class GridMap(SettingsNode, Node):
    """Publish one grid map with its start and goal; serve it and load others on request."""

    def __init__(self, **kwargs):
        super().__init__('gridmap', **kwargs)
        self.declare_all_settings(config=GridmapConfig)
        config = self.config
        self.map_folder = start_up_folder(config.map_folder, [
            config.map_yaml and named_file(config.map_yaml, MAP_FILE), named_file(config.scene)])
        self.map_msg = OccupancyGrid()  # the last map published (none yet: empty)
        self.loaded = None  # (settings, what load gave) checked by on_set_parameters
        self.map_pub = self.create_publisher(OccupancyGrid, 'map', LATCHED)
        self.start_pub = self.create_publisher(PoseStamped, 'aeq/start', LATCHED)
        self.goal_pub = self.create_publisher(PoseStamped, 'aeq/goal', LATCHED)
        self.create_service(GetMap, '~/map', self.on_get_map)
        self.create_service(LoadMap, '~/load_map', self.on_load_map)
        self.publish()

    def load(self, config: GridmapConfig):
        """Return the map message and the start and goal poses (None where the source has none)."""
        stamp = self.get_clock().now().to_msg()
        source = load_source(config.map_yaml or config.scene, LearnerNodeConfig.max_cells,
                             MAP_FILE if config.map_yaml else None)
        if source.data is not None:
            data = source.data
            msg = values_to_occupancy(data.values, data.resolution, data.origin,
                                      config.frame_id, stamp)
            scene_start = scene_goal = None
        else:
            grid = source.grid
            msg = grid_to_occupancy(grid, config.resolution, config.origin,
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
                poses.append(None if cell is None else cell_pose(
                    cell, msg.info, config.frame_id, stamp))
        return msg, poses[0], poses[1]

    def publish(self) -> None:
        try:
            if self.loaded is not None and self.loaded[0] == self.config:
                msg, start, goal = self.loaded[1]
            else:
                msg, start, goal = self.load(self.config)
        except (SceneError, MapFileError) as error:
            self.get_logger().error(f'cannot publish a map: {error}')
            return
        finally:
            self.loaded = None
        self.map_pub.publish(msg)
        self.map_msg = msg
        summary = occupancy_summary(msg)
        for pose, publisher, what in ((start, self.start_pub, 'start'),
                                      (goal, self.goal_pub, 'goal')):
            if pose is None:
                self.get_logger().warn(f'no {what}: set the {what} parameter or use RViz')
                continue
            publisher.publish(pose)
            summary += f'; {what} ({pose.pose.position.x:.2f}, {pose.pose.position.y:.2f})'
            problem = pose_on_map_problem(pose, msg, LearnerNodeConfig.occupied_from,
                                          what)
            if problem:
                self.get_logger().warn(f'{problem}, which the learner refuses by default: set '
                                       f'the {what} parameter or use RViz')
        self.get_logger().info(f'published {self.config.map_yaml or self.config.scene}: '
                               f'{summary}')

    def check_settings(self, candidates) -> list:
        candidate = candidates['config']
        problems = changed_map_problems(self.config, candidate, self.map_folder)
        if problems:  # never read
            return problems
        if self.loaded is None or self.loaded[0] != candidate:
            try:  # refuse a scene or map file that cannot be loaded, keeping the old one
                self.loaded = (candidate, self.load(candidate))
            except (SceneError, MapFileError) as error:
                return [str(error)]
        return []

    def settings_changed(self, previous) -> None:
        self.publish()

    def on_get_map(self, request, response):
        response.map = self.map_msg
        return response

    def on_load_map(self, request, response):
        url, problem = request.map_url, None
        response.result = LoadMap.Response.RESULT_UNDEFINED_FAILURE
        try:
            if not url:  # as map_server: an empty name is a map that does not exist
                raise MapFileError(url, 'no map_url given', MISSING)
            outside = run_time_map_problem(url, MAP_FILE, self.map_folder, 'map_url')
            if outside:  # never read
                raise MapFileError(url, outside, MISSING)
            candidate = replace(self.config, map_yaml=url)
            self.loaded = (candidate, self.load(candidate))  # on_set_parameters takes it
            outcome = self.set_parameters([Parameter('map_yaml', value=url)])[0]
            problem = None if outcome.successful else outcome.reason
        except MapFileError as error:
            response.result, problem = load_map_result(error), str(error)
        except Exception as error:  # anything else is map_server's UNDEFINED_FAILURE too
            problem = f'{type(error).__name__}: {error}'
        finally:
            self.loaded = None
        if problem:
            self.get_logger().error(f'LoadMap: keeping the old map: {problem}')
        else:
            response.map, response.result = self.map_msg, LoadMap.Response.RESULT_SUCCESS
            self.get_logger().info(f'LoadMap: loaded {url}')
        return response


main = main_of(GridMap)

if __name__ == '__main__':
    main()
