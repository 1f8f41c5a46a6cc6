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
A learner's test client (Feeder) and what it reads: states, plans, poses; the tests' QoS.

Shared by the node layer (the learner in-process) and the system layer (in its own process):
the tests talk to it only through its topics, services and parameters, as another node would.
"""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.messages.episodes import episode_fields
from aeq_ros.messages.geometry import path_cells
from aeq_ros.messages.maps import grid_to_occupancy
from conftest import SCENE1
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# As the learner offers aeq/episode: reliable, transient_local, the last 10,000 kept.
EVERY = QoSProfile(depth=10_000, history=HistoryPolicy.KEEP_LAST,
                   reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL)
RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def states(client):
    """Return the learner's diagnostics messages so far."""
    return [status for array in client.received.get('diagnostics', [])
            for status in array.status if status.name == 'learner']


def latest_state(client):
    """Return the learner's latest state message, or ''."""
    found = states(client)
    return found[-1].message if found else ''


def finished_runs(client):
    """Return the run ids the learner has said are finished (its state repeats every second)."""
    return {next(pair.value for pair in status.values if pair.key == 'run_id')
            for status in states(client) if status.message.startswith('finished')}


def map_msg(grid, client, resolution=1.0):
    """Return an OccupancyGrid of a core grid, stamped now."""
    return grid_to_occupancy(grid, resolution, [0.0, 0.0, 0.0], 'map',
                             client.node.get_clock().now().to_msg())


def pose_at(cell, client, rows):
    """Return a PoseStamped at a cell centre of a 1 m grid with ``rows`` rows."""
    pose = PoseStamped()
    pose.header.frame_id = 'map'
    pose.pose.position.x = cell[1] + 0.5
    pose.pose.position.y = rows - 1 - cell[0] + 0.5
    pose.pose.orientation.w = 1.0
    return pose


class Feeder:
    """A test client that publishes map, start and goal to one learner and watches it."""

    def __init__(self, client):
        self.client = client
        node = client.node
        self.map_pub = node.create_publisher(OccupancyGrid, 'map', LATCHED)
        self.start_pub = node.create_publisher(PoseStamped, 'aeq/start', LATCHED)
        self.goal_pub = node.create_publisher(PoseStamped, 'aeq/goal', LATCHED)
        client.subscribe(DiagnosticArray, 'diagnostics', RELIABLE)
        self.plans = client.subscribe(Path, 'plan', LATCHED)
        self.episodes = client.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)

    def plan(self, grid=SCENE1):
        """Return the cells of the latest plan on a 1 m grid like ``grid``, or None."""
        if not self.plans:
            return None
        return path_cells(self.plans[-1], map_msg(grid, self.client).info)

    def run_ids(self):
        """Return the run ids of the episodes received so far."""
        return {episode_fields(status)['run_id'] for status in self.episodes}

    def connect(self):
        """Wait until the learner listens to the map and this client sees its episodes topic."""
        self.client.wait_for(lambda: self.map_pub.get_subscription_count() >= 1
                             and self.client.node.count_publishers('aeq/episode') >= 1,
                             what='the learner')

    def send(self, grid, start=None, goal=None):
        """Publish a map and its start and goal."""
        self.map_pub.publish(map_msg(grid, self.client))
        self.start_pub.publish(pose_at(start or grid.start, self.client, grid.rows))
        self.goal_pub.publish(pose_at(goal or grid.goal, self.client, grid.rows))

    def wait_state(self, words, what=None):
        """Wait until the learner's latest state contains ``words``."""
        self.client.wait_for(lambda: words in latest_state(self.client),
                             what=what or f'a state with {words!r}')
        return latest_state(self.client)


def node_pose(x, y, frame_id):
    """Return a PoseStamped at (x, y) in ``frame_id``."""
    pose = PoseStamped()
    pose.header.frame_id = frame_id
    pose.pose.position.x, pose.pose.position.y = x, y
    pose.pose.orientation.w = 1.0
    return pose


def core_run(scene, **settings):
    """Return a finished Trainer for these settings, without ROS."""
    trainer = new_trainer(load_scene(scene), LearnerConfig(**settings))
    trainer.train()
    return trainer
