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

"""bond's protocol state machine, as bond_core's BondSM has it, on times given by hand."""

from aeq_ros.core.serving.bond import (ALIVE, AWAIT_SISTER_DEATH, Bond, BondTimes, DEAD,
                                       DEAD_PUBLISH_PERIOD, WAITING)


def pair(times=BondTimes(heartbeat_period=0.1, heartbeat_timeout=4.0)):
    return Bond('planner_server', 'manager', times, 0.0), Bond(
        'planner_server', 'server', BondTimes(heartbeat_period=0.1, heartbeat_timeout=0.0), 0.0)


def test_a_bond_forms_on_the_sisters_first_heartbeat():
    manager, _ = pair()
    assert manager.state == WAITING and not manager.formed
    assert manager.tick(0.0) is True  # waiting: active statuses go out
    assert manager.on_status('planner_server', 'server', True, 0.05) is False
    assert manager.state == ALIVE and manager.formed
    assert manager.sister_instance_id == 'server'


def test_statuses_of_other_bonds_and_of_itself_are_ignored():
    manager, _ = pair()
    manager.on_status('controller_server', 'other', True, 0.0)
    manager.on_status('planner_server', 'manager', False, 0.0)
    assert manager.state == WAITING


def test_heartbeats_go_out_once_a_period():
    manager, _ = pair()
    sent = [manager.tick(step * DEAD_PUBLISH_PERIOD) for step in range(8)]  # 0.0 .. 0.35 s
    assert sent.count(True) == 4 and set(sent) == {True, None}


def test_no_heartbeat_within_the_timeout_kills_the_bond():
    manager, _ = pair()
    manager.on_status('planner_server', 'server', True, 1.0)
    manager.on_status('planner_server', 'server', True, 3.0)
    manager.tick(6.9)
    assert manager.state == ALIVE  # 3.9 s since the last heartbeat
    assert manager.tick(7.0) is None
    assert manager.broken and 'no heartbeat for 4 s' in manager.why


def test_a_disabled_heartbeat_timeout_never_fires():
    _, server = pair()
    server.on_status('planner_server', 'manager', True, 0.0)
    server.tick(1000.0)
    assert server.state == ALIVE


def test_no_sister_within_the_connect_timeout():
    manager, _ = pair()
    manager.tick(9.9)
    assert manager.state == WAITING
    manager.tick(10.0)
    assert manager.broken and 'connect timeout' in manager.why


def test_breaking_sends_dead_statuses_until_the_sister_answers():
    manager, server = pair()
    server.on_status('planner_server', 'manager', True, 0.0)
    server.tick(0.0)
    server.die(0.01)
    assert server.state == AWAIT_SISTER_DEATH
    assert server.tick(0.01) is False and server.tick(0.03) is None
    assert server.tick(0.065) is False  # every DEAD_PUBLISH_PERIOD
    # The sister hears it, dies at once and answers with its own dead status.
    manager.on_status('planner_server', 'server', True, 0.0)
    assert manager.on_status('planner_server', 'server', False, 0.075) is True
    assert manager.broken and 'sister broke' in manager.why
    assert server.on_status('planner_server', 'manager', False, 0.08) is False
    assert server.broken and server.tick(0.2) is None


def test_a_sister_that_never_answers_the_death_times_out():
    _, server = pair()
    server.on_status('planner_server', 'manager', True, 0.0)
    server.die(1.0)
    server.tick(2.9)
    assert server.state == AWAIT_SISTER_DEATH
    server.tick(3.0)
    assert server.state == DEAD and 'disconnect timeout' in server.why


def test_breaking_a_bond_that_never_formed_is_dead_at_once():
    manager, _ = pair()
    manager.die(0.5)
    assert manager.broken and manager.tick(0.6) is None


def test_a_third_instance_is_ignored_and_noted_once():
    _, server = pair()
    server.on_status('planner_server', 'manager', True, 0.0)
    # A stray peer, or a second planner_server deactivating: its dead status breaks nothing.
    assert server.on_status('planner_server', 'stray', False, 0.1) is False
    server.on_status('planner_server', 'stray', False, 0.2)
    assert server.state == ALIVE and server.tick(0.3) is True  # the heartbeats go on
    assert len(server.notes) == 1 and 'third instance stray' in server.notes[0]
    # The sister's own dead status still breaks it.
    assert server.on_status('planner_server', 'manager', False, 0.4) is True
    assert server.broken and 'broken' in server.notes[-1]


def test_a_sister_heard_after_the_connect_timeout_forms_the_bond():
    _, server = pair()
    server.tick(10.0)
    assert server.broken and 'connect timeout' in server.notes[-1]
    assert server.tick(10.1) is None  # dead: silent
    server.on_status('planner_server', 'late_manager', True, 25.0)
    assert server.state == ALIVE and server.sister_instance_id == 'late_manager'
    assert 'came late' in server.notes[-1]
    assert server.tick(25.0) is True  # heartbeats again


def test_a_bond_broken_on_purpose_does_not_form_again():
    _, server = pair()
    server.die(0.5)
    server.on_status('planner_server', 'manager', True, 1.0)
    assert server.broken
