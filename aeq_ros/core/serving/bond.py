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
bond's heartbeat protocol, as a state machine without ROS (written from bond_core's BondSM).

Two sides share a bond id on the ``bond`` topic (bond/msg/Status); each has its own instance id
and sends its status every heartbeat period: active while waiting for its sister or alive, not
active while it dies. Each side's state, from "waiting for sister":

- a sister's active status: alive (and its heartbeat timer restarts); a sister's dead status:
  dead, and an immediate dead status back;
- no sister within the connect timeout, or no heartbeat within the heartbeat timeout: dead;
- breaking the bond (``die``): awaiting the sister's death, sending dead statuses every
  DEAD_PUBLISH_PERIOD, until the sister's dead status or the disconnect timeout: dead.

As bondcpp, the first other instance heard is the sister, and statuses from any third instance
of the same bond id (a stray peer, a second node of the same name) are ignored. Unlike bondcpp,
a bond that died waiting (no sister within the connect timeout) re-forms when a sister is heard
at last: nav2's lifecycle_manager may come after the planner. What a caller should log (a
third instance ignored, the bond broken and why, re-formed) is queued in ``notes``.

nav2's lifecycle_manager bonds with each managed node after activating it (bond id: the node's
name, heartbeat period 0.1 s, its ``bond_timeout`` as heartbeat timeout) and checks the bond
every 0.2 s; a nav2 server makes its side on activation and breaks it on deactivation, its own
heartbeat timeout disabled. Times are seconds on any monotonic clock the caller passes in.
"""

from dataclasses import dataclass
from typing import List, Optional

WAITING = 'waiting for sister'
ALIVE = 'alive'
AWAIT_SISTER_DEATH = 'awaiting sister death'
DEAD = 'dead'
# bond/msg/Constants (bond_core), in seconds.
DEAD_PUBLISH_PERIOD = 0.05
DEFAULT_CONNECT_TIMEOUT = 10.0
DEFAULT_HEARTBEAT_TIMEOUT = 4.0
DEFAULT_DISCONNECT_TIMEOUT = 2.0
DEFAULT_HEARTBEAT_PERIOD = 1.0
# What a nav2 server uses (nav2_util::LifecycleNode): its bond_heartbeat_period parameter's
# default, and the heartbeat timeout it sets (disabled on the server's side all the same).
NAV2_HEARTBEAT_PERIOD = 0.1


@dataclass(frozen=True)
class BondTimes:
    """A side's periods and timeouts; a heartbeat timeout of 0 disables it."""

    heartbeat_period: float = DEFAULT_HEARTBEAT_PERIOD
    heartbeat_timeout: float = DEFAULT_HEARTBEAT_TIMEOUT
    connect_timeout: float = DEFAULT_CONNECT_TIMEOUT
    disconnect_timeout: float = DEFAULT_DISCONNECT_TIMEOUT


class Bond:
    """One side of a bond: feed it the sister's statuses and the time; it says what to send."""

    def __init__(self, bond_id: str, instance_id: str, times: BondTimes, now: float):
        self.bond_id = bond_id
        self.instance_id = instance_id
        self.times = times
        self.state = WAITING
        self.sister_instance_id = ''
        self.why = ''  # why it died
        self._started = now
        self._last_heartbeat: Optional[float] = None
        self._dying_since: Optional[float] = None
        self._next_send = now
        self._gave_up_waiting = False  # dead on the connect timeout: a late sister re-forms it
        self._ignored: set = set()  # third instances already noted
        self.notes: List[str] = []

    @property
    def broken(self) -> bool:
        """Whether the bond is dead."""
        return self.state == DEAD

    @property
    def formed(self) -> bool:
        """Whether the sister has been heard (the bond is no longer waiting)."""
        return self.state != WAITING

    def on_status(self, bond_id: str, instance_id: str, active: bool, now: float) -> bool:
        """
        Take a status from the topic; return whether to send a dead status back at once.

        Statuses of other bonds, this side's own and a third instance's are ignored.
        """
        if bond_id != self.bond_id or instance_id == self.instance_id:
            return False
        if not self.sister_instance_id:
            self.sister_instance_id = instance_id
        elif instance_id != self.sister_instance_id:
            if instance_id not in self._ignored:
                self._ignored.add(instance_id)
                self.notes.append(
                    f'ignoring bond {bond_id!r} statuses from a third instance {instance_id} '
                    f'(the sister is {self.sister_instance_id}; a bond has two instances)')
            return False
        if active:
            if self.state == DEAD and self._gave_up_waiting:
                self._gave_up_waiting = False
                self.state, self._next_send = ALIVE, now
                self.notes.append(f'bond {bond_id!r} formed after the connect timeout: the '
                                  f'sister {instance_id} came late')
            if self.state in (WAITING, ALIVE):
                self.state, self._last_heartbeat = ALIVE, now
            return False
        if self.state == DEAD:
            return False
        ack = self.state in (WAITING, ALIVE)  # the sister died first: acknowledge it
        self._die_now('the sister broke the bond')
        return ack

    def die(self, now: float) -> None:
        """Break the bond: dead at once if it never formed, else await the sister's death."""
        self._gave_up_waiting = False
        if self.state == WAITING:
            self._die_now('broken before the sister was heard')
        elif self.state == ALIVE:
            self.state, self._dying_since, self._next_send = AWAIT_SISTER_DEATH, now, now

    def tick(self, now: float) -> Optional[bool]:
        """
        Apply the timeouts at ``now``; return the status to send now (active or not), or None.

        Call it at least every DEAD_PUBLISH_PERIOD.
        """
        times = self.times
        if self.state == WAITING and now - self._started >= times.connect_timeout:
            self._die_now(f'no sister within the connect timeout of {times.connect_timeout:g} s'
                          '; a sister heard later forms it')
            self._gave_up_waiting = True
        elif (self.state == ALIVE and times.heartbeat_timeout > 0
              and now - self._last_heartbeat >= times.heartbeat_timeout):
            self._die_now(f'no heartbeat for {times.heartbeat_timeout:g} s')
        elif (self.state == AWAIT_SISTER_DEATH
              and now - self._dying_since >= times.disconnect_timeout):
            self._die_now(f'the sister did not answer within the disconnect timeout of '
                          f'{times.disconnect_timeout:g} s')
        if self.state == DEAD or now < self._next_send:
            return None
        dying = self.state == AWAIT_SISTER_DEATH
        self._next_send = now + (DEAD_PUBLISH_PERIOD if dying else times.heartbeat_period)
        return not dying

    def _die_now(self, why: str) -> None:
        self.state, self.why = DEAD, why
        self.notes.append(f'bond {self.bond_id!r} broken: {why}')
