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
The bag recorder: every topic of the suite, as it comes over DDS, into a rosbag2 bag (MCAP).

Subscribes to the suite's topics (aeq_ros.topics.SUITE_TOPICS) with QoS that gets what their
publishers keep for late joiners (the latched map, start, goal and plan; the episodes and rates
kept), takes each message serialized (raw) and writes it with its receive time. On Ctrl-C or
SIGTERM it goes on until the nodes it records have gone (at most TAIL_S; a second signal ends it
at once) and it has written every message DDS delivered, then closes the bag.
"""

from functools import partial
import signal
import time

from aeq_ros.bag_writer import Bag, BagError
from aeq_ros.core.config import RecorderConfig
from aeq_ros.nodes.entry import BAD_COMMAND_LINE, CommandLineError, USAGE_ERROR
from aeq_ros.parameters import SettingsError, SettingsNode

from aeq_ros.topics import SUITE_TOPICS
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.signals import SignalHandlerOptions

READER_DEPTH = 1000  # room for a burst while a write is in progress (volatile topics)
WAIT_S = 0.2  # the longest spin: a signal is seen this soon; at the end, a quiet spell this long
TAIL_S = 4.0  # the longest wait for the other nodes to go after a signal (bringup: 5 s, SIGTERM)


class Recorder(SettingsNode, Node):
    """Write every message of the suite's topics to one bag."""

    def __init__(self, **kwargs):
        super().__init__('recorder', **kwargs)
        self.declare_all_settings(config=RecorderConfig)
        try:
            self.bag = Bag(self.config.bag_path)
        except BagError as error:
            raise SettingsError(f'bag_path: {error}') from None
        for topic, msg_type, offered in SUITE_TOPICS:
            reader = QoSProfile(history=offered.history, reliability=offered.reliability,
                                durability=offered.durability,
                                depth=max(offered.depth, READER_DEPTH))
            name = self.resolve_topic_name(topic)  # the bag keeps absolute names, e.g. /r1/map
            self.create_subscription(msg_type, topic, partial(self.on_message, name), reader,
                                     raw=True)
            self.bag.add_topic(name, msg_type, offered)
        self.failure = None  # why the bag could not be written, once it could not
        self.written = 0
        self.get_logger().info(f'recording {len(SUITE_TOPICS)} topics to {self.bag.path}')

    def check_settings(self, candidates) -> list:
        if candidates['config'].bag_path != self.config.bag_path:
            return ['bag_path is fixed once the bag is open']
        return []

    def on_message(self, topic: str, data: bytes) -> None:
        if self.failure is None:
            try:
                self.bag.write(topic, self.get_clock().now().nanoseconds, data)
            except OSError:  # a full disk, say: say so once, and record no more
                self.failure = f'the bag {self.bag.path} is cut: {self.bag.cut}'
                self.get_logger().error(f'{self.failure}; recording stops, and what was '
                                        'written before is kept')
                return
            self.written += 1

    def others_publishing(self) -> bool:
        """Whether any node (this one publishes none of them) still offers a recorded topic."""
        return any(self.count_publishers(topic) for topic in self.bag.counts)

    def close(self) -> None:
        try:
            self.bag.close()
        except BagError as error:
            self.failure = str(error)
            self.get_logger().error(self.failure)
            return
        counts = ', '.join(f'{topic} {count}' for topic, count in self.bag.counts.items())
        kept = sum(self.bag.counts.values())
        line = (f'wrote {kept} messages ({self.bag.size():,} bytes) to {self.bag.path}: '
                f'{counts}')
        if self.bag.cut:  # readable, and its metadata says where and why it ends
            return self.get_logger().error(f'{line}; the bag is cut: {self.bag.cut}')
        self.get_logger().info(line)


def main(args=None):
    # rclpy's own signal handlers would shut the context down at once, losing the messages DDS
    # has received but the node has not taken yet; so a signal only asks the loop to end.
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except BAD_COMMAND_LINE as error:  # as every node says it (entry.py), never a traceback
        rclpy.logging.get_logger('recorder').fatal(
            f'refusing to start: ROS cannot use the command line: {CommandLineError(error)}')
        raise SystemExit(USAGE_ERROR)
    stop = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda signum, frame: stop.append(signum))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a file size limit: a failed write, said
    try:
        node = Recorder()
    except SettingsError as error:
        rclpy.logging.get_logger('recorder').fatal(f'refusing to start: {error}')
        rclpy.try_shutdown()
        raise SystemExit(1)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=WAIT_S)
        # Then the tail: what the other nodes say until they have gone, and what DDS delivered.
        deadline, written = time.monotonic() + TAIL_S, -1
        while len(stop) < 2 and time.monotonic() < deadline and (
                written != node.written or node.others_publishing()):
            written = node.written
            executor.spin_once(timeout_sec=WAIT_S)
    finally:
        node.close()
        node.destroy_node()
        rclpy.try_shutdown()
    if node.failure:
        raise SystemExit(1)


if __name__ == '__main__':
    main()
