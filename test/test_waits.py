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
Tests that hold under load: a wait for a process or a node is bounded by the conftest's WAIT_S.

CI runs on a busy 2-core machine, where a process that ends in 2 s alone may take 30; a fixed
15 s bound failed there (issue 26). So a test that waits for a process to end (``wait``,
``communicate``) gives no bound of its own under WAIT_S's default (a cleanup that kills what
is left after a short wait says so in a comment). Waits for a node's event go through the
conftest's ``wait_for`` and ``wait_until``, which raise any bound they are given to WAIT_S.
"""

import os
import re

ROOT = os.path.dirname(os.path.abspath(__file__))
LAYERS = ('node', 'system')
FIXED_WAIT = re.compile(r'\.(?:wait|communicate)\((?:timeout=)?(\d+(?:\.\d+)?)\)')
WAIT_S_DEFAULT = 180.0
CLEANUP = '# cleanup'


def fixed_waits(text):
    """Return the lines of ``text`` that wait for a process less than WAIT_S's default."""
    return [line.strip() for line in text.splitlines()
            if CLEANUP not in line and any(float(bound) < WAIT_S_DEFAULT
                                           for bound in FIXED_WAIT.findall(line))]


def test_no_test_waits_for_a_process_less_than_the_shared_bound():
    found = {}
    for layer in LAYERS:
        folder = os.path.join(ROOT, layer)
        for name in sorted(os.listdir(folder)):
            if name.endswith('.py'):
                with open(os.path.join(folder, name), encoding='utf-8') as source:
                    lines = fixed_waits(source.read())
                if lines:
                    found[f'{layer}/{name}'] = lines
    assert not found, f'waits with a fixed bound under WAIT_S (use WAIT_S): {found}'


def test_the_check_sees_a_fixed_wait_and_lets_the_shared_bound_and_a_cleanup_pass():
    assert fixed_waits('    assert process.wait(30) == 0\nlog = p.communicate(timeout=15.0)')
    assert not fixed_waits('process.wait(timeout=WAIT_S)\nprocess.wait(600)\n'
                           'process.wait(timeout=5)  # cleanup after the test: then it is killed')
