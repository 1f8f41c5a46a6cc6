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
What the learner has learned, for RViz: ``aeq/value`` and ``aeq/policy``, both latched.

``aeq/value`` is an OccupancyGrid over the planning grid, in the map's frame: each learned
cell's greedy value max_a Q scaled to 0..100, -1 where the agent never learned (RViz's Map
display with the "costmap" colour scheme). ``aeq/policy`` is a MarkerArray with one LINE_LIST:
an arrow for the greedy action of every learned cell (thinned past 10,000 cells). Both go out
once a run ends, after its plan (and get_plan answer), and in a paced run (episode_period_s)
at most every ``visual_period_s`` while it trains; only while someone subscribes to either,
since on a large map they cost more than the training (a later subscriber gets the last run's
within PENDING_CHECK_S). ``aeq/costmap`` goes with them when the run plans on inflation costs:
the planning grid's costs as nav2's costmap publishes them (``aeq_ros.messages.views``).
"""

from aeq_ros.messages.geometry import info_of
from aeq_ros.messages.policy_arrows import policy_markers
from aeq_ros.messages.views import costmap_grid, value_grid
from aeq_ros.topics import LATCHED, publish_while_up
from nav_msgs.msg import OccupancyGrid
from visualization_msgs.msg import MarkerArray


PENDING_CHECK_S = 1.0


class LearnedViews:
    """Publish the value and policy views of a learner's current run."""

    def __init__(self, node):
        self.node = node
        self.value_pub = node.create_publisher(OccupancyGrid, 'aeq/value', LATCHED)
        self.policy_pub = node.create_publisher(MarkerArray, 'aeq/policy', LATCHED)
        self.costmap_pub = node.create_publisher(OccupancyGrid, 'aeq/costmap', LATCHED)
        self.sent_at = None
        self.pending = None  # a session whose views wait for a subscriber
        node.create_timer(PENDING_CHECK_S, self.send_pending)

    def subscribed(self) -> bool:
        """Whether anyone reads either view (they cost time on a large map)."""
        return self.value_pub.get_subscription_count() + \
            self.policy_pub.get_subscription_count() + \
            self.costmap_pub.get_subscription_count() > 0

    def send_pending(self) -> None:
        """Send the views that waited for a subscriber, once one is there."""
        if self.pending is not None and self.subscribed():
            session, self.pending = self.pending, None
            self.publish(session, 0.0, force=True)

    def publish(self, session, period_s: float, force: bool = False) -> None:
        """Send both views of the session's run when ``period_s`` has passed (or ``force``)."""
        trainer = session.trainer
        if trainer is None or session.geometry is None:
            return
        if not self.subscribed():  # made when someone asks (send_pending), if ever
            self.pending = session if force else self.pending
            return
        self.pending = None
        now = self.node.get_clock().now()
        if not force and self.sent_at is not None and \
                (now - self.sent_at).nanoseconds < period_s * 1e9:
            return
        self.sent_at = now
        stamp = now.to_msg()
        info = info_of(session.geometry, stamp)
        learned = trainer.learned_cells()
        values = trainer.value_table()
        if publish_while_up(self.node, self.value_pub, value_grid(
                values, learned, info, session.frame_id, stamp)):
            publish_while_up(self.node, self.policy_pub, policy_markers(
                values, learned, info, session.frame_id, stamp))
        costs = trainer.grid.costs
        if costs is not None and trainer.travel.shape[0] > 1:  # planned on costs: show them
            publish_while_up(self.node, self.costmap_pub, costmap_grid(
                costs, trainer.grid.blocked, info, session.frame_id, stamp))
