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
import subprocess
import sys

from conftest import REPO  # noqa: I100 (the tests' own module)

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
