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
The learner's planner service: nav_msgs/GetPlan on ``get_plan``, as nav2's planners answer.

A request names a start and a goal (PoseStamped in the map frame; an empty start frame means
the current start). The learner trains on them, and the answer is the plan it publishes on
``plan`` when that run ends: the same message. Requests are answered in order; one that comes
while another trains waits for it, and any more while two are queued are answered at once
with an empty plan and the reason in the log, so that waiting requests never hold every thread;
the service keeps every request that arrives (KEEP_ALL), so that a burst loses none. A learner
with ``exit_when_done`` (bringup's) runs one scripted run and ends with it: it answers every
request at once with an empty plan and the reason, and a request never ends that run.

rclpy sends a service's response when its callback returns (an ``async`` callback that awaits
a future stalls Jazzy's executor), so each request waits in its own thread of the learner's
multi-threaded executor, in a reentrant callback group. Everything that touches the learner
runs in the node's default group through a guard condition, one callback at a time as before.

That response goes out after the callback has returned, so a stopping learner releases the
requests it holds and waits until their responses are sent before it destroys the service: sent
to a destroyed service, a response is an InvalidHandle in a task that the stopped executor never
reads ("The following exception was never retrieved" at exit) and the client never gets it.
"""

from collections import deque
import threading
from typing import Callable, Optional

from aeq_ros.messages.geometry import pose_input
from nav_msgs.msg import Path
from nav_msgs.srv import GetPlan
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

MAX_REQUESTS = 2  # one training, one waiting
EVERY_REQUEST = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                           reliability=ReliabilityPolicy.RELIABLE)
# Threads of the learner's executor: the default group's one, and one per request.
EXECUTOR_THREADS = MAX_REQUESTS + 2
CLOSE_WAIT_S = 5.0  # for the released requests' responses; each goes out as soon as it wakes


class PendingRequest:
    """A request and, once its run ended, its plan."""

    def __init__(self, request: GetPlan.Request):
        self.request = request
        self.start = pose_input(request.start) if request.start.header.frame_id \
            else None
        self.goal = pose_input(request.goal)
        self.started = False
        self.plan: Optional[Path] = None
        self.answered = threading.Event()


class PlanService:
    """
    Queue GetPlan requests on a node and answer each with the plan its run ends with.

    ``restart(why)`` starts a run on the request that trains (in the node's default group);
    ``scripted()`` says whether the node runs one scripted run (then every request is refused).
    """

    def __init__(self, node, restart: Callable[[str], None], scripted: Callable[[], bool]):
        self.node, self.restart, self.scripted = node, restart, scripted
        self.requests = deque()
        self.lock = threading.Lock()
        self.unsent = 0  # requests taken whose response has not gone out yet
        self.all_sent = threading.Condition(self.lock)
        self.wake = node.create_guard_condition(self.begin_next)
        self.service = node.create_service(GetPlan, 'get_plan', self.on_request,
                                           qos_profile=EVERY_REQUEST,
                                           callback_group=ReentrantCallbackGroup())
        self.send_response = self.service.send_response
        self.service.send_response = self.sent_response  # the executor sends through it

    def on_request(self, request: GetPlan.Request, response: GetPlan.Response):
        with self.lock:
            self.unsent += 1
        try:
            return self.answer_request(request, response)
        except BaseException:  # no response goes out
            self.sent_response(None, None)
            raise

    def sent_response(self, response: Optional[GetPlan.Response], header) -> None:
        try:
            if response is not None:
                self.send_response(response, header)
        finally:
            with self.lock:
                self.unsent -= 1
                self.all_sent.notify_all()

    def answer_request(self, request: GetPlan.Request, response: GetPlan.Response):
        if self.scripted():
            return self.refuse(response, 'this learner runs one scripted run (exit_when_done) '
                               'and ends with it; start one without exit_when_done to plan on '
                               'request')
        pending = PendingRequest(request)
        with self.lock:
            full = len(self.requests) >= MAX_REQUESTS
            if not full:
                self.requests.append(pending)
        if full:
            return self.refuse(response, f'{MAX_REQUESTS} requests are already training or '
                               'waiting')
        self.wake.trigger()
        while not pending.answered.wait(0.5):
            if not self.node.context.ok():  # shutting down
                return response
        response.plan = pending.plan
        return response

    def refuse(self, response: GetPlan.Response, why: str) -> GetPlan.Response:
        """Log why a request is not trained on, and answer it with the empty plan at once."""
        self.node.get_logger().error(f'get_plan refused: {why}; an empty plan is the answer')
        return response

    def begin_next(self) -> None:
        """Train on the first request, unless it already trains (the default group)."""
        with self.lock:
            if not self.requests or self.requests[0].started:
                return
            pending = self.requests[0]
            pending.started = True
        self.restart('a get_plan request')  # the session checks its frames

    def endpoints(self):
        """Return the (start, goal) of the request that trains, or (None, None)."""
        with self.lock:
            if not self.requests or not self.requests[0].started:
                return None, None
            return self.requests[0].start, self.requests[0].goal

    @property
    def busy(self) -> bool:
        """Whether a request trains now."""
        with self.lock:
            return bool(self.requests) and self.requests[0].started

    def answer(self, plan: Path) -> None:
        """Answer the request that trains with ``plan`` (empty: none) and begin the next."""
        with self.lock:
            if not self.requests or not self.requests[0].started:
                return
            pending = self.requests.popleft()
            more = bool(self.requests)
        pending.plan = plan
        pending.answered.set()
        if more:
            self.wake.trigger()

    def close(self) -> None:
        """Release every waiting request with an empty plan, and wait until it is sent."""
        with self.lock:
            waiting, self.requests = list(self.requests), deque()
        for pending in waiting:
            pending.plan = Path()
            pending.answered.set()
        with self.lock:
            if not self.all_sent.wait_for(lambda: self.unsent <= 0, CLOSE_WAIT_S):
                self.node.get_logger().warn(
                    f'get_plan: {self.unsent} responses not sent in {CLOSE_WAIT_S:g} s; '
                    'destroying the service without them')
