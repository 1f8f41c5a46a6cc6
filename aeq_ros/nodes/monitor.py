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
The success-rate monitor: windowed and overall success rates of the learner's episodes.

Subscribes aeq/episode; publishes aeq/success_rate (the windowed rate, after every episode) and
its summary on diagnostics with each log line; optionally writes every episode to a CSV file.
With min_rate_subscribers, it holds the episodes until that many subscribers of the rates have
come (bringup --record waits so for its recorder), and then takes them in order.
"""

from aeq_ros.core.config import MonitorConfig
from aeq_ros.core.serving.success import RunTally, SuccessTracker
from aeq_ros.core.storage.episode_csv import csv_word, EpisodeCsv
from aeq_ros.messages.diagnostics import state_array
from aeq_ros.messages.episodes import episode_fields, EPISODE_KEYS
from aeq_ros.nodes.entry import main_of
from aeq_ros.parameters import SettingsNode
from aeq_ros.topics import EPISODES_KEPT, publish_while_up, SUCCESS_RATES
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from std_msgs.msg import Float32

CSV_COLUMNS = EPISODE_KEYS + ('windowed_success_rate', 'overall_success_rate')
RATE_ACK_WAIT_S = 15.0  # how long an ending monitor waits for its last rate's readers
HOLD_CHECK_S = 0.05  # how often a holding monitor looks for its rates' subscribers


class Monitor(SettingsNode, Node):
    """Follow the learner's episodes and report how often they reach the goal."""

    def __init__(self, **kwargs):
        super().__init__('monitor', **kwargs)
        self.declare_all_settings(config=MonitorConfig)
        self.tracker = SuccessTracker(self.config.window)
        self.exit_code = 0
        self.csv = None  # the open EpisodeCsv, if any
        self.foreign = set()  # run ids of other suites' learners, ignored
        self.rate_pub = self.create_publisher(Float32, 'aeq/success_rate', SUCCESS_RATES)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.open_csv()
        self.held = None  # episodes taken before the rates' subscribers came (None: not holding)
        if self.config.min_rate_subscribers:
            self.held = []
            self.hold_timer = self.create_timer(HOLD_CHECK_S, self.release_held)
        self.create_subscription(DiagnosticStatus, 'aeq/episode', self.on_episode, EPISODES_KEPT)

    def on_episode(self, msg: DiagnosticStatus) -> None:
        if self.held is not None:
            self.held.append(msg)
        else:
            self.take_episode(msg)

    def release_held(self) -> None:
        """Once the rates have their subscribers, take the episodes held until then."""
        if self.rate_pub.get_subscription_count() >= self.config.min_rate_subscribers:
            self.hold_timer.cancel()
            held, self.held = self.held, None
            for msg in held:
                self.take_episode(msg)

    def take_episode(self, msg: DiagnosticStatus) -> None:
        try:
            fields = episode_fields(msg)
        except ValueError as error:
            self.get_logger().warn(f'ignoring a malformed aeq/episode message: {error}')
            return
        tag = self.config.run_tag
        if tag and not str(fields['run_id']).startswith(f'{tag}-'):
            if fields['run_id'] not in self.foreign:  # said once a run, and never counted
                self.foreign.add(fields['run_id'])
                run_id = csv_word(fields['run_id'])
                self.get_logger().warn(f'ignoring the episodes of run {run_id}: not a run of '
                                       f'this suite (run_tag {tag})')
            return
        update = self.tracker.record(fields['run_id'], fields['episode'], fields['success'],
                                     fields['path_length'], fields['optimal_length'],
                                     fields['converged'], fields['first_episode'],
                                     fields['episodes'])
        if update.run_change():
            self.get_logger().info(update.run_change())
        for anomaly in update.anomalies():
            self.get_logger().warn(anomaly)
        tally = update.tally
        self.write_row([csv_word(fields[key]) for key in EPISODE_KEYS]
                       + [f'{tally.windowed_rate:.6g}', f'{tally.overall_rate:.6g}'])
        if tally.episodes % self.config.log_every == 0:
            self.report(tally)
        # Last, so that whoever has the rate knows that the row and the log line are written.
        publish_while_up(self, self.rate_pub, Float32(data=float(tally.windowed_rate)))
        if self.config.exit_when_done and tally.complete:
            self.end_run()

    def end_run(self) -> None:
        """Say whether every episode of the run arrived (exit code 1 if not), then end."""
        tally = self.tracker.current
        if tally is not None and tally.lost:
            self.exit_code = 1
            rclpy.logging.get_logger(self.get_logger().name).error(
                f'run {tally.run_id}: {tally.lost} of its {tally.budget - tally.first_episode} '
                'episodes never arrived')
        if self.context.ok():  # its last rate must reach its readers (bringup's bag) first
            # A bound for a reader that never acknowledges; a loaded machine needs seconds.
            self.rate_pub.wait_for_all_acked(Duration(seconds=RATE_ACK_WAIT_S))
        rclpy.try_shutdown(context=self.context)

    def report(self, tally: RunTally) -> None:
        """Log the run's rates and path, and publish the same on diagnostics."""
        line = tally.progress()
        self.get_logger().info(line)
        publish_while_up(self, self.diagnostics_pub, state_array(
            self.get_name(), DiagnosticStatus.OK, line, tally.values(),
            self.get_clock().now().to_msg()))

    def log_summary(self) -> None:
        """Log how the latest run ended up (on a logger of its own: Ctrl-C has closed rosout)."""
        rclpy.logging.get_logger(f'{self.get_logger().name}.summary').info(
            self.tracker.summary())

    def open_csv(self) -> None:
        """Open csv_path: a new file, or one this monitor wrote before (appended to)."""
        self.close_csv()
        if self.config.csv_path:
            try:
                self.csv = EpisodeCsv(self.config.csv_path, CSV_COLUMNS)
            except (OSError, ValueError) as error:
                self.csv_failed(error)

    def write_row(self, row) -> None:
        """Write one CSV row; on failure report it and go on without CSV."""
        if self.csv is not None:
            try:
                self.csv.write(row)
            except OSError as error:
                self.csv_failed(error)

    def csv_failed(self, error: OSError) -> None:
        message = (f'cannot write {self.config.csv_path!r}, going on without CSV: '
                   f'{getattr(error, "strerror", None) or error}')
        self.get_logger().error(message)
        publish_while_up(self, self.diagnostics_pub, state_array(
            self.get_name(), DiagnosticStatus.ERROR, message, {},
            self.get_clock().now().to_msg()))
        self.close_csv()

    def close_csv(self) -> None:
        if self.csv is not None:
            self.csv.close()
            self.csv = None

    def settings_changed(self, previous) -> None:
        self.tracker.set_window(self.config.window)  # csv_path is set at start-up only

    def destroy_node(self) -> None:
        """Log the summary and close the CSV file, then destroy the node."""
        self.log_summary()
        tally = self.tracker.current
        if tally is not None and tally.interrupted():  # stopped (Ctrl-C) before the run's end
            rclpy.logging.get_logger(f'{self.get_logger().name}.summary').warn(
                tally.interrupted())
        self.close_csv()
        super().destroy_node()


main = main_of(Monitor)

if __name__ == '__main__':
    main()
