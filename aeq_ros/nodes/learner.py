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
The learner node: trains on the map, start and goal it receives and publishes the greedy path.

Subscribes map, aeq/start, aeq/goal, goal_pose, initialpose; publishes plan, aeq/episode and
diagnostics (relative names). Training runs in time-boxed chunks on a timer, so the node keeps
answering parameter and topic traffic while it trains.
"""

from functools import partial

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig, restarting_changes
from aeq_ros.core.learning.trainer import warm_up
from aeq_ros.core.serving.decisions import Action, decide_end, decide_run, Decision
from aeq_ros.core.serving.session import MapInput, PlanningSession
from aeq_ros.messages.geometry import geometry_of, pose_input
from aeq_ros.messages.maps import map_problem, occupancy_values_bottom_up
from aeq_ros.messages.pose_checks import pose_problem
from aeq_ros.nodes.entry import main_of
from aeq_ros.nodes.learner_outputs import LearnerOutputs
from aeq_ros.nodes.plan_service import EXECUTOR_THREADS, PlanService
from aeq_ros.nodes.restarts import RestartBurst
from aeq_ros.parameters import SettingsNode
from aeq_ros.topics import LATCHED, RELIABLE
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Path
import rclpy
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node


class Learner(SettingsNode, Node):
    """Train one of the registry's learners on the received map; publish the greedy path."""

    def __init__(self, **kwargs):
        super().__init__('learner', **kwargs)
        self.declare_all_settings(config=LearnerConfig, node_config=LearnerNodeConfig)
        self.session = PlanningSession(self.config, self.node_config)
        self.session.owner = f'node {self.get_fully_qualified_name()}'
        self.map_input = self.start_pose = self.goal_pose = None
        self.exit_code = 0
        self.outputs = LearnerOutputs(self, self.session)
        self.create_subscription(OccupancyGrid, 'map', self.on_map, LATCHED)
        for msg_type, topic, what, qos in ((PoseStamped, 'aeq/start', 'start', LATCHED),
                                           (PoseStamped, 'aeq/goal', 'goal', LATCHED),
                                           (PoseStamped, 'goal_pose', 'goal', RELIABLE),
                                           (PoseWithCovarianceStamped, 'initialpose', 'start',
                                            RELIABLE)):
            self.create_subscription(msg_type, topic, partial(self.on_pose, what), qos)
        self.plans = PlanService(self, self.restart, lambda: self.node_config.exit_when_done)
        self.train_timer = self.create_timer(self.node_config.episode_period_s, self.on_train)
        self.train_timer.cancel()
        self.restarts = RestartBurst(self, self.node_config.restart_delay_s, self.restart)
        warm_up(self.get_logger().info)  # compile now (saying so), not at the first map
        self.outputs.state.say('waiting for a map, a start and a goal')

    def on_map(self, msg: OccupancyGrid) -> None:
        problem = map_problem(msg, self.node_config.max_cells)
        if problem:  # the last good map, run and plan stay
            return self.outputs.state.refuse(f'map refused: {problem}')
        self.map_input = MapInput(occupancy_values_bottom_up(msg),
                                  geometry_of(msg.info), msg.header.frame_id)
        self.restarts.schedule('a new map')

    def on_pose(self, what: str, msg) -> None:
        problem = pose_problem(msg, self.map_input and self.map_input.frame_id)
        if problem:
            return self.outputs.state.refuse(f'{what} refused: {problem}')
        setattr(self, f'{what}_pose', pose_input(msg))
        self.restarts.schedule(f'a new {what}')

    def restart(self, why: str) -> None:
        # A get_plan request's start and goal win over the topics' until it is answered.
        start, goal = self.plans.endpoints()
        try:
            self.apply(decide_run(self.session, self.map_input, start or self.start_pose,
                                  goal or self.goal_pose, why, self.plans.busy))
        except Exception as error:  # noqa: B902 (whatever it is, the node goes on)
            self.outputs.state.refuse(f'cannot start a run after {why}: '
                                      f'{type(error).__name__}: {error}')

    def apply(self, decision: Decision) -> None:
        for warning in decision.warnings:
            self.get_logger().warn(warning)
        for error in decision.errors:
            self.outputs.state.refuse(error)
        if decision.action is Action.WAIT:
            return self.outputs.state.say(decision.message)
        if decision.action is Action.KEEP:
            if not self.session.training:
                self.plans.answer(self.outputs.last_plan or Path())
            return self.get_logger().info(decision.message)
        self.train_timer.cancel()
        if decision.action is Action.REFUSE:  # the last good plan stays on plan
            self.outputs.state.refuse(decision.message)
            self.plans.answer(self.outputs.plan_msg([]))
            return self.end_if_scripted(1)
        self.get_logger().info(decision.message)
        if decision.action is Action.DONE:
            self.outputs.publish_plan(decision.plan)
            return self.finish()
        self.outputs.training_began(decision.first_episode)
        self.train_timer.reset()

    def on_train(self) -> None:
        if not self.session.training:
            return self.train_timer.cancel()
        room = self.outputs.room(self.train_timer)
        if not room:
            return
        paced = self.node_config.episode_period_s > 0
        chunk = self.session.train_for(self.node_config.chunk_seconds, 1 if paced else room)
        if self.outputs.after_chunk(chunk) and chunk.finished:
            self.train_timer.cancel()
            self.finish()

    def finish(self) -> None:
        self.plans.answer(self.outputs.last_plan)  # first: a request waits for it
        ending = decide_end(self.session)  # the summary may compute the optimum it names
        self.get_logger().info(ending.summary)
        self.get_logger().debug(f'run {self.session.run_id} plan: {self.session.final_path()}')
        self.outputs.ended(ending)
        self.outputs.publish_views()  # after the answer: large maps take time
        self.end_if_scripted(ending.exit_code)

    def end_if_scripted(self, code: int) -> None:
        if self.node_config.exit_when_done:
            self.exit_code = self.outputs.settle(code)
            rclpy.try_shutdown(context=self.context)

    def settings_changed(self, previous) -> None:
        changed = restarting_changes(previous['config'], self.config) + \
            restarting_changes(previous['node_config'], self.node_config)
        self.session.config, self.session.node_config = self.config, self.node_config
        self.train_timer.timer_period_ns = int(self.node_config.episode_period_s * 1e9)
        self.restarts.set_delay(self.node_config.restart_delay_s)
        if changed:
            self.restarts.schedule(f'a change of {", ".join(changed)}')

    def destroy_node(self) -> None:
        """Save the checkpoint (the last work of a stopping learner), then destroy the node."""
        self.plans.close()
        error = self.session.save()
        if error:
            self.get_logger().error(error)
        self.session.release()
        super().destroy_node()


main = main_of(Learner, lambda: MultiThreadedExecutor(num_threads=EXECUTOR_THREADS))

if __name__ == '__main__':
    main()
