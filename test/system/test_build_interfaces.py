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

"""scripts/build_interfaces.py: its words without tools; its definitions and their hashes."""

import json
import os
import shutil
import subprocess
import sys

from conftest import REPO  # noqa: I100 (the tests' own module)
import pytest

SCRIPT = os.path.join(REPO, 'scripts', 'build_interfaces.py')


def test_without_cmake_or_a_compiler_it_names_what_is_missing_and_exits_2(tmp_path):
    done = subprocess.run([sys.executable, SCRIPT, '--build-dir', str(tmp_path)],
                          env=dict(os.environ, PATH=str(tmp_path)), capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2
    for missing in ('cmake is not installed', 'no cc compiler', 'no c++ compiler'):
        assert missing in done.stderr
    assert not os.listdir(tmp_path)  # nothing was started


def test_the_action_has_jazzys_fields_in_jazzys_order():
    with open(os.path.join(REPO, 'interfaces', 'nav2_msgs', 'action',
                           'ComputePathToPose.action')) as action:
        parts = [[line.split('#')[0].split() for line in part.splitlines()]
                 for part in action.read().split('---')]
    fields = [[words[:2] for words in part if len(words) == 2 and '=' not in words[1]]
              for part in parts]
    assert fields == [
        [['geometry_msgs/PoseStamped', 'goal'], ['geometry_msgs/PoseStamped', 'start'],
         ['string', 'planner_id'], ['bool', 'use_start']],
        [['nav_msgs/Path', 'path'], ['builtin_interfaces/Duration', 'planning_time'],
         ['uint16', 'error_code'], ['string', 'error_msg']],
        []]


@pytest.mark.skipif(shutil.which('cmake') is None, reason='cmake is not installed: the '
                    'interfaces cannot be built here')
def test_two_builds_at_once_take_turns_and_leave_type_support_whole(tmp_path):
    # The hash of the last build removed: the first of the two builds again (about a minute
    # or two), the second waits for its lock and finds it done.
    hash_path = os.path.join(sys.prefix, '.aeq_ros-interfaces.sha256')
    if os.path.exists(hash_path):
        os.remove(hash_path)
    builds = [subprocess.Popen([sys.executable, SCRIPT, '--build-dir', str(tmp_path)],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
              for _ in range(2)]
    said = [build.communicate(timeout=1200)[0] for build in builds]
    assert [build.returncode for build in builds] == [0, 0], said
    assert sum('already built' in text for text in said) == 1, said
    check = subprocess.run([sys.executable, '-c', (
        'from rclpy.type_support import check_for_type_support\n'
        'from bond.msg import Status\n'
        'from nav2_msgs.action import ComputePathToPose\n'
        'check_for_type_support(Status)\n'
        'check_for_type_support(ComputePathToPose.Goal)\n'
        'print("type support whole")')], capture_output=True, text=True, timeout=120)
    assert 'type support whole' in check.stdout, check.stderr


# The type hashes of Jazzy's own definitions (nav2 1.3 jazzy, geometry2 jazzy, bond_core ros2):
# those rosidl gives the upstream .msg/.srv/.action files, which interfaces/ holds unchanged.
# TFMessage's is the one a Jazzy robot_state_publisher's /tf shows in `ros2 topic info -v`.
JAZZY_HASHES = {
    'nav2_msgs/action/ComputePathToPose':
        'RIHS01_b11d50c914791956069419b8f4ad441e3c66fcfbd9461f8e87110b77dc6febe9',
    'nav2_msgs/action/ComputePathThroughPoses':
        'RIHS01_bb3cde2342f7eadfe65ed4dff5253edc37e44ae14a3fcee77272d7fef552440c',
    'nav2_msgs/msg/Costmap':
        'RIHS01_d51bf7aecafdbb3f8f98215de648abe6d53f8db69156d6e143125d2ad2bf0027',
    'nav2_msgs/msg/CostmapMetaData':
        'RIHS01_1a41ec8428d50c3b4cd3f9055e1adb0eaec72fb39ae11686b59218f6e0884cbd',
    'nav2_msgs/srv/ClearCostmapAroundRobot':
        'RIHS01_24973b6e8b3e7ec70c37d6b411f1e32cef44051dfe7f34ad0ee7d6d9055cd6ea',
    'nav2_msgs/srv/ClearCostmapExceptRegion':
        'RIHS01_66032323269ef923ab356273a7b7fc1c5acd9ccd46cd14bdcd265642a4012b05',
    'nav2_msgs/srv/ClearEntireCostmap':
        'RIHS01_553f54f9cadab44553fdf5627433fcb6701f71c1fc2eb55a7b4a004fdeeab952',
    'nav2_msgs/srv/GetCostmap':
        'RIHS01_1c3d7c36488ea60fb6ddf76482faf36cee004e29433fea60b8cee011fcd8ad73',
    'nav2_msgs/srv/IsPathValid':
        'RIHS01_0949cf401a29b88bd6e2a8cd8c1df0ccd9374ca4e51557266eaab2b0a9db5778',
    'tf2_msgs/msg/TFMessage':
        'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087',
    'bond/msg/Constants':
        'RIHS01_347874ac7a49af69eb313fc911d72cd59152a5a157b6577cafad31ad43a8d63e',
    'bond/msg/Status':
        'RIHS01_87eaccffa254ffffadc0b61600452e8251740f06c25659a2dbda4927fdb1f70a',
}


def built_hash(type_name: str):
    """Return the type hash `make interfaces` installed for a type, or None if not built."""
    package, kind, name = type_name.split('/')
    path = os.path.join(sys.prefix, 'share', package, kind, f'{name}.json')
    if not os.path.isfile(path):
        return None
    with open(path) as description:
        hashes = json.load(description)['type_hashes']
    return next(entry['hash_string'] for entry in hashes if entry['type_name'] == type_name)


@pytest.mark.parametrize('type_name', sorted(JAZZY_HASHES))
def test_each_built_interface_has_jazzys_type_hash(type_name):
    found = built_hash(type_name)
    if found is None:
        pytest.skip(f'{type_name} is not built here (make interfaces)')
    assert found == JAZZY_HASHES[type_name]


def test_every_definition_in_interfaces_is_one_whose_hash_is_checked():
    defined = {f'{package}/{kind}/{os.path.splitext(name)[0]}'
               for package in os.listdir(os.path.join(REPO, 'interfaces'))
               if os.path.isdir(os.path.join(REPO, 'interfaces', package))
               for kind in ('msg', 'srv', 'action')
               if os.path.isdir(os.path.join(REPO, 'interfaces', package, kind))
               for name in os.listdir(os.path.join(REPO, 'interfaces', package, kind))}
    assert defined == set(JAZZY_HASHES)
