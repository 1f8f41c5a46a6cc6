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
One side of a bond on a node's ``bond`` topic (bond/msg/Status), driven by core.serving.bond.

Publisher and subscription as bondcpp makes them (keep last 5 and 100, reliable, volatile),
a steady-clock timer at bond's dead-publish period that lets the state machine send and time
out. The planner uses it after activation; the tests' lifecycle manager uses it too.
"""

import threading
from typing import Optional
import uuid

from aeq_ros.core.serving.bond import (Bond, BondTimes, DEAD_PUBLISH_PERIOD,
                                       DEFAULT_HEARTBEAT_TIMEOUT)
from aeq_ros.topics import publish_while_up
from bond.msg import Status
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.qos import QoSProfile


def server_bond(node, period: float) -> Optional['BondLink']:
    """Start a nav2 server's side of its bond (its own heartbeat timeout disabled); 0: none."""
    if period <= 0:
        return None
    node.get_logger().info(f'bond {node.get_name()!r} to the lifecycle manager, heartbeat every '
                           f'{period:g} s (nav2 expects one within its bond_timeout, '
                           f'{DEFAULT_HEARTBEAT_TIMEOUT:g} s)')
    return BondLink(node, node.get_name(), BondTimes(period, 0.0))


class BondLink:
    """A bond with id ``bond_id`` on ``node``'s ``bond`` topic, from start() to stop()."""

    def __init__(self, node, bond_id: str, times: BondTimes, callback_group=None):
        self.node = node
        self.clock = Clock(clock_type=ClockType.STEADY_TIME)
        self.lock = threading.Lock()
        self.bond = Bond(bond_id, uuid.uuid4().hex, times, self._now())
        self.publisher = node.create_publisher(Status, 'bond', QoSProfile(depth=5))
        self.subscription = node.create_subscription(Status, 'bond', self._on_status,
                                                     QoSProfile(depth=100),
                                                     callback_group=callback_group)
        self.timer = node.create_timer(DEAD_PUBLISH_PERIOD, self._on_tick, clock=self.clock,
                                       callback_group=callback_group)

    def _now(self) -> float:
        return self.clock.now().nanoseconds / 1e9

    def _on_status(self, msg: Status) -> None:
        with self.lock:
            ack = self.bond.on_status(msg.id, msg.instance_id, msg.active, self._now())
        self._say()
        if ack:
            self._send(False)

    def _on_tick(self) -> None:
        with self.lock:
            active = self.bond.tick(self._now())
        self._say()
        if active is not None:
            self._send(active)

    def _say(self) -> None:
        with self.lock:
            notes, self.bond.notes = self.bond.notes, []
        for note in notes:
            self.node.get_logger().warn(note)

    def _send(self, active: bool) -> None:
        times = self.bond.times
        msg = Status(id=self.bond.bond_id, instance_id=self.bond.instance_id, active=active,
                     heartbeat_timeout=float(times.heartbeat_timeout),
                     heartbeat_period=float(times.heartbeat_period))
        msg.header.stamp = self.clock.now().to_msg()
        publish_while_up(self.node, self.publisher, msg)

    @property
    def broken(self) -> bool:
        """Whether the bond is dead."""
        with self.lock:
            return self.bond.broken

    @property
    def formed(self) -> bool:
        """Whether the sister has been heard."""
        with self.lock:
            return self.bond.formed

    def stop(self) -> None:
        """Break the bond (a dead status goes out now) and remove its topic and timer."""
        with self.lock:
            self.bond.die(self._now())
            self.bond.notes = []  # broken on purpose: nothing to warn about
        self._send(False)
        # The sister hears it before the publisher goes (a vanished one is not waited for long).
        self.publisher.wait_for_all_acked(Duration(seconds=0.5))
        self.node.destroy_timer(self.timer)
        self.node.destroy_subscription(self.subscription)
        self.node.destroy_publisher(self.publisher)
