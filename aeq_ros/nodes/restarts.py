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
A learner's restarts, one per burst: a new map, start, goal or setting waits ``restart_delay_s``.

A burst of maps (a map_server republishing, a script sending many) restarts once, on the latest;
a steady stream still restarts, at most MAX_WAIT_FACTOR delays after the burst's first message.
"""

from typing import Callable

from rclpy.duration import Duration

MAX_WAIT_FACTOR = 10  # a burst restarts at most this many restart_delay_s after its first event


class RestartBurst:
    """Collect the reasons of a burst and call ``restart(why)`` once it is over."""

    def __init__(self, node, delay_s: float, restart: Callable[[str], None]):
        self.node = node
        self.delay_s = delay_s
        self.restart = restart
        self.reasons, self.deadline = [], None
        self.timer = node.create_timer(delay_s, self.on_timer)
        self.timer.cancel()

    def set_delay(self, delay_s: float) -> None:
        """Use another restart_delay_s from the next event on."""
        self.delay_s = delay_s
        self.timer.timer_period_ns = int(delay_s * 1e9)

    def schedule(self, why: str) -> None:
        """Note an event; the restart comes once the burst is over."""
        self.reasons.append(why)
        now = self.node.get_clock().now()
        if self.deadline is None:  # the first event of a burst
            self.deadline = now + Duration(seconds=MAX_WAIT_FACTOR * self.delay_s)
            self.timer.reset()
        elif now + Duration(seconds=self.delay_s) < self.deadline:
            self.timer.reset()  # wait for the rest of the burst, up to the deadline

    def on_timer(self) -> None:
        self.timer.cancel()
        why = ', '.join(dict.fromkeys(self.reasons))
        self.reasons, self.deadline = [], None
        self.restart(why)
