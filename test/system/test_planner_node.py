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
import time

from action_msgs.msg import GoalStatus
from aeq_ros.core.bond import BondTimes
from aeq_ros.core.generators import maze
from aeq_ros.messages.maps import values_to_occupancy
from aeq_ros.topics import LATCHED
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
import pytest
from rclpy.action import ActionClient

pytest.importorskip('nav2_msgs.action', reason='nav2_msgs is not built: `make interfaces` '
                    'builds it (it needs cmake and a C/C++ compiler)')
pytest.importorskip('bond.msg', reason='bond is not built: `make interfaces` builds it')

from aeq_ros.nodes.bond_link import BondLink  # noqa: E402, I100 (these need the builds)
from bond.msg import Status  # noqa: E402
from nav2_msgs.action import ComputePathToPose  # noqa: E402

Result = ComputePathToPose.Result
NAME = 'planner_server'
# The tests' own namespace: their latched maps stay off /map, where a later test's recorder
# (test_bag_recorder, in the same domain) would otherwise record them.
NAMESPACE = '/planner_test'
# The test's bond timeout: nav2's default is 4 s; shorter keeps the broken-bond test short.
BOND_TIMEOUT = 2.0
# A 13 x 13 room, walls 100 around, a closed 3 x 3 pocket at the top right, at 1 m a cell.
ROOM = np.zeros((13, 13), dtype=np.int8)
ROOM[[0, -1], :] = ROOM[:, [0, -1]] = 100
ROOM[1:5, 8] = ROOM[4, 8:12] = 100  # the pocket: rows 1-3, columns 9-11 (bottom-up)


class Manager:
    """nav2's lifecycle_manager for one node: its transitions, its order and its bond."""

    def __init__(self, client, node_name=NAME, bond_timeout=BOND_TIMEOUT):
        self.client, self.node_name, self.bond_timeout = client, node_name, bond_timeout
        self.change = client.node.create_client(ChangeState, f'{node_name}/change_state')
        self.get = client.node.create_client(GetState, f'{node_name}/get_state')
        self.bond = None

    def call(self, service, request, tries=1):
        """
        Call a service and wait for its answer, asking again up to ``tries`` times.

        A service can be ready before its answers can reach this client (DDS matches the two
        directions apart): GetState, which changes nothing, is asked again until it is.
        """
        client = self.client
        client.wait_for(service.service_is_ready, what=f'{service.srv_name}')
        for attempt in range(tries):
            future = service.call_async(request)
            last = attempt == tries - 1
            client.wait_for(lambda: future.done() or not last and future_late(future), 30.0,
                            f'an answer of {service.srv_name}')
            if future.done():
                return future.result()
            service.remove_pending_request(future)

    def state(self) -> int:
        return self.call(self.get, GetState.Request(), tries=10).current_state.id

    def transition(self, transition_id: int) -> bool:
        """Make one transition, then bond after activate and drop the bond after deactivate."""
        self.state()  # the node's answers reach this client
        done = self.call(self.change, ChangeState.Request(
            transition=Transition(id=transition_id))).success
        if transition_id == Transition.TRANSITION_ACTIVATE and done:
            self.bond = BondLink(self.client.node, self.node_name,
                                 BondTimes(0.1, self.bond_timeout))
            self.client.wait_for(lambda: self.bond.formed, self.bond_timeout / 2,
                                 f'the bond with {self.node_name}')
        if transition_id == Transition.TRANSITION_DEACTIVATE and self.bond is not None:
            self.bond.stop()
            self.bond = None
        return done

    def startup(self) -> None:
        """Configure, then activate, checking the primary state after each."""
        for transition, state in ((Transition.TRANSITION_CONFIGURE, State.PRIMARY_STATE_INACTIVE),
                                  (Transition.TRANSITION_ACTIVATE, State.PRIMARY_STATE_ACTIVE)):
            assert self.transition(transition)
            assert self.state() == state


def future_late(future, seconds=2.0):
    """Whether ``future`` has waited ``seconds`` since this was first asked about it."""
    asked = getattr(future, 'asked_at', None)
    if asked is None:
        future.asked_at = asked = time.monotonic()
    return time.monotonic() - asked > seconds


def room_map(stamp):
    """Return the room as an OccupancyGrid (row 0 at the origin)."""
    return values_to_occupancy(ROOM, 1.0, (0.0, 0.0, 0.0), 'map', stamp)


def maze_map(stamp, size=101):
    """Return a maze (long to learn) as an OccupancyGrid."""
    values = np.flipud(maze(size, size, 3).blocked).astype(np.int8) * 100
    return values_to_occupancy(values, 1.0, (0.0, 0.0, 0.0), 'map', stamp)


def pose(x, y, frame='map'):
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x, msg.pose.position.y = float(x), float(y)
    msg.pose.orientation.w = 1.0
    return msg


class Navigator:
    """An action client as bt_navigator uses compute_path_to_pose."""

    def __init__(self, client):
        self.client = client
        self.action = ActionClient(client.node, ComputePathToPose, 'compute_path_to_pose')
        client.wait_for(self.action.server_is_ready, what='the compute_path_to_pose server')

    def send(self, goal, start=None, planner_id='GridBased'):
        """Send a goal; return its handle (None if rejected)."""
        request = ComputePathToPose.Goal(goal=goal, planner_id=planner_id,
                                         use_start=start is not None)
        if start is not None:
            request.start = start
        future = self.action.send_goal_async(request)
        self.client.wait_for(future.done, what='the goal to be accepted or rejected')
        handle = future.result()
        return handle if handle.accepted else None

    def result(self, handle, timeout=60.0):
        """Wait for a goal's end; return (status, result)."""
        future = handle.get_result_async()
        self.client.wait_for(future.done, timeout, 'the result of a goal')
        return future.result().status, future.result().result

    def plan(self, goal, start=None, **options):
        handle = self.send(goal, start, **options)
        assert handle is not None, 'the goal was rejected'
        return self.result(handle)


def first_and_last(result):
    poses = result.path.poses
    return [(round(p.pose.position.x, 2), round(p.pose.position.y, 2))
            for p in (poses[0], poses[-1])]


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
    assert result.path.header.frame_id == 'map' and len(result.path.poses) == 9
    test.wait_for(lambda: plans, what='the path on plan, as nav2 publishes it')
    assert len(plans[0].poses) == 9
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


@pytest.fixture
def active_planner(planner, client):
    test = client(NAMESPACE)
    publisher = test.node.create_publisher(OccupancyGrid, 'map', LATCHED)
    publisher.publish(room_map(test.node.get_clock().now().to_msg()))
    Manager(test).startup()
    return test, publisher, Navigator(test)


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
    status, result = navigator.plan(pose(2.5, 2.5))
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


def test_a_new_goal_preempts_and_a_cancel_stops(active_planner):
    test, publisher, navigator = active_planner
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
                             'derive_from_map': 'false',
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
