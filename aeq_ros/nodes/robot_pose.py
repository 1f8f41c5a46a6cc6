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
The robot's pose for goals with use_start false: TF, else a topic.

As nav2's planner_server, the pose is the transform from the map's frame to the robot's base
frame (``robot_base_frame``, base_link), looked up in aeq_ros.core.serving.tf_buffer's buffer that
``/tf`` and ``/tf_static`` feed (nodes.tf_listener); whenever TF has no such transform, the last
geometry_msgs/PoseWithCovarianceStamped on ``pose_topic`` (amcl_pose, as amcl publishes it:
reliable, transient local).
"""

from typing import Optional, Tuple

from aeq_ros.core.serving.session import PoseInput
from aeq_ros.core.serving.tf_buffer import robot_pose, TfBuffer, TransformError
from aeq_ros.messages.geometry import pose_input
from aeq_ros.nodes.tf_listener import TfListener
from aeq_ros.topics import LATCHED
from geometry_msgs.msg import PoseWithCovarianceStamped

TRANSFORM_TOLERANCE = 0.3  # seconds: nav2's costmap default


def pose_topic_problem(node, topic: str) -> Optional[str]:
    """Say why ``topic`` cannot be the pose topic of ``node`` (None when it can)."""
    try:
        node.resolve_topic_name(topic)
    except Exception as error:  # noqa: B902 (rcl's name checks raise several types)
        return f'pose_topic {topic!r} is not a valid topic name: {str(error).splitlines()[0]}'
    return None


class RobotPose:
    """Where the robot is, in the map's frame, or why that is not known."""

    def __init__(self, node, topic: str, base_frame: str, buffer: Optional[TfBuffer] = None,
                 tolerance: float = TRANSFORM_TOLERANCE):
        self.base_frame, self.tolerance = base_frame, tolerance
        self.last: Optional[PoseInput] = None
        self.topic = node.resolve_topic_name(topic)
        self.subscription = node.create_subscription(PoseWithCovarianceStamped, topic,
                                                     self._on_pose, LATCHED)
        # A buffer of its own unless one is shared (the costmap's); then the owner feeds it.
        self.buffer = buffer if buffer is not None else TfBuffer()
        self.listener = TfListener(node, self.buffer) if buffer is None else None

    def close(self, node) -> None:
        """Remove the subscriptions (the node's cleanup)."""
        node.destroy_subscription(self.subscription)
        if self.listener is not None:
            self.listener.close()

    def _on_pose(self, msg: PoseWithCovarianceStamped) -> None:
        self.last = pose_input(msg)

    def pose(self, map_frame: str) -> Tuple[Optional[PoseInput], str]:
        """Return where the robot is (None if unknown) and why that is unknown."""
        try:
            where = robot_pose(self.buffer, map_frame, self.base_frame, self.tolerance)
            return PoseInput(where.x, where.y, map_frame), ''
        except TransformError as error:
            tf_problem = f'TF has no {map_frame} to {self.base_frame}: {error.nav2_message()}; '
        if self.last is None:
            return None, (f'{tf_problem}no robot pose on {self.topic} yet (use_start false '
                          'needs one)')
        return self.last, ''
