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
Everything a learner publishes, and how often: ``plan``, its state, its episodes, its views.

The plan of a run that trains goes out when its greedy path changes, at most every
``plan_period_s`` (a long path is a message of thousands of poses), except in a paced run
(``episode_period_s``), which is there to be watched; the last plan of a run always goes out.
The state is on ``diagnostics`` (:mod:`learner_state`), the episodes on ``aeq/episode`` at the
pace their subscribers acknowledge (:mod:`episode_flow`), the views for RViz
(:mod:`learned_views`).
"""

from typing import List, Optional

from aeq_ros.core.maps.grid import Cell
from aeq_ros.core.serving.decisions import Ending
from aeq_ros.core.serving.session import Chunk, PlanningSession
from aeq_ros.messages.geometry import path_to_msg
from aeq_ros.nodes.episode_flow import EpisodeFlow
from aeq_ros.nodes.learned_views import LearnedViews
from aeq_ros.nodes.learner_state import LearnerState
from aeq_ros.topics import LATCHED, publish_while_up
from nav_msgs.msg import Path
from rclpy.duration import Duration

PLAN_ACK_WAIT_S = 0.5  # a scripted learner's wait for the latched plan's readers at its end


class LearnerOutputs:
    """The publishers of a learner's session, and their pacing."""

    def __init__(self, node, session: PlanningSession):
        self.node, self.session = node, session
        self.plan_pub = node.create_publisher(Path, 'plan', LATCHED)
        self.state = LearnerState(node, session)
        self.episodes = EpisodeFlow(node)
        self.views = LearnedViews(node)
        self.last_plan: Optional[Path] = None
        self.last_plan_at = None
        self.plan_pending = self.converged_said = False

    def plan_msg(self, cells: Optional[List[Cell]]) -> Path:
        """Build the plan of ``cells`` (None or []: empty) in the session's frame."""
        return path_to_msg(cells or [], self.session.geometry, self.session.frame_id,
                           self.node.get_clock().now().to_msg())

    def publish_plan(self, cells: Optional[List[Cell]]) -> None:
        """Publish the plan of ``cells``, which becomes ``last_plan``."""
        self.last_plan, self.plan_pending = self.plan_msg(cells), False
        self.last_plan_at = self.node.get_clock().now()
        publish_while_up(self.node, self.plan_pub, self.last_plan)

    def training_began(self, first_episode: int) -> None:
        """Begin a run's training at ``first_episode`` (after a resume: the checkpoint's)."""
        self.episodes.first_episode = first_episode
        self.converged_said = False
        self.state.training_began()

    def room(self, train_timer) -> int:
        """How many episodes may be trained now (0: wait for the episodes' subscribers)."""
        node_config = self.session.node_config
        return self.episodes.room(train_timer, node_config.episode_period_s,
                                  node_config.min_episode_subscribers)

    def after_chunk(self, chunk: Chunk) -> bool:
        """Publish what a chunk of training did; False when the node is shutting down."""
        session, node_config = self.session, self.session.node_config
        if not self.episodes.publish(session, chunk.results, session.config.algorithm,
                                     chunk.finished):
            return False
        if chunk.checkpoint_error:
            self.state.refuse(chunk.checkpoint_error)
        path = session.trainer.final_path()
        self.state.log_progress(node_config.progress_period_s)
        paced = node_config.episode_period_s > 0
        if paced and not chunk.finished:  # a run to watch
            self.views.publish(session, node_config.visual_period_s)
        self.plan_pending |= chunk.path_changed and path is not None
        if chunk.finished or (self.plan_pending and (paced or self._plan_period_over())):
            self.publish_plan(path)  # an empty plan only when the run ends without a path
        if chunk.results and chunk.results[-1].converged and not self.converged_said:
            self.converged_said = True
            self.state.say('converged')
        return True

    def _plan_period_over(self) -> bool:
        if self.last_plan_at is None:
            return True
        waited = (self.node.get_clock().now() - self.last_plan_at).nanoseconds
        return waited >= self.session.node_config.plan_period_s * 1e9

    def ended(self, ending: Ending) -> None:
        """Say on diagnostics how the run ended; the node logs its summary."""
        if ending.problem:
            self.state.refuse(ending.problem)
        else:
            self.state.say('finished: ' + ending.summary.split('\n')[0])

    def publish_views(self) -> None:
        """Send the run's views now, or to the first subscriber (after the plan's answer)."""
        self.views.publish(self.session, 0.0, force=True)

    def settle(self, code: int) -> int:
        """
        Wait for the episodes and the plan to reach their readers; return the exit code.

        Every episode must reach the monitor (``code`` becomes 1 if one did not); the latched
        plan's readers (RViz) may ack only at Fast DDS's next heartbeat, seconds away, so that
        wait is short.
        """
        if not self.episodes.all_arrived():
            code = code or 1
        self.plan_pub.wait_for_all_acked(Duration(seconds=PLAN_ACK_WAIT_S))
        return code
