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
Feeds a core TfBuffer from ``/tf`` and ``/tf_static``, as tf2_ros's TransformListener does.

tf2's QoS: ``/tf`` reliable, volatile, depth 100; ``/tf_static`` reliable, transient local
(the static transforms published before it started arrive too). The names are absolute, as
tf2's. A transform the buffer refuses is logged and dropped; the others of its message stay.
"""

from aeq_ros.core.serving.tf_buffer import TfBuffer, Transform
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from tf2_msgs.msg import TFMessage

TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE)
TF_STATIC_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)


def stamp_seconds(stamp) -> float:
    """Return a builtin_interfaces/Time in seconds."""
    return stamp.sec + stamp.nanosec * 1e-9


class TfListener:
    """The subscriptions that fill a buffer."""

    def __init__(self, node, buffer: TfBuffer, callback_group=None):
        self.node, self.buffer = node, buffer
        # A group of its own (tf2's listener has a thread of its own): a busy node's default
        # group must not hold back the transforms its scans and goals wait for.
        callback_group = callback_group or MutuallyExclusiveCallbackGroup()
        self.subscriptions = [
            node.create_subscription(TFMessage, '/tf', lambda msg: self._on(msg, False),
                                     TF_QOS, callback_group=callback_group),
            node.create_subscription(TFMessage, '/tf_static', lambda msg: self._on(msg, True),
                                     TF_STATIC_QOS, callback_group=callback_group)]

    def _on(self, msg: TFMessage, static: bool) -> None:
        for one in msg.transforms:
            moved, turned = one.transform.translation, one.transform.rotation
            try:
                self.buffer.set_transform(
                    one.header.frame_id, one.child_frame_id, stamp_seconds(one.header.stamp),
                    Transform((moved.x, moved.y, moved.z),
                              (turned.x, turned.y, turned.z, turned.w)), static)
            except ValueError as error:
                self.node.get_logger().warn(f'transform dropped: {error}',
                                            throttle_duration_sec=5.0)

    def close(self) -> None:
        """Remove the subscriptions."""
        for subscription in self.subscriptions:
            self.node.destroy_subscription(subscription)
        self.subscriptions = []
