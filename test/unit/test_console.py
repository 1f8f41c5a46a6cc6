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

"""The nodes' console scripts: quiet signals during start-up, set by them alone."""

import importlib
import importlib.util
import signal

import aeq_ros.nodes
from aeq_ros.nodes import console
from conftest import import_needing_interfaces
import pytest


def handlers():
    return signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)


@pytest.mark.parametrize('module', sorted(set(console.NODE_MODULES.values())))
def test_importing_the_nodes_leaves_ctrl_c_alone(module):
    before = handlers()
    defaults = (signal.default_int_handler, signal.SIG_DFL)
    try:
        signal.signal(signal.SIGINT, defaults[0])
        signal.signal(signal.SIGTERM, defaults[1])
        importlib.reload(aeq_ros.nodes)
        import_needing_interfaces(f'aeq_ros.nodes.{module}')
        assert handlers() == defaults  # Ctrl-C still raises KeyboardInterrupt: pytest reports
    finally:
        signal.signal(signal.SIGINT, before[0])
        signal.signal(signal.SIGTERM, before[1])


def test_the_scripts_end_quietly_while_importing_unless_handlers_were_chosen():
    before = handlers()
    signal.signal(signal.SIGTERM, lambda signum, frame: None)
    try:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        console.stop_quietly_while_importing()
        assert signal.getsignal(signal.SIGINT) is console._stop_while_importing
        assert signal.getsignal(signal.SIGTERM) is not console._stop_while_importing
    finally:
        signal.signal(signal.SIGINT, before[0])
        signal.signal(signal.SIGTERM, before[1])


def test_python_m_aeq_ros_nodes_names_the_nodes():
    with pytest.raises(SystemExit) as ended:
        console.main(['navigator'])
    assert 'gridmap,learner,planner,monitor,recorder' in str(ended.value)


def test_every_node_name_has_its_module():
    for name, module in console.NODE_MODULES.items():
        assert importlib.util.find_spec(f'aeq_ros.nodes.{module}') is not None, name
    assert console.NODE_MODULES['recorder'] == 'bag_recorder'  # the node; bag_writer: the bag
