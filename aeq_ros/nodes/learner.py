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

"""The learner node: trains on the map, start and goal it receives and publishes the greedy path.

Topics (relative names): subscribes map, aeq/start, aeq/goal, goal_pose, initialpose; publishes
plan, aeq/episode and diagnostics. Training runs in time-boxed chunks on a timer, so the node
keeps answering parameter and topic traffic while it trains.
"""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Path
import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from aeq_ros import conversions
from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig
from aeq_ros.core.session import PlanError, PlanningSession
from aeq_ros.parameters import apply_changes, declare_settings, refusal, SettingsError

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
EVERY_EPISODE = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                           reliability=ReliabilityPolicy.RELIABLE)


class Learner(Node):
    """Train AEQ, Q-learning or SARSA on the received map and publish the greedy path."""

    def __init__(self):
        super().__init__('learner')
        self.config = declare_settings(self, LearnerConfig)
        self.node_config = declare_settings(self, LearnerNodeConfig)
        self.session = PlanningSession(self.config)
        self.map_info = self.start_pose = self.goal_pose = None
        self.frame_id = 'map'
        self.plan_pub = self.create_publisher(Path, 'plan', LATCHED)
        self.episode_pub = self.create_publisher(DiagnosticStatus, 'aeq/episode', EVERY_EPISODE)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.create_subscription(OccupancyGrid, 'map', self.on_map, LATCHED)
        self.create_subscription(PoseStamped, 'aeq/start', self.on_start, LATCHED)
        self.create_subscription(PoseStamped, 'aeq/goal', self.on_goal, LATCHED)
        self.create_subscription(PoseStamped, 'goal_pose', self.on_goal, 10)
        self.create_subscription(PoseWithCovarianceStamped, 'initialpose', self.on_start, 10)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.add_post_set_parameters_callback(self.after_set_parameters)
        self.train_timer = self.create_timer(self.node_config.episode_period_s, self.on_train)
        self.train_timer.cancel()
        self.create_timer(1.0, self.publish_state)
        self.state = (DiagnosticStatus.OK, 'waiting for a map, a start and a goal')
        self.publish_state()

    def on_map(self, msg: OccupancyGrid) -> None:
        values = conversions.occupancy_values(msg)
        self.session.blocked = conversions.blocked_cells(
            values, self.config.unknown_is_free, self.node_config.occupied_from)
        self.map_info, self.frame_id = msg.info, msg.header.frame_id or 'map'
        self.get_logger().info(f'map {msg.info.width} x {msg.info.height} cells received')
        self.restart('a new map')

    def on_start(self, msg) -> None:
        self.start_pose = msg.pose.pose if hasattr(msg.pose, 'pose') else msg.pose
        self.restart('a new start')

    def on_goal(self, msg: PoseStamped) -> None:
        self.goal_pose = msg.pose
        self.restart('a new goal')

    def to_cell(self, pose):
        """The map cell of a pose; (-1, -1), which check() reports, when it is off the map."""
        if pose is None or self.map_info is None:
            return None
        cell = conversions.xy_to_cell(pose.position.x, pose.position.y, self.map_info)
        return cell if cell is not None else (-1, -1)

    def restart(self, why: str) -> None:
        self.train_timer.cancel()
        self.session.trainer = None
        self.session.start = self.to_cell(self.start_pose)
        self.session.goal = self.to_cell(self.goal_pose)
        missing = self.session.missing()
        if missing:
            self.set_state(DiagnosticStatus.OK, f'waiting for {", ".join(missing)}')
            return
        try:
            run_id = self.session.begin()
        except PlanError as error:
            self.set_state(DiagnosticStatus.ERROR, str(error))
            self.get_logger().error(f'cannot plan after {why}: {error}')
            return
        self.get_logger().info(
            f'{self.config.algorithm} run {run_id} starts after {why}: {self.session.start} -> '
            f'{self.session.goal}, shortest path {self.session.optimal_length} moves')
        self.set_state(DiagnosticStatus.OK, 'training')
        self.train_timer.reset()

    def on_train(self) -> None:
        if not self.session.training:
            self.train_timer.cancel()
            return
        wanted = self.node_config.min_episode_subscribers
        if self.episode_pub.get_subscription_count() < wanted:
            return
        paced = self.node_config.episode_period_s > 0
        chunk = self.session.train_for(self.node_config.chunk_seconds, 1 if paced else None)
        for result in chunk.results:
            self.episode_pub.publish(conversions.episode_status(
                self.get_name(), self.session.run_id, result, self.session.optimal_length,
                self.config.algorithm))
        if chunk.path_changed or chunk.finished:
            self.publish_plan()
        if chunk.results and chunk.results[-1].converged and self.state[1] == 'training':
            self.set_state(DiagnosticStatus.OK, 'converged')
        if chunk.finished:
            self.train_timer.cancel()
            self.finish()

    def publish_plan(self) -> None:
        path = self.session.trainer.greedy_path()
        msg = conversions.path_to_msg(path or [], self.map_info, self.frame_id,
                                      self.get_clock().now().to_msg())
        self.plan_pub.publish(msg)

    def finish(self) -> None:
        trainer = self.session.trainer
        path = trainer.greedy_path()
        length = 'no path to the goal' if path is None else f'{len(path) - 1} moves'
        self.set_state(DiagnosticStatus.OK, f'finished: {length}')
        self.get_logger().info(
            f'run {self.session.run_id} finished {trainer.episode} episodes: greedy path '
            f'{length} (optimum {self.session.optimal_length}), converged at episode '
            f'{trainer.convergence_episode}; path {path}')
        if self.node_config.exit_when_done:
            for publisher in (self.episode_pub, self.plan_pub):
                publisher.wait_for_all_acked(Duration(seconds=5.0))
            rclpy.try_shutdown(context=self.context)

    def set_state(self, level: bytes, message: str) -> None:
        self.state = (level, message)
        self.publish_state()

    def publish_state(self) -> None:
        trainer = self.session.trainer
        values = {'algorithm': self.config.algorithm, 'run_id': self.session.run_id,
                  'episode': trainer.episode if trainer else 0}
        self.diagnostics_pub.publish(conversions.state_array(
            self.get_name(), self.state[0], self.state[1], values,
            self.get_clock().now().to_msg()))

    def on_set_parameters(self, parameters):
        self.pending_config, problems = apply_changes(self.config, parameters)
        node_config, node_problems = apply_changes(self.node_config, parameters)
        self.pending_node_config = node_config
        return refusal(problems + node_problems)

    def after_set_parameters(self, parameters) -> None:
        restart = self.pending_config != self.config
        self.config, self.node_config = self.pending_config, self.pending_node_config
        self.session.config = self.config
        self.train_timer.timer_period_ns = int(self.node_config.episode_period_s * 1e9)
        if restart:  # a training setting changed: the run starts again with it
            self.restart('changed parameters')


def main(args=None):
    rclpy.init(args=args)
    try:
        node = Learner()
    except SettingsError as error:
        rclpy.logging.get_logger('learner').fatal(f'refusing to start: {error}')
        rclpy.try_shutdown()
        raise SystemExit(1)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
