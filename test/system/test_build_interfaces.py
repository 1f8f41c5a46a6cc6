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

"""scripts/build_interfaces.py: what it says without its tools; the definitions it builds."""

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
