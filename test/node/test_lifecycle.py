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

"""The lifecycle base of the planner in-process: every failing transition says why."""

from lifecycle_msgs.msg import State, Transition
import pytest
from rclpy.lifecycle import TransitionCallbackReturn

pytest.importorskip('bond.msg', reason='bond is not built: `make interfaces` builds it')

from aeq_ros.nodes.lifecycle import AnsweringLifecycleNode  # noqa: E402, I100
from planner_client import Manager  # noqa: E402


class Failing(AnsweringLifecycleNode):
    """A lifecycle node whose configure raises, as a planner given a broken setting would."""

    def __init__(self, **kwargs):
        super().__init__('failing', **kwargs)

    def on_configure(self, state) -> TransitionCallbackReturn:
        raise ValueError('pose_topic is not a valid topic name')


def test_an_exception_in_a_transition_is_logged_with_its_reason_and_the_node_goes_on(graph):
    node = graph.add(Failing)
    manager = Manager(graph.client(), 'failing')
    assert manager.transition(Transition.TRANSITION_CONFIGURE) is False
    log = graph.output()
    assert "on_configure failed from 'unconfigured': ValueError: pose_topic is not" in log
    assert manager.state() == State.PRIMARY_STATE_UNCONFIGURED  # ERROR, then on_error
    assert manager.transition(Transition.TRANSITION_ACTIVATE) is False  # answered
    assert "unable to start transition id 3 from the current state 'unconfigured'" in \
        graph.output()
    assert node.context.ok()
