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
A drop-in for nav2's planner_server: a lifecycle node serving ComputePathToPose by learning.

Named planner_server; configure creates its global costmap (nodes.planner_calls: the map input,
TF and the other calls) and subscribes the robot's pose, and creates the
``compute_path_to_pose`` action server; activate
lets it take goals and starts the bond with nav2's lifecycle_manager; deactivate stops the goal
that plans and breaks the bond; cleanup and shutdown remove it all. aeq_ros.core.planner decides
each goal's answer (docs/nav2.md).
"""

from aeq_ros.core.bond import BondTimes, DEFAULT_HEARTBEAT_TIMEOUT
from aeq_ros.core.config import LearnerNodeConfig
from aeq_ros.core.endpoints import UNKNOWN
from aeq_ros.core.learners import warm_up
from aeq_ros.core.plan_calls import PlanCallsConfig
from aeq_ros.core.planner import (CANCELED, GoalOrder, plan_goal, PlanAnswer, PlannerConfig,
                                  PlannerTrainingConfig)
from aeq_ros.core.session import PlanningSession
from aeq_ros.messages.geometry import path_to_msg
from aeq_ros.nodes.bond_link import BondLink
from aeq_ros.nodes.entry import main_of
from aeq_ros.nodes.planner_calls import PlannerCalls
from aeq_ros.nodes.robot_pose import RobotPose
from aeq_ros.parameters import current_settings, declare_settings, SettingsError
from aeq_ros.topics import publish_while_up
from nav2_msgs.action import ComputePathToPose
from nav_msgs.msg import Path
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

Result = ComputePathToPose.Result


class Planner(LifecycleNode):
    """nav2's planner_server, answered by the learners of aeq_ros."""

    def __init__(self, **kwargs):
        super().__init__('planner_server', **kwargs)
        self.training = declare_settings(self, PlannerTrainingConfig)
        self.settings = declare_settings(self, PlannerConfig)
        declare_settings(self, PlanCallsConfig)  # read by PlannerCalls at configure
        self.node_config = LearnerNodeConfig(warm_start=False)
        self.active, self.map_input, self.bond = False, None, None
        self.server = self.robot = self.calls = None
        self.order = GoalOrder()

    def on_configure(self, state) -> TransitionCallbackReturn:
        try:  # the values set since start-up, checked again
            self.training = current_settings(self, PlannerTrainingConfig)
            self.settings = current_settings(self, PlannerConfig)
        except (SettingsError, TypeError, ValueError) as error:
            self.get_logger().error(f'cannot configure: {error}')
            return TransitionCallbackReturn.FAILURE
        self.session, self.last_path = PlanningSession(self.training, self.node_config), None
        warm_up()  # load the compiled kernel now, not at the first goal
        self.calls = PlannerCalls(self)  # the costmap (map input), TF, the other calls
        self.robot = RobotPose(self, self.settings.pose_topic, self.settings.robot_base_frame,
                               self.calls.buffer)
        self.plan_pub = self.create_publisher(Path, 'plan', 1)
        self.server = ActionServer(
            self, ComputePathToPose, 'compute_path_to_pose', self.execute,
            goal_callback=self.on_goal, cancel_callback=lambda _: CancelResponse.ACCEPT,
            handle_accepted_callback=self.on_accepted, callback_group=ReentrantCallbackGroup())
        self.get_logger().info(f'configured: {self.training.algorithm}, planner_id '
                               f'{self.settings.planner_id!r}')
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        self.calls.transition('activate')
        self.active = True
        period = self.settings.bond_heartbeat_period
        if period > 0:  # nav2's server side: its own heartbeat timeout disabled
            self.bond = BondLink(self, self.get_name(), BondTimes(period, 0.0))
            self.get_logger().info(f'bond {self.get_name()!r} to the lifecycle manager, '
                                   f'heartbeat every {period:g} s (nav2 expects one within '
                                   f'its bond_timeout, {DEFAULT_HEARTBEAT_TIMEOUT:g} s)')
        return super().on_activate(state)

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self.calls.transition('deactivate')
        self.active = False
        self.order.arrive(None)  # the goal that plans stops at its next check
        if self.bond is not None:
            self.bond.stop()
            self.bond = None
        return super().on_deactivate(state)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        if self.server is not None:
            self.server.destroy()
            self.calls.close()
            self.robot.close(self)
            self.destroy_publisher(self.plan_pub)
        self.server = self.robot = self.calls = self.map_input = None
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        if self.active:
            self.on_deactivate(state)
        return self.on_cleanup(state)

    def on_goal(self, request) -> GoalResponse:
        if not self.active:
            self.get_logger().warn('goal rejected: planner_server is not active')
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def on_accepted(self, goal_handle) -> None:
        self.order.arrive(goal_handle)  # a newer goal preempts the one that plans
        goal_handle.execute()

    def execute(self, goal_handle):
        goal = goal_handle.request
        began = self.get_clock().now()
        with self.order.planning:  # the goal before stops within a chunk of training
            try:
                answer = self.answer(goal_handle, goal)
            except Exception as error:  # noqa: B902 (whatever it is, the node goes on)
                answer = PlanAnswer(code=UNKNOWN, message=f'{UNKNOWN}: '
                                    f'{type(error).__name__}: {error}')
        if answer.learned:
            self.get_logger().info(f'goal answered from what was learned in '
                                   f'{answer.seconds * 1e3:.1f} ms')
        result = Result(error_msg=answer.message)
        if answer.code:
            self.get_logger().warn(f'goal aborted: {answer.message}')
            result.error_code = getattr(Result, answer.code)  # nav2's number for the name
        elif not answer.stopped:
            result.path = self.path_of(answer.cells)
            self.calls.face_goal(result.path, goal.goal)
        result.planning_time = (self.get_clock().now() - began).to_msg()
        self.calls.warn_if_slow((self.get_clock().now() - began).nanoseconds * 1e-9)
        if answer.stopped == CANCELED:
            goal_handle.canceled()
        elif answer.code or answer.stopped:  # preempted: nav2 aborts it with no error code
            goal_handle.abort()
        else:
            goal_handle.succeed()
        return result

    def path_of(self, cells):
        # A repeat's path is the last one, restamped: a path of many poses costs tens of ms
        # to build, more than a repeat may take.
        stamp = self.get_clock().now().to_msg()
        key = (cells, self.session.geometry, self.session.frame_id)
        if self.last_path is None or self.last_path[0] != key:
            self.last_path = (key, path_to_msg(
                cells, self.session.geometry, self.session.frame_id, stamp))
            publish_while_up(self, self.plan_pub, self.last_path[1])  # as nav2, for RViz
        self.last_path[1].header.stamp = stamp
        return self.last_path[1]

    def answer(self, goal_handle, goal) -> PlanAnswer:
        map_input = self.map_input
        frame = map_input.frame_id if map_input else 'map'
        start, why = self.calls.in_map_frame(goal.start, frame), ''
        if not goal.use_start:  # the robot's pose
            start, why = self.robot.pose(frame)
        goal_pose = self.calls.in_map_frame(goal.goal, frame)  # moved with TF if need be
        return plan_goal(self.session, map_input, start, goal_pose,
                         lambda: self.order.stop_reason(goal_handle,
                                                        goal_handle.is_cancel_requested),
                         (goal.planner_id, self.settings.planner_id), why)

    def destroy_node(self) -> None:
        """Break the bond (the manager hears it at once), then destroy the node."""
        if self.bond is not None:
            self.bond.stop()
        super().destroy_node()


# Threads: the default group's one (map, lifecycle services, bond), the action server's services
# and the goals that wait for the one that plans to stop.
main = main_of(Planner, lambda: MultiThreadedExecutor(num_threads=8))

if __name__ == '__main__':
    main()
