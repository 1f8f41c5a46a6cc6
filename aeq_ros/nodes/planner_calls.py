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
The planner's costmap and the planner_server calls beside compute_path_to_pose.

As nav2's planner_server: the global costmap node (nodes.global_costmap) is created at the
planner's configure, spun in its executor and taken through the same transitions; each update
is the planner's map input (with costs). ``compute_path_through_poses`` plans leg by leg with
the planner's session (aeq_ros.core.serving.plan_calls), ``is_path_valid`` checks a path on the
current costmap; starts and goals in another frame are moved into the map's with TF.
"""

from aeq_ros.core.maps.endpoints import UNKNOWN
from aeq_ros.core.serving.goals import plan_goal, PlanAnswer
from aeq_ros.core.serving.plan_calls import (costmap_path_validity, goal_ending, in_frame,
                                             plan_through, PlanCallsConfig, rate_warning)
from aeq_ros.core.serving.session import MapInput, PoseInput
from aeq_ros.core.serving.tf_buffer import TfBuffer
from aeq_ros.messages.geometry import path_to_msg, pose_input, quaternion_to_yaw
from aeq_ros.nodes.global_costmap import GlobalCostmapNode
from aeq_ros.nodes.tf_listener import stamp_seconds, TfListener
from aeq_ros.parameters import current_settings
from nav2_msgs.action import ComputePathThroughPoses
from nav2_msgs.srv import IsPathValid
from rclpy.action import ActionServer, CancelResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.lifecycle import TransitionCallbackReturn

ThroughResult = ComputePathThroughPoses.Result


class PlannerCalls:
    """What the planner owns beside its action: the costmap, TF, two more calls."""

    def __init__(self, planner):
        self.planner, self.buffer = planner, TfBuffer()
        self.settings = current_settings(planner, PlanCallsConfig)
        self.listener = TfListener(planner, self.buffer)
        self.costmap = GlobalCostmapNode(planner.get_namespace().rstrip('/'), self.buffer,
                                         self.on_costmap, context=planner.context)
        self.costmap.max_cells, self.costmap.on_refused = planner.settings.max_cells, \
            self.on_refused
        planner.executor.add_node(self.costmap)
        if self.costmap.trigger_configure() != TransitionCallbackReturn.SUCCESS:
            raise RuntimeError(f'the global costmap cannot configure: {self.costmap.problem}')
        self.server = ActionServer(
            planner, ComputePathThroughPoses, 'compute_path_through_poses', self.execute,
            goal_callback=planner.on_goal, cancel_callback=lambda _: CancelResponse.ACCEPT,
            handle_accepted_callback=planner.on_accepted,
            callback_group=ReentrantCallbackGroup())
        self.valid = planner.create_service(IsPathValid, 'is_path_valid', self.is_path_valid)

    def on_costmap(self, values, geometry, frame_id: str, costs) -> None:
        self.planner.map_input = MapInput(values, geometry, frame_id, costs)

    def on_refused(self, why: str) -> None:
        """Keep why the last map was refused: a goal without a map is told it."""
        self.planner.map_refused = why

    def transition(self, name: str) -> None:
        """Take the costmap through the planner's transition: activate or deactivate."""
        getattr(self.costmap, f'trigger_{name}')()

    def close(self) -> None:
        """Undo everything (the planner's cleanup)."""
        self.server.destroy()
        self.planner.destroy_service(self.valid)
        self.listener.close()
        # From whichever state the planner's transition left it in (active, when the planner
        # shuts down from active): shutdown is a transition of every primary state.
        self.costmap.trigger_shutdown()
        self.planner.executor.remove_node(self.costmap)
        self.costmap.destroy_node()

    def in_map_frame(self, msg, map_frame: str) -> PoseInput:
        """Return a PoseStamped in the map's frame, moved with TF at its stamp if need be."""
        pose, error = in_frame(self.buffer, pose_input(msg),
                               quaternion_to_yaw(msg.pose.orientation),
                               stamp_seconds(msg.header.stamp), map_frame,
                               self.settings.transform_tolerance)
        if error is not None:
            self.planner.get_logger().error(error.nav2_message())
        return pose

    def face_goal(self, path, goal_msg) -> None:
        """Give a plan's last pose the goal's orientation (NavFn's default)."""
        if path.poses:
            path.poses[-1].pose.orientation = goal_msg.pose.orientation

    def warn_if_slow(self, seconds: float) -> None:
        warning = rate_warning(seconds, self.settings.expected_planner_frequency)
        if warning:
            self.planner.get_logger().warn(warning)

    def execute(self, goal_handle):
        """Answer ComputePathThroughPoses: one plan through the goals, in order."""
        planner, goal = self.planner, goal_handle.request
        began = planner.get_clock().now()
        map_input = planner.map_input
        frame = map_input.frame_id if map_input else 'map'
        start, why = self.in_map_frame(goal.start, frame), ''
        if not goal.use_start:
            start, why = planner.robot.pose(frame)
        goals = [self.in_map_frame(each, frame) for each in goal.goals]

        def leg(start, goal_pose):
            return plan_goal(planner.session, lambda: planner.map_input, start, goal_pose,
                             lambda: planner.order.stop_reason(
                                 goal_handle, goal_handle.is_cancel_requested),
                             (goal.planner_id, planner.settings.planner_id), why,
                             planner.map_refused or 'no map has been received yet')

        def end_of(answer):
            x, y = planner.session.geometry.centre_of(answer.cells[-1])
            return PoseInput(x, y, frame)

        try:
            answer = plan_through(goals, start, leg, end_of)
        except Exception as error:  # noqa: B902 (whatever it is, the node goes on)
            answer = PlanAnswer(code=UNKNOWN, message=f'{UNKNOWN}: {type(error).__name__}: '
                                f'{error}')
        result = ThroughResult(error_msg=answer.message)
        if answer.code:
            result.error_code = getattr(ThroughResult, answer.code)
        elif not answer.stopped:
            result.path = path_to_msg(answer.cells, planner.session.geometry, frame,
                                      planner.get_clock().now().to_msg())
            self.face_goal(result.path, goal.goals[-1])
        result.planning_time = (planner.get_clock().now() - began).to_msg()
        self.warn_if_slow((planner.get_clock().now() - began).nanoseconds * 1e-9)
        getattr(goal_handle, goal_ending(answer))()
        for handle in planner.order.done(goal_handle):  # the goal that waited plans now
            handle.execute()
        return result

    def is_path_valid(self, request, response):
        """Answer IsPathValid on the current costmap, as nav2 jazzy."""
        response.is_valid = costmap_path_validity(
            self.costmap.updates, self.buffer,
            [(p.pose.position.x, p.pose.position.y) for p in request.path.poses])
        return response
