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
A rosbag2 bag of the suite's topics, written with the rosbags library (MCAP storage).

The bag is what ``ros2 bag record -s mcap`` writes in Jazzy: a folder with ``metadata.yaml``
(version 9) and one ``.mcap`` file holding each message as it came over DDS (CDR), with its
receive time and each topic's type definition, type hash and the QoS its publisher offers, so
that ``ros2 bag info``, ``ros2 bag play`` (latched topics replay latched) and Foxglove open it.
"""

import os
import shutil
from typing import Dict

from rclpy.qos import QoSProfile
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys import get_typestore, Stores

BAG_VERSION = 9  # the metadata.yaml version Jazzy's rosbag2 writes (QoS as a list of maps)
_DEFAULT_TIME = QosTime(sec=0, nsec=0)  # rmw's "default" duration: no deadline or lifespan


class BagError(Exception):
    """A bag that cannot be written; the message names the folder and why."""


def type_name(msg_type: type) -> str:
    """Return a message class's ROS type name, e.g. nav_msgs/msg/OccupancyGrid."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


def bag_qos(profile: QoSProfile) -> Qos:
    """Return an rclpy QoS profile in the form the bag's metadata keeps."""
    return Qos(history=QosHistory[profile.history.name], depth=profile.depth,
               reliability=QosReliability[profile.reliability.name],
               durability=QosDurability[profile.durability.name], deadline=_DEFAULT_TIME,
               lifespan=_DEFAULT_TIME, liveliness=QosLiveliness[profile.liveliness.name],
               liveliness_lease_duration=_DEFAULT_TIME,
               avoid_ros_namespace_conventions=profile.avoid_ros_namespace_conventions)


class Bag:
    """A new bag folder, open for serialized messages until ``close``."""

    def __init__(self, path: str):
        """Create the bag folder ``path``; BagError if it exists or cannot be made."""
        self.path = os.path.abspath(path)
        try:
            self.writer = Writer(self.path, version=BAG_VERSION,
                                 storage_plugin=StoragePlugin.MCAP)
            self.writer.open()
        except (WriterError, OSError) as error:
            raise BagError(f'cannot write a bag in {self.path}: {error}') from None
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.connections: Dict[str, object] = {}
        self.counts: Dict[str, int] = {}

    def add_topic(self, topic: str, msg_type: type, offered: QoSProfile) -> None:
        """Add a topic (its absolute name) of a message type, offered with QoS ``offered``."""
        self.connections[topic] = self.writer.add_connection(
            topic, type_name(msg_type), typestore=self.typestore,
            offered_qos_profiles=[bag_qos(offered)])
        self.counts[topic] = 0

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Write one serialized (CDR) message of ``topic``, received at ``stamp_ns``."""
        self.writer.write(self.connections[topic], stamp_ns, data)
        self.counts[topic] += 1

    def close(self, damaged: str = '') -> None:
        """
        Finish the MCAP file and write metadata.yaml; BagError if that fails.

        A bag that cannot be finished (a full disk), or ``damaged`` (a write failed half-way),
        would be unreadable: its folder, which this Bag made, is then removed, and the error
        says so.
        """
        try:
            self.writer.close()
            if damaged:
                raise OSError(damaged)
        except Exception as error:  # noqa: B902 (OSError, or rosbags' own on a failed write)
            shutil.rmtree(self.path, ignore_errors=True)
            removed = 'removed it' if not os.path.lexists(self.path) else 'could not remove it'
            raise BagError(f'cannot finish the bag {self.path} ({error}); {removed}, as a bag '
                           'without its end cannot be read') from None

    def size(self) -> int:
        """Return the bytes of the bag's files."""
        return sum(os.path.getsize(os.path.join(self.path, name))
                   for name in os.listdir(self.path))
