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
The planner node in-process over real DDS, as nav2's lifecycle_manager and bt_navigator use it.

Its lifecycle as nav2's servers behave: every ChangeState answered, goals in flight at a
transition aborted with the reason, every goal answered however many come, the bond kept with
its sister alone; its settings refused with reasons at run time; the one preset file it shares
with the learner. Skipped, saying why, only when nav2_msgs and bond are not built.
"""

import os
import time

from action_msgs.msg import GoalStatus
from aeq_ros.core.serving.bond import BondTimes
from aeq_ros.parameters import undeclared_parameters
from aeq_ros.topics import LATCHED
from conftest import REPO
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState
from nav_msgs.msg import OccupancyGrid
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile

pytest.importorskip('nav2_msgs.action', reason='nav2_msgs is not built: `make interfaces` '
                    'builds it (it needs cmake and a C/C++ compiler)')
pytest.importorskip('bond.msg', reason='bond is not built: `make interfaces` builds it')

from aeq_ros.nodes.bond_link import BondLink  # noqa: E402, I100 (these need the builds)
from aeq_ros.nodes.learner import Learner  # noqa: E402
from aeq_ros.nodes.planner import Planner  # noqa: E402
from bond.msg import Status  # noqa: E402
from nav2_msgs.action import ComputePathToPose  # noqa: E402
from planner_client import (Manager, maze_map, NAME, NAMESPACE, Navigator, pose,  # noqa: E402
                            Result, room_map)

PRESET = os.path.join(REPO, 'msg_configs', 'learner_real_maps.yaml')
# Seconds to learn a 101 x 101 maze: a goal is still in flight when a transition comes.
SLOW = {'algorithm': 'prioritized_sweeping', 'connectivity': 4, 'inflation_radius': 0.0}


def up(start_node, client, parameters=None, map_msg=room_map, active=True):
    """Start a planner, give it a map, configure (and activate) it; return its parts."""
    planner = start_node('planner', parameters, NAMESPACE)
    test = client(NAMESPACE)
    publisher = test.node.create_publisher(OccupancyGrid, 'map', LATCHED)
    publisher.publish(map_msg(test.node.get_clock().now().to_msg()))
    manager = Manager(test)
    if active:
        manager.startup()
    return planner, test, manager, publisher


def on_the_maze(navigator):
    """Wait until the planner holds the maze (a start = goal off the room is answered)."""
    for _ in range(100):
        if navigator.plan(pose(0.5, 100.5), pose(0.5, 100.5))[1].error_code == Result.NONE:
            return
    pytest.fail('the planner never took the maze')


def test_an_invalid_transition_is_answered_false_and_the_node_goes_on(start_node, client):
    planner, test, manager, _ = up(start_node, client, active=False)
    assert manager.state() == State.PRIMARY_STATE_UNCONFIGURED
    # What `ros2 lifecycle set planner_server activate` sends while unconfigured.
    assert manager.transition(Transition.TRANSITION_ACTIVATE) is False
    assert 'unable to start transition id 3' in planner.output()
    assert manager.state() == State.PRIMARY_STATE_UNCONFIGURED  # answered, still serving
    assert manager.transition(Transition.TRANSITION_CONFIGURE)
    assert manager.state() == State.PRIMARY_STATE_INACTIVE and planner.alive()


def test_a_bad_pose_topic_fails_configure_saying_why(start_node, client):
    planner, test, manager, _ = up(start_node, client, {'pose_topic': 'bad topic'},
                                   active=False)
    assert manager.transition(Transition.TRANSITION_CONFIGURE) is False
    assert "pose_topic 'bad topic' is not a valid topic name" in planner.output()
    assert manager.state() == State.PRIMARY_STATE_UNCONFIGURED


def test_run_time_settings_are_checked_and_refused_with_reasons(start_node, client):
    planner, _, _, _ = up(start_node, client, active=False)
    node = planner.node
    for name, value, words in (('pose_topic', 'bad topic', 'not a valid topic name'),
                               ('algorithm', 'foo', 'algorithm'),
                               ('step1', 0.3, 'step1 + step2 + step3'),
                               ('max_cells', 2**30, 'read-only')):
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful and words in result.reason, (name, result.reason)
    # 8 moves are the preset learner's: prioritized_sweeping with them is refused, as the
    # learner does.
    result = node.set_parameters([Parameter('algorithm', value='prioritized_sweeping')])[0]
    assert not result.successful and 'connectivity 8' in result.reason
    assert node.training.algorithm == 'goal_tree'
    assert node.set_parameters([Parameter('max_training_s', value=2.0)])[0].successful
    assert node.training.max_training_s == 2.0


def test_a_map_over_max_cells_is_the_reason_the_goal_is_told(start_node, client):
    planner, test, _, _ = up(start_node, client, {'max_cells': 100})  # the room has 169
    test.wait_for(lambda: 'map refused' in planner.output(), what='the map refused')
    status, result = Navigator(test).plan(pose(2.5, 2.5), pose(6.5, 6.5))
    assert result.error_code == Result.UNKNOWN
    assert 'was refused' in result.error_msg and 'max_cells' in result.error_msg


@pytest.mark.parametrize('transitions, words', [
    ([Transition.TRANSITION_DEACTIVATE], 'deactivated'),
    ([Transition.TRANSITION_DEACTIVATE, Transition.TRANSITION_CLEANUP], 'deactivated'),
    ([Transition.TRANSITION_ACTIVE_SHUTDOWN], 'shutting down')])
def test_a_goal_in_flight_at_a_transition_is_aborted_with_the_reason(start_node, client,
                                                                     transitions, words):
    planner, test, manager, _ = up(start_node, client, SLOW, maze_map)
    navigator = Navigator(test)
    on_the_maze(navigator)
    handle = navigator.send(pose(100.5, 0.5), pose(0.5, 100.5))  # seconds to learn
    for transition in transitions:
        assert manager.transition(transition)
    status, result = navigator.result(handle)
    assert status == GoalStatus.STATUS_ABORTED and words in result.error_msg, result.error_msg
    assert 'AttributeError' not in planner.output()


def test_fifty_goals_at_once_are_all_answered_and_the_newest_plans(start_node, client):
    _, test, _, _ = up(start_node, client)
    every = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL)  # this client loses none
    navigator = Navigator(test, goal_service_qos_profile=every, result_service_qos_profile=every)
    sent = [navigator.action.send_goal_async(ComputePathToPose.Goal(
        goal=pose(2.5 + i % 5, 2.5), start=pose(6.5, 6.5), use_start=True)) for i in range(50)]
    test.wait_for(lambda: all(f.done() for f in sent), 60.0, 'the 50 goals to be accepted')
    results = [f.result().get_result_async() for f in sent]
    test.wait_for(lambda: all(f.done() for f in results), 120.0, 'the 50 results')
    statuses = [f.result().status for f in results]
    assert len(statuses) == 50
    assert set(statuses) <= {GoalStatus.STATUS_SUCCEEDED, GoalStatus.STATUS_ABORTED}
    assert statuses[-1] == GoalStatus.STATUS_SUCCEEDED  # the newest is never preempted
    for future, status in zip(results, statuses):
        if status == GoalStatus.STATUS_ABORTED:
            assert 'preempted' in future.result().result.error_msg


def test_the_bond_ignores_a_third_instance_and_says_so(start_node, client):
    planner, test, manager, _ = up(start_node, client)
    # The planner has heard the manager: its sister (the first other instance heard) is set.
    test.wait_for(lambda: planner.node.bond.formed, what="the planner's side of the bond")
    statuses = []
    test.node.create_subscription(Status, 'bond', statuses.append, 100)
    stray = test.node.create_publisher(Status, 'bond', 5)

    def stray_heard():
        # A third peer's dead status, or a second planner_server deactivating, sent until the
        # planner says it heard it: the manager's subscription to the topic may match the stray
        # before the planner's does, and a status sent before that is lost (volatile).
        stray.publish(Status(id=NAME, instance_id='stray', active=False))
        return 'third instance stray' in planner.output()

    test.wait_for(stray_heard, what='the warning')
    seen = len(statuses)
    mine = manager.bond.bond.instance_id
    test.wait_for(lambda: sum(s.active and s.instance_id not in (mine, 'stray')
                              for s in statuses[seen:]) >= 10, what='heartbeats going on')
    assert not manager.bond.broken


def test_one_preset_file_serves_the_learner_and_the_planner(graph):
    arguments = {'cli_args': ['--ros-args', '--params-file', PRESET]}
    planner = graph.add(Planner, None, NAMESPACE, **arguments)
    learner = graph.add(Learner, None, NAMESPACE, **arguments)
    assert undeclared_parameters(planner) == [] and undeclared_parameters(learner) == []
    for config in (planner.training, learner.config):
        assert (config.algorithm, config.connectivity, config.inflation_radius,
                config.max_training_s) == ('goal_tree', 8, 0.55, 60.0)


def test_a_goal_a_new_map_walls_in_is_never_answered_with_its_old_plan(start_node, client):
    # Time enough to learn the old maze (about 20 s): an answer on it would come.
    _, test, _, publisher = up(start_node, client, dict(SLOW, max_training_s=120.0),
                               lambda stamp: maze_map(stamp, 201))
    navigator = Navigator(test)
    for _ in range(100):
        if navigator.plan(pose(0.5, 200.5), pose(0.5, 200.5))[1].error_code == Result.NONE:
            break
    handle = navigator.send(pose(200.5, 0.5), pose(0.5, 200.5))
    walled = maze_map(test.node.get_clock().now().to_msg(), 201)
    values = np.array(walled.data, dtype=np.int8).reshape(201, 201)
    values[0:2, 199:201] = 100  # around the goal cell (row 0, column 200 bottom-up) ...
    values[0, 200] = 0  # ... itself free: walled in
    walled.data = values.ravel().tolist()
    began = time.monotonic()  # the reproducer's 0.3 s: the goal trains on the old map by then
    test.wait_for(lambda: time.monotonic() - began > 0.3, what='0.3 s of training')
    publisher.publish(walled)
    status, result = navigator.result(handle)
    assert result.error_code != Result.NONE and not result.path.poses, result.error_msg


def test_a_manager_that_comes_after_the_connect_timeout_still_forms_the_bond(start_node,
                                                                             client):
    planner, test, manager, _ = up(start_node, client, active=False)
    for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
        manager.state()
        assert manager.call(manager.change, ChangeState.Request(
            transition=Transition(id=transition))).success  # no bond from this manager yet
    test.wait_for(lambda: 'connect timeout' in planner.output(), 30.0,
                  "the planner's side to give up waiting (10 s, bond's default)")
    statuses = []
    test.node.create_subscription(Status, 'bond', statuses.append, 100)
    late = BondLink(test.node, NAME, BondTimes(0.1, 2.0))
    test.wait_for(lambda: late.formed and planner.node.bond.formed, 10.0, 'the bond formed')
    assert 'came late' in planner.output()
    # Beats for longer than the late manager's heartbeat timeout (2 s): the bond holds.
    mine = late.bond.instance_id
    test.wait_for(lambda: sum(s.active and s.instance_id != mine for s in statuses) >= 30,
                  what="the planner's heartbeats to the late manager")
    assert not late.broken
