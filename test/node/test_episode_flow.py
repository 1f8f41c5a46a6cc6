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

"""A learner's aeq/episode (nodes/episode_flow.py): publishing never waits on a reader."""

from conftest import SCENE1
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from feeder import finished_runs, RELIABLE
from geometry_msgs.msg import PoseStamped
from nav_msgs.srv import GetPlan
import pytest
import rclpy
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# What a careful subscriber asks for: every episode, reliably, none dropped by its own history.
KEEP_ALL = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture
def never_reads():
    """Yield a live subscriber of aeq/episode in a context nobody spins: it takes nothing."""
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('never_reads', context=context)
    node.create_subscription(DiagnosticStatus, 'aeq/episode', lambda message: None, KEEP_ALL)
    yield node
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def test_a_subscriber_that_never_reads_does_not_stall_training(start_node, client, never_reads):
    watcher = client()
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    # It waits for the one subscriber, so that the one that never reads is there from the start.
    start_node('learner', {'episodes': 30_000, 'seed': 1, 'min_episode_subscribers': 1})
    start_node('gridmap')
    watcher.wait_for(lambda: finished_runs(watcher), what='the end of 30,000 episodes')
    # and the node still answers: a stalled publisher held the executor, get_plan went unheard
    service = watcher.node.create_client(GetPlan, 'get_plan')
    watcher.wait_for(service.service_is_ready, what='the get_plan service')
    goal = PoseStamped()
    goal.header.frame_id = 'map'
    goal.pose.position.x = SCENE1.goal[1] + 0.5  # scene1's goal cell, 1 m cells
    goal.pose.position.y = SCENE1.rows - 1 - SCENE1.goal[0] + 0.5
    goal.pose.orientation.w = 1.0
    answer = service.call_async(GetPlan.Request(goal=goal))
    watcher.wait_for(answer.done, what='a plan while a subscriber reads nothing')
    assert answer.result().plan.poses, 'an empty plan to the goal the learner trained for'
