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


"""The learner's get_plan service (nav_msgs/GetPlan) over real DDS, the nodes in-process."""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.messages.geometry import geometry_of, path_cells
from aeq_ros.messages.maps import grid_to_occupancy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from feeder import EVERY, LATCHED, RELIABLE
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from nav_msgs.srv import GetPlan
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

SCENE1 = load_scene('scene1')
# A client that keeps every answer of a burst (the default keeps the last 10).
EVERY_ANSWER = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                          reliability=ReliabilityPolicy.RELIABLE)


def pose(cell, frame='map'):
    """Return a PoseStamped at a cell centre of scene1 (1 m cells from the origin)."""
    msg = PoseStamped()
    msg.header.frame_id = frame
    msg.pose.position.x = cell[1] + 0.5
    msg.pose.position.y = SCENE1.rows - 1 - cell[0] + 0.5
    msg.pose.orientation.w = 1.0
    return msg


def request(goal, start=None):
    """Return a GetPlan request; no start means the learner's current one."""
    made = GetPlan.Request()
    made.goal = pose(goal)
    made.start = pose(start) if start is not None else PoseStamped()
    return made


def cells(plan):
    """Return the scene1 cells of a plan's poses."""
    return path_cells(plan, geometry_of(
        grid_to_occupancy(SCENE1, 1.0, [0.0, 0.0, 0.0], 'map', None).info))


def core_path(start, goal, **settings):
    """Return the path the core learns from start to goal on scene1."""
    trainer = new_trainer(SCENE1.with_endpoints(start, goal), LearnerConfig(**settings))
    trainer.train()
    return trainer.final_path()


def ready_service(watcher):
    """Return a get_plan client, once the service is up."""
    service = watcher.node.create_client(GetPlan, 'get_plan')
    watcher.wait_for(service.service_is_ready, what='the get_plan service')
    return service


def test_requests_are_answered_in_turn_while_the_node_keeps_serving(start_node, client):
    watcher = client()
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    plans = watcher.subscribe(Path, 'plan', LATCHED)
    episodes = watcher.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)
    # Paced, so that a request trains for a few seconds.
    start_node('learner', {'seed': 4, 'episode_period_s': 0.01})
    start_node('gridmap', {'scene': 'scene1'})
    service = ready_service(watcher)
    # The first request has no start of its own: it takes the gridmap's, once that has come.
    watcher.wait_for(lambda: episodes, what='the start and goal of the gridmap')
    before = len(episodes)
    first = service.call_async(request((11, 11)))
    second = service.call_async(request((11, 0), start=(0, 11)))
    watcher.wait_for(lambda: len(episodes) >= before + 20, what='training on the first request')
    assert not first.done()
    # While the request trains, parameters and topics are served.
    parameters = AsyncParameterClient(watcher.node, 'learner')
    watcher.wait_for(parameters.services_are_ready, what='the parameter services')
    answer = parameters.get_parameters(['gamma'])
    watcher.wait_for(answer.done, what='a parameter answer')
    assert answer.result().values[0].double_value == 0.9
    count = len(episodes)
    watcher.wait_for(lambda: len(episodes) > count + 5, what='more episodes')
    assert not first.done() and not second.done()
    watcher.wait_for(first.done, timeout=60, what='the first answer')
    assert not second.done()  # it waits for the first
    assert cells(first.result().plan) == core_path((0, 0), (11, 11), seed=4)
    watcher.wait_for(second.done, timeout=60, what='the second answer')
    assert cells(second.result().plan) == core_path((0, 11), (11, 0), seed=4)
    assert second.result().plan.poses == plans[-1].poses  # as published on plan
    assert second.result().plan.header.frame_id == 'map'


def test_an_impossible_request_gets_an_empty_plan_and_the_reason(start_node, client):
    watcher = client()
    watcher.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
    learner = start_node('learner', {'seed': 1})
    start_node('gridmap', {'scene': 'scene1'})
    service = ready_service(watcher)
    blocked = tuple(map(int, next(zip(*SCENE1.blocked.nonzero()))))
    future = service.call_async(request(blocked))
    watcher.wait_for(future.done, what='the answer')
    assert future.result().plan.poses == []
    watcher.wait_for(lambda: any('GOAL_OCCUPIED' in message for message in [
        status.message for array in watcher.received['diagnostics']
        for status in array.status]), what='GOAL_OCCUPIED on diagnostics')
    assert 'GOAL_OCCUPIED' in learner.output()
    other_frame = request((11, 11))
    other_frame.goal.header.frame_id = 'odom'
    future = service.call_async(other_frame)
    watcher.wait_for(future.done, what='the answer to a goal in another frame')
    assert future.result().plan.poses == [] and 'TF_ERROR' in learner.output()
    future = service.call_async(request((11, 11)))  # and it still plans
    watcher.wait_for(future.done, timeout=60, what='a good answer')
    assert cells(future.result().plan)[-1] == (11, 11)
    assert learner.alive()


def test_an_empty_start_before_any_start_is_answered_at_once(start_node, client):
    watcher = client()
    learner = start_node('learner', {'seed': 1})
    maps = watcher.node.create_publisher(OccupancyGrid, 'map', LATCHED)
    stamp = watcher.node.get_clock().now().to_msg()
    maps.publish(grid_to_occupancy(SCENE1, 1.0, [0.0, 0.0, 0.0], 'map', stamp))
    service = ready_service(watcher)
    watcher.wait_for(lambda: maps.get_subscription_count() >= 1, what='the learner on map')
    future = service.call_async(request((11, 11)))  # the README's own example
    watcher.wait_for(future.done, what='the answer to a request without any start')
    assert future.result().plan.poses == []
    watcher.wait_for(lambda: 'no start yet' in learner.output(), what='the reason')
    future = service.call_async(request((11, 11), start=(0, 0)))  # the queue goes on
    watcher.wait_for(future.done, timeout=60, what='the answer with a start')
    assert cells(future.result().plan) == core_path((0, 0), (11, 11), seed=1)


def test_requests_beyond_the_queue_are_answered_at_once_however_many(start_node, client):
    watcher = client()
    episodes = watcher.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)
    learner = start_node('learner', {'seed': 1, 'episodes': 1_000_000,
                                     'episode_period_s': 0.01})
    start_node('gridmap', {'scene': 'scene1'})
    service = watcher.node.create_client(GetPlan, 'get_plan', qos_profile=EVERY_ANSWER)
    watcher.wait_for(service.service_is_ready, what='the get_plan service')
    watcher.wait_for(lambda: episodes, what='training on the map')  # so none lacks a map
    futures = [service.call_async(request((11, 11 - index % 5))) for index in range(30)]
    watcher.wait_for(lambda: sum(future.done() for future in futures) == 28, timeout=60,
                     what='28 immediate answers')
    assert [future.done() for future in futures[:2]] == [False, False]  # training, waiting
    assert all(future.result().plan.poses == [] for future in futures[2:])
    assert learner.output().count('get_plan refused: 2 requests are already') == 28


def test_a_stopping_learner_sends_its_waiting_requests_an_empty_plan(start_node, client, graph):
    watcher = client()
    episodes = watcher.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)
    learner = start_node('learner', {'seed': 1, 'episodes': 1_000_000,
                                     'episode_period_s': 0.01})
    start_node('gridmap', {'scene': 'scene1'})
    service = ready_service(watcher)
    watcher.wait_for(lambda: episodes, what='training on the map')
    futures = [service.call_async(request((11, 11 - index))) for index in range(3)]
    # The third is refused only once the other two are in the queue, training and waiting.
    watcher.wait_for(futures[2].done, what='the refusal of a third request')
    # Stopped as entry.run_node stops it: out of the executor, then destroyed; the test's
    # client still spins. rclpy sends a response after its callback has returned: to a service
    # destroyed by then it raises in a task nobody reads ("exception was never retrieved").
    graph.executor.remove_node(learner.node)
    graph.nodes.remove(learner.node)
    learner.node.destroy_node()
    watcher.wait_for(lambda: futures[0].done() and futures[1].done(),
                     what='the answers of the requests the learner held')
    assert [future.result().plan.poses for future in futures] == [[], [], []]
