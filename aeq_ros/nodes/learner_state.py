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
The learner's state on ``diagnostics`` (every second and on each change) and its progress lines.

The state is one of: waiting for (map, start, goal), training, converged, finished (with the
path), or an ERROR with the reason; its values name the algorithm, the run and the episode.
"""

from aeq_ros.core.serving.decisions import progress_line
from aeq_ros.messages.diagnostics import state_array
from aeq_ros.topics import publish_while_up
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

OK, ERROR = DiagnosticStatus.OK, DiagnosticStatus.ERROR


class LearnerState:
    """Say what a learner is doing: on diagnostics, and in the log during long runs."""

    def __init__(self, node, session):
        self.node, self.session = node, session
        self.publisher = node.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.level, self.message = OK, ''
        self.progress_at = None
        node.create_timer(1.0, self.publish)

    def say(self, message: str, level: bytes = OK) -> None:
        """Change the state and publish it."""
        self.level, self.message = level, message
        self.publish()

    def refuse(self, message: str) -> None:
        """Log an error and make it the state."""
        self.node.get_logger().error(message)
        self.say(message, ERROR)

    def publish(self) -> None:
        node, session = self.node, self.session
        trainer = session.trainer
        publish_while_up(node, self.publisher, state_array(
            node.get_name(), self.level, self.message,
            {'algorithm': session.config.algorithm, 'run_id': session.run_id,
             'episode': trainer.episode if trainer else 0}, node.get_clock().now().to_msg()))

    def training_began(self) -> None:
        """Start the clock of the progress lines."""
        self.progress_at = self.node.get_clock().now()
        self.say('training')

    def log_progress(self, period_s: float) -> None:
        """Log the run's progress when ``period_s`` has passed since the last line."""
        now = self.node.get_clock().now()
        if (now - self.progress_at).nanoseconds >= period_s * 1e9:
            self.progress_at = now
            self.node.get_logger().info(progress_line(self.session))
