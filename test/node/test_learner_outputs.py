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

"""The learner's outputs (nodes/learner_outputs.py) on a node of this process: plan pacing."""

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig
from aeq_ros.core.serving.decisions import decide_run
from aeq_ros.core.serving.session import Chunk, MapInput, PlanningSession
from aeq_ros.messages.geometry import geometry_of, pose_input
from aeq_ros.messages.maps import occupancy_values_bottom_up
from aeq_ros.nodes.learner_outputs import LearnerOutputs
from feeder import map_msg, pose_at, SCENE1
import pytest
from rclpy.node import Node


def plans_sent(graph, chunks, **node_settings):
    """Return how many plans go out for ``chunks`` (path_changed, finished) of a trained run."""
    session = PlanningSession(LearnerConfig(seed=1), LearnerNodeConfig(**node_settings))
    node = graph.add(Node, node_name='outputs_test')
    client = graph.client()
    msg = map_msg(SCENE1, client)
    start, goal = (pose_input(pose_at(cell, client, SCENE1.rows))
                   for cell in (SCENE1.start, SCENE1.goal))
    map_input = MapInput(occupancy_values_bottom_up(msg),
                         geometry_of(msg.info), 'map')
    decide_run(session, map_input, start, goal, 'a test', answering=False)
    session.trainer.train()  # a greedy path to publish
    outputs = LearnerOutputs(node, session)
    outputs.training_began(0)
    sent, last = 0, None
    for changed, finished in chunks:
        outputs.after_chunk(Chunk([], changed, finished))
        sent += outputs.last_plan is not last
        last = outputs.last_plan
    return sent


CHANGES = [(True, False)] * 5 + [(False, True)]


@pytest.mark.parametrize('settings, sent', [
    ({'plan_period_s': 3600.0}, 2),  # the first change, then the end
    ({'plan_period_s': 0.0}, 6),  # every change, and the end
    ({'plan_period_s': 3600.0, 'episode_period_s': 0.01}, 6),  # a paced run: every change
])
def test_a_changed_path_goes_out_at_most_every_plan_period_and_always_at_the_end(
        graph, settings, sent):
    assert plans_sent(graph, CHANGES, **settings) == sent


def test_an_unchanged_path_is_not_sent_again(graph):
    assert plans_sent(graph, [(False, False)] * 3, plan_period_s=0.0) == 0
