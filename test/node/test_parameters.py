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

"""The settings mixin (parameters.py) on a node built in this process, never spun."""

from aeq_ros.core.config import (GridmapConfig, LearnerConfig, LearnerNodeConfig, MonitorConfig,
                                 RecorderConfig, settings)
from aeq_ros.parameters import SettingsError, SettingsNode
import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter


class Watcher(SettingsNode, Node):
    """A node with the monitor's settings that refuses windows of 13 and notes every change."""

    def __init__(self, **kwargs):
        super().__init__('watcher', **kwargs)
        self.declare_all_settings(config=MonitorConfig)
        self.changes = []

    def check_settings(self, candidates):
        return ['13 is unlucky'] if candidates['config'].window == 13 else []

    def settings_changed(self, previous):
        self.changes.append((previous['config'].window, self.config.window))


@pytest.fixture
def context():
    made = rclpy.context.Context()
    rclpy.init(context=made)
    yield made
    rclpy.try_shutdown(context=made)


def test_start_up_values_come_from_the_overrides(context):
    node = Watcher(context=context, parameter_overrides=[Parameter('window', value=7)])
    assert node.config == MonitorConfig(window=7)
    node.destroy_node()


def test_a_bad_start_up_value_is_refused_with_its_range(context):
    with pytest.raises(SettingsError, match='window'):
        Watcher(context=context, parameter_overrides=[Parameter('window', value=0)])


def test_a_change_is_checked_taken_and_applied(context):
    node = Watcher(context=context)
    assert node.set_parameters([Parameter('window', value=20)])[0].successful
    assert (node.config.window, node.changes) == (20, [(10, 20)])
    node.destroy_node()


def test_a_change_out_of_range_or_refused_by_the_node_leaves_the_settings(context):
    node = Watcher(context=context)
    out_of_range, unlucky = node.set_parameters([Parameter('window', value=0),
                                                 Parameter('window', value=13)])
    assert not out_of_range.successful and 'window' in out_of_range.reason
    assert (unlucky.successful, unlucky.reason) == (False, '13 is unlucky')
    assert (node.config.window, node.changes) == (10, [])
    assert node.get_parameter('window').value == 10
    node.destroy_node()


class Holder(SettingsNode, Node):
    """A node with one settings table of the nodes."""

    def __init__(self, table, **kwargs):
        super().__init__(f'holder_{table.__name__.lower()}', **kwargs)
        self.declare_all_settings(config=table)


TABLES = (LearnerConfig, LearnerNodeConfig, MonitorConfig, RecorderConfig, GridmapConfig)


def test_bounds_and_written_files_are_set_at_start_up_only(context, tmp_path):
    read_only = {name for table in TABLES for name, _, meta in settings(table)
                 if meta['read_only']}
    assert read_only == {'max_cells', 'checkpoint_path', 'csv_path', 'bag_path',
                         'map_folder', 'min_rate_subscribers'}
    start_up = {'max_cells': 100, 'bag_path': str(tmp_path / 'first')}
    for table in TABLES:
        names = {name for name, _, _ in settings(table)}
        node = Holder(table, context=context, parameter_overrides=[
            Parameter(name, value=value) for name, value in start_up.items() if name in names])
        before = node.config
        for name in read_only & names:  # what a peer's set_parameters does
            value = {'max_cells': 2**30, 'min_rate_subscribers': 5}.get(name, str(tmp_path / 'x'))
            result = node.set_parameters([Parameter(name, value=value)])[0]
            assert not result.successful and 'read-only' in result.reason and \
                name in result.reason
            assert node.describe_parameters([name])[0].read_only
        assert node.config == before
        assert getattr(before, 'bag_path', start_up['bag_path']) == start_up['bag_path']
        node.destroy_node()
    assert list(tmp_path.iterdir()) == []
