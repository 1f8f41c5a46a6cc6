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
A learner's ``aeq/episode``: every episode published, and publishing never waits on a reader.

The writer keeps the last 100,000 episodes for its reliable readers; training never waits for
their acknowledgements, so a subscriber that takes nothing (a stopped ``ros2 topic echo``, a
full KEEP_ALL reader) cannot stall the learner or its get_plan answers: a reader more than
100,000 episodes behind loses the oldest, and the monitor says how many never arrived. A
scripted learner (exit_when_done), whose writer must outlive the last repair a reader asks for,
waits at the end (at most ACK_WAIT_S, and a second for every ACK_RATE episodes published) for
every episode to be acknowledged, or says that some were not.
"""

from aeq_ros.messages.episodes import episode_status
from aeq_ros.topics import EPISODES, EPISODES_PER_CHUNK, publish_while_up
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.duration import Duration

ACK_WAIT_S = 30.0  # how long a scripted learner waits at the end for its episodes to arrive,
ACK_RATE = 100.0  # and a second more for every this many episodes published (a busy monitor)


class EpisodeFlow:
    """Publish a run's episodes on ``aeq/episode``, at the pace of training alone."""

    def __init__(self, node):
        self.node = node
        self.publisher = node.create_publisher(DiagnosticStatus, 'aeq/episode', EPISODES)
        self.first_episode = 0  # of the run, after a resume from a checkpoint
        self.published = 0

    def room(self, train_timer, episode_period_s: float, subscribers: int) -> int:
        """Return how many episodes may be trained now (0: fewer subscribers than awaited)."""
        train_timer.timer_period_ns = int(episode_period_s * 1e9)
        if self.publisher.get_subscription_count() < subscribers:
            return 0
        return EPISODES_PER_CHUNK

    def publish(self, session, results, algorithm: str, finished: bool) -> bool:
        """Publish one message per result; False when the node is shutting down."""
        trainer = session.trainer
        # The run's budget; a run that ends early (certain, or out of time) says so in its last.
        budget = trainer.episode if finished else trainer.config.episodes
        self.published += len(results)
        for result in results:
            if not publish_while_up(self.node, self.publisher, episode_status(
                    self.node.get_name(), session.run_id, result, session.optimal_length,
                    algorithm, self.first_episode, budget)):
                return False
        return True

    def all_arrived(self) -> bool:
        """Wait (see the module) for every episode to be acknowledged; say it if not."""
        bound = ACK_WAIT_S + self.published / ACK_RATE
        if self.publisher.wait_for_all_acked(Duration(seconds=bound)):
            return True
        self.node.get_logger().error(f'the last episodes were not acknowledged by every '
                                     f'subscriber of aeq/episode in {bound:g} s')
        return False
