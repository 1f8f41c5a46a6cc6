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
"""

import contextlib
import csv
import os
import re

from aeq_ros.core.config import MonitorConfig
from aeq_ros.core.files import open_regular
from aeq_ros.core.success import RunTally, SuccessTracker
from aeq_ros.messages.diagnostics import state_array
from aeq_ros.messages.episodes import episode_fields, EPISODE_KEYS
from aeq_ros.nodes.entry import main_of
from aeq_ros.parameters import apply_changes, declare_settings, refusal
from aeq_ros.topics import EPISODES_KEPT, publish_while_up, SUCCESS_RATES
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from std_msgs.msg import Float32

CSV_COLUMNS = EPISODE_KEYS + ('windowed_success_rate', 'overall_success_rate')


# Characters that could end a line or hide one (a run_id "\n$(command)\n" must not give the
# command a line of its own in a file that something reads as a script): written as \xNN.
_LINE_BREAKING = re.compile('[\x00-\x1f\x7f\x85\u2028\u2029\\\\]')


def _csv_word(value) -> str:
    text = '' if value is None else str(value).lower() if isinstance(value, bool) else str(value)
    return _LINE_BREAKING.sub(lambda found: f'\\x{ord(found.group()):02x}'
                              if ord(found.group()) < 256 else f'\\u{ord(found.group()):04x}',
                              text)


class Monitor(Node):
    """Follow the learner's episodes and report how often they reach the goal."""

    def __init__(self, **kwargs):
        super().__init__('monitor', **kwargs)
        self.config = declare_settings(self, MonitorConfig)
        self.tracker = SuccessTracker(self.config.window)
        self.pending_config, self.exit_code = self.config, 0
        self.csv_file = self.csv_writer = None
        self.foreign = set()  # run ids of other suites' learners, ignored
        self.rate_pub = self.create_publisher(Float32, 'aeq/success_rate', SUCCESS_RATES)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.open_csv()
        self.create_subscription(DiagnosticStatus, 'aeq/episode', self.on_episode, EPISODES_KEPT)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.add_post_set_parameters_callback(self.after_set_parameters)

    def on_episode(self, msg: DiagnosticStatus) -> None:
        try:
            fields = episode_fields(msg)
        except ValueError as error:
            self.get_logger().warn(f'ignoring a malformed aeq/episode message: {error}')
            return
        tag = self.config.run_tag
        if tag and not str(fields['run_id']).startswith(f'{tag}-'):
            if fields['run_id'] not in self.foreign:  # said once a run, and never counted
                self.foreign.add(fields['run_id'])
                run_id = _csv_word(fields['run_id'])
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
        self.write_row([_csv_word(fields[key]) for key in EPISODE_KEYS]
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
        if tally is not None and (not tally.complete or tally.lost):
            self.exit_code = 1
            when = 'never arrived' if tally.complete else 'had not arrived when it was stopped'
            rclpy.logging.get_logger(self.get_logger().name).error(
                f'run {tally.run_id}: {tally.lost} of its {tally.budget - tally.first_episode} '
                f'episodes {when}')
        if self.context.ok():  # its last rate must reach its readers (bringup's bag) first
            self.rate_pub.wait_for_all_acked(Duration(seconds=2.0))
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
        path = self.config.csv_path
        if path:
            try:
                created = True
                try:
                    handle = open_regular(path, os.O_RDWR | os.O_CREAT | os.O_EXCL)
                except FileExistsError:
                    handle, created = open_regular(path, os.O_RDWR | os.O_APPEND), False
                self.csv_file = os.fdopen(handle, 'r+', newline='', encoding='utf-8',
                                          errors='replace')
                first_line = '' if created else self.csv_file.readline(4096)
            except (OSError, ValueError) as error:
                return self.csv_failed(error)
            if not created and first_line.rstrip('\r\n') != ','.join(CSV_COLUMNS):
                return self.csv_failed(OSError(f'{path} is not a CSV file of this monitor (its '
                                               'first line is not its header); it is left as '
                                               'it is'))
            self.csv_writer = csv.writer(self.csv_file)
            if created:
                self.write_row(CSV_COLUMNS)

    def write_row(self, row) -> None:
        """Write one CSV row and flush it; on failure report it and go on without CSV."""
        if self.csv_writer is not None:
            try:
                self.csv_writer.writerow(row)
                self.csv_file.flush()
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
        with contextlib.suppress(OSError, AttributeError):
            self.csv_file.close()
        self.csv_file = self.csv_writer = None

    def on_set_parameters(self, parameters):
        self.pending_config, problems = apply_changes(self.config, parameters)
        return refusal(problems)

    def after_set_parameters(self, parameters) -> None:
        previous, self.config = self.config, self.pending_config
        self.tracker.set_window(self.config.window)
        if self.config.csv_path != previous.csv_path:
            self.open_csv()

    def destroy_node(self) -> None:
        """Log the summary and close the CSV file, then destroy the node."""
        self.log_summary()
        if self.config.exit_when_done and self.exit_code == 0 and \
                getattr(self.tracker.current, 'budget', None) is not None:
            self.end_run()  # stopped before the run's last episode came
        self.close_csv()
        super().destroy_node()


main = main_of(Monitor)

if __name__ == '__main__':
    main()
