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

"""The QoS of the package's topics, the suite's topics, and publishing through a shutdown."""

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Path
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32
from visualization_msgs.msg import MarkerArray

# map, aeq/start, aeq/goal and plan: as nav2's map_server latches the map, so late joiners get it.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# aeq/episode: reliable, and the last 100,000 episodes kept (about 66 MB when full) for a reader
# whose discovery lags (it would miss the first episodes) or that falls behind (the monitor on a
# busy machine takes a few hundred a second): training never waits for a reader, so this depth
# is how far behind a reader may fall and still lose nothing. KEEP_LAST: a reader that takes
# nothing (a stopped `ros2 topic echo`, a full KEEP_ALL reader) only loses the oldest, and the
# learner goes on; a volatile subscriber is compatible.
EPISODES = QoSProfile(depth=100_000, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
# The most episodes a learner trains between two looks at its executor's other work.
EPISODES_PER_CHUNK = 1_000
# The monitor's side of aeq/episode: KEEP_ALL, so that a sample, once acknowledged, stays until
# the monitor has taken it (a KEEP_LAST reader acknowledges and then drops what it has no room
# for). Fast DDS's reader holds 5,000 unread samples at most; behind that, the writer's depth.
EPISODES_KEPT = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                           reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
# aeq/success_rate: the last 100 rates stay for subscribers that come late (or whose discovery
# was slow), so `ros2 topic echo` starts with that history.
SUCCESS_RATES = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
# The RViz tool topics (goal_pose, initialpose), and diagnostics (published with depth 10).
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)

# Every topic of the suite: (relative name, message type, the QoS its publisher offers).
SUITE_TOPICS = (('map', OccupancyGrid, LATCHED), ('aeq/start', PoseStamped, LATCHED),
                ('aeq/goal', PoseStamped, LATCHED), ('plan', Path, LATCHED),
                ('aeq/episode', DiagnosticStatus, EPISODES),
                ('aeq/success_rate', Float32, SUCCESS_RATES),
                ('diagnostics', DiagnosticArray, RELIABLE), ('goal_pose', PoseStamped, RELIABLE),
                ('initialpose', PoseWithCovarianceStamped, RELIABLE),
                ('aeq/value', OccupancyGrid, LATCHED), ('aeq/policy', MarkerArray, LATCHED),
                ('aeq/costmap', OccupancyGrid, LATCHED))


def publish_while_up(node, publisher, msg) -> bool:
    """
    Publish, or return False when a signal has just shut the node's context down.

    rclpy's SIGTERM handler shuts the context down from another thread, so a publish in flight
    can fail; that is the end of the node, not an error worth a traceback.
    """
    try:
        publisher.publish(msg)
    except rclpy_implementation.RCLError:
        if node.context.ok():
            raise
        return False
    return True
