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
The planner's test clients: nav2's lifecycle_manager (transitions and bond) and bt_navigator.

For test/node (in-process) and test/system (processes) alike. Import it only once nav2_msgs and
bond are built (the tests skip before, naming `make interfaces`).
"""

import time

from aeq_ros.core.maps.generators import maze
from aeq_ros.core.serving.bond import BondTimes
from aeq_ros.messages.maps import values_to_occupancy
from aeq_ros.nodes.bond_link import BondLink
from geometry_msgs.msg import PoseStamped
from lifecycle_msgs.msg import State, Transition
from lifecycle_msgs.srv import ChangeState, GetState
from nav2_msgs.action import ComputePathToPose
import numpy as np
from rclpy.action import ActionClient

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

    def __init__(self, client, **qos):
        self.client = client
        self.action = ActionClient(client.node, ComputePathToPose, 'compute_path_to_pose', **qos)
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
