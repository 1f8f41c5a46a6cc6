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

"""nav2's global costmap <-> ROS messages: nav2_msgs/Costmap, its OccupancyGrid, a LaserScan."""

from aeq_ros.core.serving.costmap import GlobalCostmap, occupancy_of_costs
from aeq_ros.core.serving.obstacle_layer import scan_points
from aeq_ros.core.serving.tf_buffer import TfBuffer
from aeq_ros.messages.geometry import info_of
from aeq_ros.messages.maps import values_to_occupancy
from aeq_ros.nodes.tf_listener import stamp_seconds
from nav2_msgs.msg import Costmap, CostmapMetaData
import numpy as np


def costmap_msg(costmap: GlobalCostmap, stamp, layer: str = 'master') -> Costmap:
    """Return the master costmap as nav2_msgs/Costmap (costmap_raw, get_costmap)."""
    geometry, info = costmap.geometry, info_of(costmap.geometry)
    msg = Costmap()
    msg.header.frame_id, msg.header.stamp = costmap.settings.global_frame, stamp
    msg.metadata = CostmapMetaData(map_load_time=stamp, update_time=stamp, layer=layer,
                                   resolution=float(geometry.resolution),
                                   size_x=int(geometry.cols), size_y=int(geometry.rows),
                                   origin=info.origin)
    msg.data = np.ascontiguousarray(costmap.costs).ravel().tolist()
    return msg


def costmap_occupancy(costmap: GlobalCostmap, stamp):
    """Return the master costmap as the OccupancyGrid nav2 publishes on ``costmap``."""
    g = costmap.geometry
    return values_to_occupancy(occupancy_of_costs(costmap.costs), g.resolution,
                               (g.origin_x, g.origin_y, g.origin_yaw),
                               costmap.settings.global_frame, stamp)


def scan_in_frame(scan, buffer: TfBuffer, frame: str, tolerance: float, sensor_frame: str = ''):
    """Return a LaserScan's sensor (x, y) and end points in ``frame`` at its stamp (TF)."""
    where = buffer.lookup(frame, sensor_frame or scan.header.frame_id,
                          stamp_seconds(scan.header.stamp), tolerance)
    return scan_points(scan.ranges, scan.angle_min, scan.angle_increment, scan.range_min,
                       scan.range_max, where.translation, where.rotation)
