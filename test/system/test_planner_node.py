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
The planner node over real DDS, as nav2's lifecycle_manager and bt_navigator use planner_server.

A lifecycle-manager stand-in makes nav2's transitions in nav2's order and bonds after
activation, as nav2_lifecycle_manager does; an action client sends ComputePathToPose goals as
bt_navigator does (a goal, a newer one that preempts it, a cancel, repeats once a second, and
goals that fail with each of nav2's error codes). Skipped, saying why, only when nav2_msgs and
bond are not built (make interfaces).
"""

import os
import signal

from action_msgs.msg import GoalStatus
from aeq_ros.topics import LATCHED
from geometry_msgs.msg import PoseWithCovarianceStamped
from lifecycle_msgs.msg import State, Transition
from nav_msgs.msg import OccupancyGrid, Path
import pytest
from rclpy.action import ActionClient

pytest.importorskip('nav2_msgs.action', reason='nav2_msgs is not built: `make interfaces` '
                    'builds it (it needs cmake and a C/C++ compiler)')
pytest.importorskip('bond.msg', reason='bond is not built: `make interfaces` builds it')

from bond.msg import Status  # noqa: E402, I100 (these need the builds)
from conftest import WAIT_S  # noqa: E402
from nav2_msgs.action import ComputePathThroughPoses, ComputePathToPose  # noqa: E402
from planner_client import (BOND_TIMEOUT, first_and_last, Manager, maze_map, NAME,  # noqa: E402
                            NAMESPACE, Navigator, pose, Result, room_map)


@pytest.fixture
def planner(start_node):
    return start_node(NAME, namespace=NAMESPACE, module='aeq_ros.nodes.planner')


def test_lifecycle_in_nav2_order_with_bond_and_goals_only_while_active(planner, client):
    test = client(NAMESPACE)
    manager = Manager(test)
    publisher = test.node.create_publisher(OccupancyGrid, 'map', LATCHED)
    publisher.publish(room_map(test.node.get_clock().now().to_msg()))
    assert manager.state() == State.PRIMARY_STATE_UNCONFIGURED
    assert manager.transition(Transition.TRANSITION_CONFIGURE)
    assert manager.state() == State.PRIMARY_STATE_INACTIVE
    navigator = Navigator(test)
    assert navigator.send(pose(2.5, 2.5), pose(6.5, 6.5)) is None  # inactive: rejected
    assert manager.transition(Transition.TRANSITION_ACTIVATE)
    assert manager.state() == State.PRIMARY_STATE_ACTIVE
    statuses, plans = [], []
    test.node.create_subscription(Status, 'bond', statuses.append, 100)
    test.node.create_subscription(Path, 'plan', plans.append, 1)
    test.wait_for(lambda: navigator.action.server_is_ready(), what='the action server')
    status, result = navigator.plan(pose(2.5, 2.5), pose(6.5, 6.5))
    assert result.error_code == Result.NONE, result.error_msg
    assert first_and_last(result) == [(6.5, 6.5), (2.5, 2.5)]
    # The real-maps preset's 8 moves: the diagonal, 4 moves.
    assert result.path.header.frame_id == 'map' and len(result.path.poses) == 5
    test.wait_for(lambda: plans, what='the path on plan, as nav2 publishes it')
    assert len(plans[0].poses) == 5
    # The heartbeat goes on for longer than the bond timeout, and the bond holds.
    beats = BOND_TIMEOUT / 0.1 * 1.5
    test.wait_for(lambda: sum(s.id == NAME and s.active for s in statuses) > beats,
                  what="the planner's heartbeats")
    assert not manager.bond.broken
    bond = manager.bond
    assert manager.transition(Transition.TRANSITION_DEACTIVATE)
    assert manager.state() == State.PRIMARY_STATE_INACTIVE
    # On deactivate the planner broke its side: its last status says not active.
    mine = bond.bond.instance_id
    test.wait_for(lambda: any(s.id == NAME and s.instance_id != mine and not s.active
                              for s in statuses), what='the dead status of a deactivation')
    assert navigator.send(pose(2.5, 2.5), pose(6.5, 6.5)) is None
    assert manager.transition(Transition.TRANSITION_CLEANUP)
    assert manager.state() == State.PRIMARY_STATE_UNCONFIGURED
    assert manager.transition(Transition.TRANSITION_UNCONFIGURED_SHUTDOWN)
    assert manager.state() == State.PRIMARY_STATE_FINALIZED
    assert planner.alive()


def test_a_planner_that_dies_breaks_the_bond(planner, client):
    test = client(NAMESPACE)
    manager = Manager(test)
    manager.startup()
    assert not manager.bond.broken
    planner.process.send_signal(signal.SIGKILL)  # no last word: only the heartbeat stops
    test.wait_for(lambda: manager.bond.broken, BOND_TIMEOUT + 10.0, 'the bond to break')
    assert 'no heartbeat' in manager.bond.bond.why


def activate(client):
    test = client(NAMESPACE)
    publisher = test.node.create_publisher(OccupancyGrid, 'map', LATCHED)
    publisher.publish(room_map(test.node.get_clock().now().to_msg()))
    Manager(test).startup()
    return test, publisher, Navigator(test)


@pytest.fixture
def active_planner(planner, client):
    return activate(client)


# Seconds to learn a 101 x 101 maze: time for a newer goal or a cancel to come while it trains.
SLOW = {'algorithm': 'prioritized_sweeping', 'connectivity': 4, 'inflation_radius': 0.0}


@pytest.fixture
def slow_planner(start_node, client):
    start_node(NAME, SLOW, NAMESPACE, 'aeq_ros.nodes.planner')
    return activate(client)


def test_every_error_code_with_its_message(active_planner):
    test, _, navigator = active_planner
    cases = [
        (pose(2.5, 2.5, 'odom'), pose(6.5, 6.5), 'TF_ERROR'),
        (pose(2.5, 2.5), pose(-3.0, 6.5), 'START_OUTSIDE_MAP'),
        (pose(20.5, 2.5), pose(6.5, 6.5), 'GOAL_OUTSIDE_MAP'),
        (pose(2.5, 2.5), pose(0.5, 6.5), 'START_OCCUPIED'),
        (pose(8.5, 2.5), pose(6.5, 6.5), 'GOAL_OCCUPIED'),
        (pose(10.5, 2.5), pose(2.5, 6.5), 'NO_VALID_PATH'),  # the goal in the pocket
    ]
    for goal, start, name in cases:
        status, result = navigator.plan(goal, start)
        assert result.error_code == getattr(Result, name), (name, result.error_msg)
        assert name in result.error_msg
        assert not result.path.poses
    status, result = navigator.plan(pose(2.5, 2.5), pose(6.5, 6.5), planner_id='Smac')
    assert result.error_code == Result.INVALID_PLANNER, result.error_msg
    # use_start false: the robot's pose, from amcl_pose; none yet is TF_ERROR
    status, result = navigator.plan(pose(2.5, 2.5))
    assert result.error_code == Result.TF_ERROR and 'amcl_pose' in result.error_msg
    amcl = test.node.create_publisher(PoseWithCovarianceStamped, 'amcl_pose', LATCHED)
    robot = PoseWithCovarianceStamped()
    robot.header.frame_id = 'map'
    robot.pose.pose.position.x, robot.pose.pose.position.y = 5.5, 9.5
    amcl.publish(robot)
    test.wait_for(lambda: amcl.get_subscription_count() > 0, what='the planner on amcl_pose')
    for _ in range(100):  # matched is not yet delivered: ask until the pose has arrived
        status, result = navigator.plan(pose(2.5, 2.5))
        if result.error_code != Result.TF_ERROR:
            break
    assert result.error_code == Result.NONE, result.error_msg
    assert first_and_last(result) == [(5.5, 9.5), (2.5, 2.5)]
    status, result = navigator.plan(pose(2.5, 2.5), pose(6.5, 6.5))  # use_start true again
    assert first_and_last(result) == [(6.5, 6.5), (2.5, 2.5)]


def test_repeats_at_1_hz_are_answered_from_what_was_learned(active_planner, planner):
    test, _, navigator = active_planner
    first = navigator.plan(pose(2.5, 2.5), pose(6.5, 10.5))[1]
    assert first.error_code == Result.NONE, first.error_msg
    sent = []
    timer = test.node.create_timer(1.0, lambda: sent.append(navigator.action.send_goal_async(
        ComputePathToPose.Goal(goal=pose(2.5, 2.5), start=pose(6.5, 10.5), use_start=True))))
    test.wait_for(lambda: len(sent) >= 3, 10.0, 'three repeats a second apart')
    timer.cancel()
    for future in sent:
        test.wait_for(future.done, what='a repeat to be accepted')
        status, result = navigator.result(future.result())
        assert result.error_code == Result.NONE, result.error_msg
        assert [p.pose.position for p in result.path.poses] == \
            [p.pose.position for p in first.path.poses]
    assert planner.output().count('answered from what was learned') >= 3


def test_a_new_goal_preempts_and_a_cancel_stops(slow_planner):
    test, publisher, navigator = slow_planner
    publisher.publish(maze_map(test.node.get_clock().now().to_msg()))
    top_left, bottom_right, top_right = pose(0.5, 100.5), pose(100.5, 0.5), pose(100.5, 100.5)
    # The planner has the maze once a pose off the room is on its map (start = goal: no
    # training); the far corners take it seconds to learn.
    for _ in range(100):
        if navigator.plan(top_left, top_left)[1].error_code == Result.NONE:
            break
    first = navigator.send(bottom_right, top_left)
    second = navigator.send(top_right, top_right)
    status, result = navigator.result(first)
    assert status == GoalStatus.STATUS_ABORTED, 'the preempted goal is aborted'
    assert result.error_code == Result.NONE and 'preempted' in result.error_msg
    status, result = navigator.result(second)
    assert status == GoalStatus.STATUS_SUCCEEDED and len(result.path.poses) == 1
    third = navigator.send(bottom_right, top_right)
    future = third.cancel_goal_async()
    test.wait_for(future.done, what='the cancel to be answered')
    status, result = navigator.result(third)
    assert status == GoalStatus.STATUS_CANCELED
    assert not result.path.poses and 'canceled' in result.error_msg


@pytest.fixture
def short_planner(start_node, client):
    node = start_node(NAME, {'algorithm': 'qlearning', 'max_steps': 3, 'max_training_s': 0.3,
                             'derive_from_map': 'false', 'connectivity': 4,
                             'inflation_radius': 0.0,
                             'episodes': 10_000_000}, NAMESPACE, 'aeq_ros.nodes.planner')
    test = client(NAMESPACE)
    publisher = test.node.create_publisher(OccupancyGrid, 'map', LATCHED)
    publisher.publish(room_map(test.node.get_clock().now().to_msg()))
    Manager(test).startup()
    return node, Navigator(test)


def test_no_path_within_the_time_budget_is_a_timeout(short_planner):
    _, navigator = short_planner
    status, result = navigator.plan(pose(11.5, 11.5), pose(1.5, 1.5))
    assert result.error_code == Result.TIMEOUT, result.error_msg
    assert 'max_training_s' in result.error_msg and os.linesep not in result.error_msg


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_an_active_planner_with_0_after_a_dead_bond_status(planner, client,
                                                                          signum):
    test = client(NAMESPACE)
    manager = Manager(test)
    manager.startup()
    statuses = []
    test.node.create_subscription(Status, 'bond', statuses.append, 100)
    planner.process.send_signal(signum)
    mine = manager.bond.bond.instance_id
    test.wait_for(lambda: any(s.id == NAME and s.instance_id != mine and not s.active
                              for s in statuses), 30.0, "the planner's dead status")
    assert planner.process.wait(timeout=WAIT_S) == 0
    assert 'Traceback' not in planner.output(), planner.output()
    test.wait_for(lambda: manager.bond.broken, 10.0, 'the manager to see the bond broken')
    assert 'sister broke' in manager.bond.bond.why  # told, not timed out


@pytest.mark.parametrize('signum, action, name', [
    (signal.SIGINT, ComputePathToPose, 'compute_path_to_pose'),
    (signal.SIGTERM, ComputePathThroughPoses, 'compute_path_through_poses')])
def test_a_signal_aborts_the_goal_in_flight_with_a_reason_and_exits_0(start_node, client,
                                                                      signum, action, name):
    # Time enough to learn a 201 x 201 maze that it is still training when the signal comes.
    planner = start_node(NAME, dict(SLOW, max_training_s=120.0), NAMESPACE,
                         'aeq_ros.nodes.planner')
    test, publisher, navigator = activate(client)
    publisher.publish(maze_map(test.node.get_clock().now().to_msg(), 201))
    for _ in range(100):  # the maze is held once a pose off the room is on the map
        if navigator.plan(pose(0.5, 200.5), pose(0.5, 200.5))[1].error_code == Result.NONE:
            break
    far, start = pose(200.5, 0.5), pose(0.5, 200.5)
    server = ActionClient(test.node, action, name)
    test.wait_for(server.server_is_ready, what=f'the {name} server')
    request = action.Goal(start=start, use_start=True)
    if action is ComputePathToPose:
        request.goal = far
    else:
        request.goals = [pose(100.5, 100.5), far]
    sent = server.send_goal_async(request)
    test.wait_for(sent.done, what='the goal to be accepted')
    assert sent.result().accepted
    result = sent.result().get_result_async()
    planner.process.send_signal(signum)
    test.wait_for(result.done, 60.0, "the goal's result")
    assert result.result().status == GoalStatus.STATUS_ABORTED
    answer = result.result().result
    assert answer.error_code == action.Result.UNKNOWN, answer.error_msg
    assert 'the planner is stopping' in answer.error_msg and not answer.path.poses
    assert planner.process.wait(timeout=WAIT_S) == 0
    assert 'Traceback' not in planner.output(), planner.output()
