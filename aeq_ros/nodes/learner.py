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

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig, restarting_changes
from aeq_ros.core.endpoints import PlanError
from aeq_ros.core.learners import warm_up
from aeq_ros.core.session import MapInput, PlanningSession
from aeq_ros.messages.geometry import geometry_of, path_to_msg, pose_input
from aeq_ros.messages.maps import map_problem, occupancy_values_bottom_up
from aeq_ros.messages.pose_checks import pose_problem
from aeq_ros.nodes.entry import main_of
from aeq_ros.nodes.episode_flow import EpisodeFlow
from aeq_ros.nodes.learned_views import LearnedViews
from aeq_ros.nodes.learner_state import LearnerState
from aeq_ros.nodes.plan_service import EXECUTOR_THREADS, PlanService
from aeq_ros.nodes.restarts import RestartBurst
from aeq_ros.parameters import apply_changes, declare_settings, refusal
from aeq_ros.topics import LATCHED, publish_while_up, RELIABLE
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Path
import rclpy
from rclpy.duration import Duration
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node


class Learner(Node):
    """Train AEQ, Q-learning, SARSA or Dyna-AEQ on the received map; publish the greedy path."""

    def __init__(self, **kwargs):
        super().__init__('learner', **kwargs)
        self.config = declare_settings(self, LearnerConfig)
        self.node_config = declare_settings(self, LearnerNodeConfig)
        self.session = PlanningSession(self.config, self.node_config)
        self.session.owner = f'node {self.get_fully_qualified_name()}'
        self.map_input = self.start_pose = self.goal_pose = None
        self.last_plan, self.converged_said, self.exit_code = None, False, 0
        self.last_plan_at, self.plan_pending = None, False
        self.plan_pub = self.create_publisher(Path, 'plan', LATCHED)
        self.episodes = EpisodeFlow(self)
        self.state = LearnerState(self)
        self.create_subscription(OccupancyGrid, 'map', self.on_map, LATCHED)
        self.create_subscription(PoseStamped, 'aeq/start', self.on_start, LATCHED)
        self.create_subscription(PoseStamped, 'aeq/goal', self.on_goal, LATCHED)
        self.create_subscription(PoseStamped, 'goal_pose', self.on_goal, RELIABLE)
        self.create_subscription(PoseWithCovarianceStamped, 'initialpose', self.on_start,
                                 RELIABLE)
        self.plans = PlanService(self)
        self.views = LearnedViews(self)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.add_post_set_parameters_callback(self.after_set_parameters)
        self.train_timer = self.create_timer(self.node_config.episode_period_s, self.on_train)
        self.train_timer.cancel()
        self.restarts = RestartBurst(self, self.node_config.restart_delay_s, self.restart)
        warm_up()  # load the compiled kernel now, not when the first map arrives
        self.state.say('waiting for a map, a start and a goal')

    def on_map(self, msg: OccupancyGrid) -> None:
        problem = map_problem(msg, self.node_config.max_cells)
        if problem:  # the last good map, run and plan stay
            return self.state.refuse(f'map refused: {problem}')
        self.map_input = MapInput(occupancy_values_bottom_up(msg),
                                  geometry_of(msg.info), msg.header.frame_id)
        self.restarts.schedule('a new map')

    def on_start(self, msg) -> None:
        if self.accept_pose(msg, 'start'):
            self.start_pose = pose_input(msg)
            self.restarts.schedule('a new start')

    def on_goal(self, msg: PoseStamped) -> None:
        if self.accept_pose(msg, 'goal'):
            self.goal_pose = pose_input(msg)
            self.restarts.schedule('a new goal')

    def plan_for(self) -> None:
        """Train on the get_plan request that begins (the session checks its frames)."""
        self.start_run('a get_plan request')

    def accept_pose(self, msg, what: str) -> bool:
        problem = pose_problem(msg, self.map_input and self.map_input.frame_id)
        if problem:
            self.state.refuse(f'{what} refused: {problem}')
        return not problem

    def restart(self, why: str) -> None:
        try:
            self.start_run(why)
        except Exception as error:  # noqa: B902 (whatever it is, the node goes on)
            self.state.refuse(f'cannot start a run after {why}: {type(error).__name__}: {error}')

    def start_run(self, why: str) -> None:
        # Every time, as unknown_is_free or robot_radius may have changed. A get_plan request's
        # start and goal win over the topics' until it is answered.
        start, goal = self.plans.endpoints()
        self.session.set_inputs(self.map_input, start or self.start_pose, goal or self.goal_pose)
        if self.session.missing():
            if self.plans.busy:  # e.g. an empty start frame before any start: answer at once
                missing = ' and no '.join(self.session.missing())
                self.state.refuse(f'cannot plan after {why}: no {missing} yet')
                self.plans.answer(Path())
            return self.state.say(f'waiting for {", ".join(self.session.missing())}')
        if self.session.unchanged():  # e.g. the same map republished: keep the run
            if not self.session.training:
                self.plans.answer(self.last_plan or Path())
            return self.get_logger().info(f'{why}: the same as the current run, kept')
        self.train_timer.cancel()
        try:
            run = self.session.begin()
        except PlanError as error:
            self.state.refuse(f'cannot plan after {why}: {error}')
            self.plans.answer(self.plan_msg([]))  # the last good plan stays on plan
            return self.end_if_scripted(1)
        if run.checkpoint_note:
            self.get_logger().warn(f'checkpoint not used: {run.checkpoint_note}')
        if run.checkpoint_error:
            self.state.refuse(f'checkpoint not used: {run.checkpoint_error}')
        self.episodes.first_episode = run.resumed_from or 0
        self.get_logger().info(self.session.describe(run, why))
        if run.trivial or not self.session.training:  # start == goal, or a finished checkpoint
            self.publish_plan([self.session.start] if run.trivial else
                              self.session.trainer.final_path())
            return self.finish()
        self.state.training_began()
        self.converged_said = False
        self.train_timer.reset()

    def on_train(self) -> None:
        if not self.session.training:
            return self.train_timer.cancel()
        room = self.episodes.room(self.train_timer, self.node_config.episode_period_s,
                                  self.node_config.min_episode_subscribers)
        if not room:
            return
        paced = self.node_config.episode_period_s > 0
        chunk = self.session.train_for(self.node_config.chunk_seconds, 1 if paced else room)
        if not self.episodes.publish(self.session, chunk.results, self.config.algorithm,
                                     chunk.finished):
            return
        if chunk.checkpoint_error:
            self.state.refuse(chunk.checkpoint_error)
        path = self.session.trainer.final_path()
        self.state.log_progress(self.node_config.progress_period_s)
        if not chunk.finished and self.node_config.episode_period_s > 0:  # a run to watch
            self.views.publish(self.session, self.node_config.visual_period_s)
        self.plan_pending |= chunk.path_changed and path is not None
        if chunk.finished or (self.plan_pending and self.plan_due()):
            self.publish_plan(path)  # an empty plan only when the run ends without a path
        if chunk.results and chunk.results[-1].converged and not self.converged_said:
            self.converged_said = True
            self.state.say('converged')
        if chunk.finished:
            self.train_timer.cancel()
            self.finish()

    def plan_msg(self, path) -> Path:
        return path_to_msg(path or [], self.session.geometry, self.session.frame_id,
                           self.get_clock().now().to_msg())

    def plan_due(self) -> bool:
        # A long path costs a message of thousands of poses: at most every plan_period_s,
        # except in a paced run, which is there to be watched.
        if self.node_config.episode_period_s > 0 or self.last_plan_at is None:
            return True
        waited = (self.get_clock().now() - self.last_plan_at).nanoseconds
        return waited >= self.node_config.plan_period_s * 1e9

    def publish_plan(self, path) -> None:
        self.last_plan, self.plan_pending = self.plan_msg(path), False
        self.last_plan_at = self.get_clock().now()
        publish_while_up(self, self.plan_pub, self.last_plan)

    def finish(self) -> None:
        summary = self.session.summary()
        self.get_logger().info(summary)
        self.get_logger().debug(f'run {self.session.run_id} plan: {self.session.final_path()}')
        failure = self.session.failure()
        if failure:  # e.g. TIMEOUT: the time budget ran out before any path
            self.state.refuse(f'finished without a plan: {failure}')
        else:
            self.state.say('finished: ' + summary.split('\n')[0])
        self.plans.answer(self.last_plan)
        self.views.publish(self.session, 0.0, force=True)  # after the answer: large maps take time
        trainer = self.session.trainer
        if trainer is not None and trainer.final_path() is None:  # a scripted run has failed
            self.get_logger().error(
                f'run {self.session.run_id} ended without a path to the goal; on a real map '
                'the settings of msg_configs/learner_real_maps.yaml find one')
            return self.end_if_scripted(1)
        self.end_if_scripted(0)

    def end_if_scripted(self, code: int) -> None:
        if self.node_config.exit_when_done:
            # Every episode must reach the monitor; the latched plan's readers (RViz) may ack
            # only at Fast DDS's next heartbeat, seconds away, so that wait is short.
            if not self.episodes.all_arrived():
                code = code or 1
            self.plan_pub.wait_for_all_acked(Duration(seconds=0.5))
            self.exit_code = code
            rclpy.try_shutdown(context=self.context)

    def on_set_parameters(self, parameters):
        self.pending_config, problems = apply_changes(self.config, parameters)
        self.pending_node_config, node_problems = apply_changes(self.node_config, parameters)
        return refusal(problems + node_problems)

    def after_set_parameters(self, parameters) -> None:
        changed = restarting_changes(self.config, self.pending_config) + \
            restarting_changes(self.node_config, self.pending_node_config)
        self.config, self.node_config = self.pending_config, self.pending_node_config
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
