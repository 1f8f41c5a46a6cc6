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

Named planner_server; configure creates its global costmap (nodes.planner_calls: the map
input, TF and the other calls) and subscribes the robot's pose, and creates the
``compute_path_to_pose`` action server (once: it stays, rejecting goals unless active, so that
no result is lost with it); activate lets it take goals and starts the bond with nav2's
lifecycle_manager; deactivate, cleanup and shutdown abort the goals in flight with the reason
and break the bond. Every ChangeState is answered and every
failing transition says why (nodes/lifecycle.py). aeq_ros.core.serving.goals decides which goal
plans and each goal's answer (docs/nav2.md).
"""

from aeq_ros.core.config import LearnerNodeConfig
from aeq_ros.core.maps.endpoints import UNKNOWN
from aeq_ros.core.serving.goals import (goal_end, GoalOrder, plan_goal, PlanAnswer,
                                        PlannerConfig, PlannerTrainingConfig, warm_up_for)
from aeq_ros.core.serving.plan_calls import PlanCallsConfig
from aeq_ros.core.serving.session import PlanningSession
from aeq_ros.messages.geometry import PlanMessages
from aeq_ros.nodes.bond_link import server_bond
from aeq_ros.nodes.entry import main_of
from aeq_ros.nodes.lifecycle import AnsweringLifecycleNode
from aeq_ros.nodes.planner_calls import PlannerCalls
from aeq_ros.nodes.robot_pose import pose_topic_problem, RobotPose
from aeq_ros.parameters import SettingsNode
from aeq_ros.topics import publish_while_up
from nav2_msgs.action import ComputePathToPose
from nav_msgs.msg import Path
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

Result = ComputePathToPose.Result
SUCCESS = TransitionCallbackReturn.SUCCESS
# Goal and result requests: every one kept until read, so that a burst of goals loses none.
EVERY = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                   reliability=ReliabilityPolicy.RELIABLE)
GOAL_END_S = 5.0  # a transition waits this long for the goal that plans to be aborted
STOPPING = 'aborted: the planner is stopping'  # a signal, or the node destroyed


class Planner(SettingsNode, AnsweringLifecycleNode):
    """nav2's planner_server, answered by the learners of aeq_ros."""

    def __init__(self, **kwargs):
        super().__init__('planner_server', **kwargs)
        self.declare_all_settings(training=PlannerTrainingConfig, settings=PlannerConfig,
                                  calls_settings=PlanCallsConfig)  # read by PlannerCalls
        self.node_config = LearnerNodeConfig(warm_start=False)
        self.active, self.map_input, self.map_refused, self.bond = False, None, '', None
        self.server = self.robot = self.calls = None
        self.order = GoalOrder()
        self.plan_ready = self.create_guard_condition(self.publish_plan)

    def check_settings(self, candidates) -> list:
        settings, problems = candidates['settings'], []
        if settings.max_cells != self.settings.max_cells:  # a peer must not lift the bound
            problems.append('max_cells bounds the memory a map may take: it is set at '
                            'start-up only')
        return problems + [p for p in [pose_topic_problem(self, settings.pose_topic)] if p]

    def on_configure(self, state) -> TransitionCallbackReturn:
        problem = pose_topic_problem(self, self.settings.pose_topic)
        if problem:  # given at start-up
            self.get_logger().error(f'cannot configure: {problem}')
            return TransitionCallbackReturn.FAILURE
        self.session = PlanningSession(self.training, self.node_config)
        self.plans, self.plan_to_publish = PlanMessages(), None
        warm_up_for(self.training)  # compile (or load) what goals run now, not at the first
        self.calls = PlannerCalls(self)  # the costmap (the map input), TF, the other calls
        self.robot = RobotPose(self, self.settings.pose_topic, self.settings.robot_base_frame,
                               self.calls.buffer)
        self.plan_pub = self.create_publisher(Path, 'plan', 1)
        if self.server is None:
            self.server = ActionServer(
                self, ComputePathToPose, 'compute_path_to_pose', self.execute,
                goal_callback=self.on_goal, cancel_callback=lambda _: CancelResponse.ACCEPT,
                handle_accepted_callback=self.on_accepted, goal_service_qos_profile=EVERY,
                result_service_qos_profile=EVERY, callback_group=ReentrantCallbackGroup())
        self.get_logger().info(f'configured: {self.training.algorithm}, planner_id '
                               f'{self.settings.planner_id!r}')
        return SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        self.bond = server_bond(self, self.settings.bond_heartbeat_period)
        self.calls.transition('activate')
        self.order.reopen()
        self.active = True
        return super().on_activate(state)

    def stop_goals(self, why: str) -> None:
        """Abort the goals in flight with ``why``; wait for the one that plans; break the bond."""
        self.active = False
        pending, answered = self.order.close(why, GOAL_END_S)
        for handle in pending:
            handle.execute()  # answered at once, with the reason
        if not answered:
            self.get_logger().error(f'the goal that plans did not stop within {GOAL_END_S:g} s')
        if self.bond is not None:
            self.bond.stop()
            self.bond = None

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self.stop_goals('aborted: the planner was deactivated')
        self.calls.transition('deactivate')
        return super().on_deactivate(state)

    def on_cleanup(self, state) -> TransitionCallbackReturn:
        if self.robot is not None:
            self.calls.close()
            self.robot.close(self)
            self.destroy_publisher(self.plan_pub)
        self.robot = self.calls = self.map_input = None
        return SUCCESS

    def on_shutdown(self, state) -> TransitionCallbackReturn:
        self.stop_goals('aborted: the planner is shutting down')
        return self.on_cleanup(state)

    def on_goal(self, request) -> GoalResponse:
        if not self.active:
            self.get_logger().warn('goal rejected: planner_server is not active')
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def on_accepted(self, goal_handle) -> None:
        for handle in self.order.arrive(goal_handle):  # no goal waits in a thread
            handle.execute()

    def execute(self, goal_handle):
        began = self.get_clock().now()
        try:
            answer = self.answer(goal_handle, goal_handle.request)
        except Exception as error:  # noqa: B902 (whatever it is, the node goes on)
            answer = PlanAnswer(code=UNKNOWN, message=f'{UNKNOWN}: '
                                f'{type(error).__name__}: {error}')
        result, new_plan = Result(error_msg=answer.message), False
        if answer.code:
            self.get_logger().warn(f'goal aborted: {answer.message}')
            result.error_code = getattr(Result, answer.code)  # nav2's number for the name
        elif not answer.stopped:  # a repeat's path is the last one, restamped
            result.path, new_plan = self.plans.served(answer.cells, self.session.geometry,
                                                      self.session.frame_id,
                                                      self.get_clock().now().to_msg())
            self.calls.face_goal(result.path, goal_handle.request.goal)
            if answer.learned:
                self.get_logger().info(f'goal answered from what was learned in '
                                       f'{answer.seconds * 1e3:.1f} ms')
        result.planning_time = (self.get_clock().now() - began).to_msg()
        self.calls.warn_if_slow((self.get_clock().now() - began).nanoseconds * 1e-9)
        getattr(goal_handle, goal_end(answer))()  # preempted: aborted with no error code
        if new_plan:  # as nav2, for RViz, once the answer is on its way: a long path takes ms
            self.plan_to_publish = result.path
            self.plan_ready.trigger()
        for handle in self.order.done(goal_handle):
            handle.execute()
        return result

    def publish_plan(self) -> None:
        plan, self.plan_to_publish = self.plan_to_publish, None
        if plan is not None:
            publish_while_up(self, self.plan_pub, plan)

    def answer(self, goal_handle, goal) -> PlanAnswer:
        frame = self.map_input.frame_id if self.map_input else 'map'
        start, why = self.calls.in_map_frame(goal.start, frame), ''
        if not goal.use_start:  # the robot's pose
            start, why = self.robot.pose(frame)
        goal_pose = self.calls.in_map_frame(goal.goal, frame)  # moved with TF if need be
        return plan_goal(self.session, lambda: self.map_input, start, goal_pose,
                         lambda: self.order.stop_reason(goal_handle,
                                                        goal_handle.is_cancel_requested),
                         (goal.planner_id, self.settings.planner_id), why,
                         self.map_refused or 'no map has been received yet')

    def stop_while_spinning(self) -> None:
        """After a signal (nodes/entry.py): abort the goals while their results can go out."""
        self.stop_goals(STOPPING)

    def destroy_node(self) -> None:
        """Abort the goals, break the bond (the manager hears it at once), destroy the node."""
        self.stop_goals(STOPPING)
        super().destroy_node()


# Threads: the default group's one (map, lifecycle services, bond), the action server's
# callbacks: the goal that plans, the goals answered at once, goal and result requests.
main = main_of(Planner, lambda: MultiThreadedExecutor(num_threads=8))

if __name__ == '__main__':
    main()
