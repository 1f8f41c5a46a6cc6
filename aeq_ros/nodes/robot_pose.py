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
The robot's pose for goals with use_start false: TF where tf2_ros is installed, else a topic.

As nav2's planner_server, the pose is the transform from the map's frame to the robot's base
frame (``robot_base_frame``, base_link) where tf2_ros is importable (a Jazzy install); otherwise,
and whenever TF has no such transform, the last geometry_msgs/PoseWithCovarianceStamped on
``pose_topic`` (amcl_pose, as amcl publishes it: reliable, transient local).
"""

from typing import Optional, Tuple

from aeq_ros.core.session import PoseInput
from aeq_ros.messages.geometry import pose_input
from aeq_ros.topics import LATCHED
from geometry_msgs.msg import PoseWithCovarianceStamped
from rclpy.time import Time

try:
    from tf2_ros import Buffer, TransformListener
except ImportError:  # not on the PyPI registries: the topic alone
    Buffer = TransformListener = None


def pose_topic_problem(node, topic: str) -> Optional[str]:
    """Say why ``topic`` cannot be the pose topic of ``node`` (None when it can)."""
    try:
        node.resolve_topic_name(topic)
    except Exception as error:  # noqa: B902 (rcl's name checks raise several types)
        return f'pose_topic {topic!r} is not a valid topic name: {str(error).splitlines()[0]}'
    return None


class RobotPose:
    """Where the robot is, in the map's frame, or why that is not known."""

    def __init__(self, node, topic: str, base_frame: str):
        self.base_frame = base_frame
        self.last: Optional[PoseInput] = None
        self.topic = node.resolve_topic_name(topic)
        self.subscription = node.create_subscription(PoseWithCovarianceStamped, topic,
                                                     self._on_pose, LATCHED)
        self.buffer = Buffer() if Buffer is not None else None
        self.listener = TransformListener(self.buffer, node) if Buffer is not None else None

    def close(self, node) -> None:
        """Remove the subscriptions (the node's cleanup)."""
        node.destroy_subscription(self.subscription)
        if self.listener is not None:
            self.listener.unregister()

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        self.last = pose_input(msg)

    def pose(self, map_frame: str) -> Tuple[Optional[PoseInput], str]:
        """Return where the robot is (None if unknown) and why that is unknown."""
        if self.buffer is not None:
            try:
                where = self.buffer.lookup_transform(map_frame, self.base_frame, Time())
                return PoseInput(where.transform.translation.x, where.transform.translation.y,
                                 map_frame), ''
            except Exception as error:  # noqa: B902 (tf2's lookup errors; the topic may have it)
                tf_problem = f'TF has no {map_frame} to {self.base_frame}: {error}; '
        else:
            tf_problem = 'tf2_ros is not installed; '
        if self.last is None:
            return None, (f'{tf_problem}no robot pose on {self.topic} yet (use_start false '
                          'needs one)')
        return self.last, ''
