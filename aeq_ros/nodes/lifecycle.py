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
A LifecycleNode that answers every ChangeState and says why a transition failed, as rclcpp's.

rclpy 7.1's LifecycleNode asks rcl for the transition before it checks that the current state
has it: an invalid one (``activate`` while unconfigured, what ``ros2 lifecycle set NODE
activate`` sends) raises RCLError out of the ChangeState callback, the request is never
answered and the executor raises it again at its next turn, ending the node. rclcpp answers it
with success false and logs "Unable to start transition"; this does the same, at the service's
depth (before rcl is asked). rclpy also turns an exception in a transition callback into ERROR
without a word (its TODO); here each one is logged with its type and reason first.
"""

import traceback

from lifecycle_msgs.srv import ChangeState
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn


class AnsweringLifecycleNode(LifecycleNode):
    """rclpy's LifecycleNode, every ChangeState answered and every failure said."""

    def __init__(self, node_name: str, **kwargs):
        super().__init__(node_name, **kwargs)
        # rclpy registers the bound on_* methods by the state they run in; each is wrapped.
        self._callbacks = {state: self._logged(callback)
                           for state, callback in self._callbacks.items()}
        service = self._service_change_state
        self._rclpy_change_state, service.callback = service.callback, self._on_change_state

    def _logged(self, callback):
        def run(state) -> TransitionCallbackReturn:
            try:
                return callback(state)
            except Exception as error:  # noqa: B902 (rclpy's answer is ERROR; say why first)
                self.get_logger().error(
                    f'{callback.__name__} failed from {state.label!r}: '
                    f'{type(error).__name__}: {error}\n{traceback.format_exc().rstrip()}')
                return TransitionCallbackReturn.ERROR
        return run

    def transition_problem(self, request: ChangeState.Request) -> str:
        """Say why the current state has no such transition ('' when it has)."""
        machine = self._state_machine
        transition_id, label = request.transition.id, request.transition.label
        if label:
            try:
                transition_id = machine.get_transition_by_label(label)
            except _rclpy.RCLError:
                transition_id = None
        available = {item[0]: item[1] for item in machine.available_transitions}
        if transition_id in available:
            return ''
        state = machine.current_state[1]
        named = repr(label) if label else f'id {request.transition.id}'
        return (f'unable to start transition {named} from the current state {state!r}: '
                f"it has {', '.join(sorted(available.values())) or 'none'}")

    def _on_change_state(self, request: ChangeState.Request,
                         response: ChangeState.Response) -> ChangeState.Response:
        problem = self.transition_problem(request)
        if problem:
            self.get_logger().warn(problem)
            response.success = False
            return response
        return self._rclpy_change_state(request, response)
