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

from collections import defaultdict
import contextlib
import copy
from io import BytesIO
import os
from typing import Dict

from rclpy.qos import QoSProfile
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.rosbag2.storage_mcap import PendingChunk
from rosbags.typesys import get_typestore, Stores

BAG_VERSION = 9  # the metadata.yaml version Jazzy's rosbag2 writes (QoS as a list of maps)
_DEFAULT_TIME = QosTime(sec=0, nsec=0)  # rmw's "default" duration: no deadline or lifespan
# Messages are written out in chunks of about this size (rosbags' own are 1 MiB): what a full
# disk can cost, since a bag cut by one keeps every chunk written before.
CHUNK_BYTES = 64 * 1024
CUT_KEY = 'aeq_ros.cut'  # metadata.yaml's custom_data: why the bag ends early, if it does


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
        self.cut = ''  # why the bag ends early (a write failed), once it does
        self._kept = [self._state()]  # after each whole chunk

    def add_topic(self, topic: str, msg_type: type, offered: QoSProfile) -> None:
        """Add a topic (its absolute name) of a message type, offered with QoS ``offered``."""
        self.connections[topic] = self.writer.add_connection(
            topic, type_name(msg_type), typestore=self.typestore,
            offered_qos_profiles=[bag_qos(offered)])
        self.counts[topic] = 0
        self._kept = [self._state()]  # after each whole chunk

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """
        Write one serialized (CDR) message of ``topic``, received at ``stamp_ns``.

        Raises OSError when the message cannot be written (a full disk): the bag is then cut
        back to its last whole chunk, which ``close`` finishes, and takes no more messages.
        """
        if self.cut:
            raise OSError(self.cut)
        storage = self.writer.storage
        try:
            self.writer.write(self.connections[topic], stamp_ns, data)
            self.counts[topic] += 1
            if storage.chunk.bio.tell() > CHUNK_BYTES:
                storage.close_chunk()
                storage.bio.flush()  # on disk: a whole chunk, which a cut keeps
                self._kept.append(self._state())
        except OSError as error:
            self.cut = f'a write failed ({error.strerror or error})'
            self._cut_back()
            raise

    def _state(self) -> dict:
        """Return what the bag holds up to its last whole chunk: the counts its summary gives."""
        storage = self.writer.storage
        return copy.deepcopy({
            'end': storage.bio.tell(), 'chunks': len(storage.chunks),
            'counts': self.counts, 'writer': (self.writer.counts, self.writer.min_timestamp,
                                              self.writer.max_timestamp),
            'storage': (storage.channel_stats, storage.message_start_time,
                        storage.message_end_time)})

    def _cut_back(self) -> None:
        """Drop what came after the last whole chunk kept, so that the rest can be finished."""
        storage, kept = self.writer.storage, self._kept[-1]
        broken = storage.bio
        with contextlib.suppress(OSError, ValueError):
            broken.raw.close()  # its buffer holds the bytes that did not fit: never flushed
        os.truncate(storage.path, kept['end'])
        storage.bio = open(storage.path, 'r+b')  # noqa: SIM115 (closed by the storage)
        storage.bio.seek(kept['end'])
        del storage.chunks[kept['chunks']:]
        storage.chunk = PendingChunk(2**63 - 1, 0, BytesIO(), defaultdict(list))
        self.counts = dict(kept['counts'])
        self.writer.counts.update(kept['writer'][0])
        self.writer.min_timestamp, self.writer.max_timestamp = kept['writer'][1:]
        storage.channel_stats = dict(kept['storage'][0])
        storage.message_start_time, storage.message_end_time = kept['storage'][1:]
        self.writer.set_custom_data(
            CUT_KEY, f'{self.cut}; the bag holds the {sum(self.counts.values())} messages '
            'written before')

    def close(self) -> None:
        """
        Finish the MCAP file and write metadata.yaml; BagError if that fails.

        A bag that was cut (``cut`` says why) keeps what it holds up to its cut, readable, and
        says so in metadata.yaml (custom_data ``aeq_ros.cut``). One that cannot be finished
        even so is left as it is, and the error says that it lacks its end.
        """
        while True:
            try:
                return self.writer.close()
            except Exception as error:  # noqa: B902 (OSError, or rosbags' own on a failed write)
                if not (isinstance(error, OSError) and self.cut and
                        self.writer.storage is not None and len(self._kept) > 1):
                    raise BagError(f'cannot finish the bag {self.path} ({error}); it is left as '
                                   'it is, without its end (an MCAP reader that scans may '
                                   'still read it)') from None
            self._kept.pop()  # no room for the bag's end: a chunk less makes room
            self._cut_back()

    def size(self) -> int:
        """Return the bytes of the bag's files."""
        return sum(os.path.getsize(os.path.join(self.path, name))
                   for name in os.listdir(self.path))
