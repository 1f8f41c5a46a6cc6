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

"""The monitor node (nodes/monitor.py) over real DDS: what it holds for its rates' readers."""

from aeq_ros.messages.episodes import episode_fields
from diagnostic_msgs.msg import DiagnosticStatus
from feeder import EVERY, RELIABLE
import numpy as np
import pytest
from std_msgs.msg import Float32


def test_a_monitor_holds_the_episodes_until_its_rates_have_a_subscriber(start_node, client):
    watcher = client()
    episodes = watcher.subscribe(DiagnosticStatus, 'aeq/episode', EVERY)
    start_node('monitor', {'min_rate_subscribers': 1})
    # The learner waits for the monitor and this client, so that neither misses an episode.
    start_node('learner', {'seed': 4, 'min_episode_subscribers': 2})
    start_node('gridmap', {'scene': 'scene1'})
    watcher.wait_for(lambda: len(episodes) >= 300, what="the run's 300 episodes")
    # Only now a reader of the rates, and one that keeps no history: it gets every rate only if
    # the monitor published none before it came (its publisher keeps the last 100).
    rates = watcher.subscribe(Float32, 'aeq/success_rate', RELIABLE)
    watcher.wait_for(lambda: len(rates) >= 300, what='300 success rates')
    successes = [episode_fields(status)['success'] for status in episodes]
    windowed = [float(np.mean(successes[max(0, i - 9):i + 1])) for i in range(300)]
    assert [rate.data for rate in rates] == pytest.approx(windowed, abs=1e-6)
