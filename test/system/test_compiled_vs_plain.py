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
The compiled kernel and the same code as plain Python (NUMBA_DISABLE_JIT=1) agree bit for bit.

Every entry of the registry on scene1 (a new entry is tested by being registered), then the
learners that stop when certain on larger maps.

Each mode runs in a process of its own, as numba reads NUMBA_DISABLE_JIT once, at import.
"""

import os
import subprocess
import sys

from aeq_ros.core.learning.algorithms import REGISTRY
import numpy as np
import pytest


def assert_both_modes_agree(script, tmp_path, *arguments):
    """Run ``script OUT.npz ARGUMENTS`` compiled and as plain Python; assert the arrays agree."""
    outputs = {}
    for mode in ('0', '1'):
        out = str(tmp_path / f'jit{mode}.npz')
        subprocess.run([sys.executable, '-c', script, out, *arguments], check=True,
                       env=dict(os.environ, NUMBA_DISABLE_JIT=mode))
        outputs[mode] = dict(np.load(out))
    assert outputs['0'].keys() == outputs['1'].keys()
    for key in outputs['0']:
        assert np.array_equal(outputs['0'][key], outputs['1'][key]), key


@pytest.mark.parametrize('algorithm', sorted(REGISTRY))
def test_every_registered_algorithm_runs_bit_identical_compiled_and_plain(algorithm, tmp_path):
    script = (
        'import sys, numpy as np\n'
        'from aeq_ros.core.config import LearnerConfig\n'
        'from aeq_ros.core.maps.scenes import load_scene\n'
        'from aeq_ros.core.learning.trainer import new_trainer\n'
        't = new_trainer(load_scene("scene1"), LearnerConfig(algorithm=sys.argv[2], seed=11,\n'
        '            episodes=120, T1=40, T2=40, T3=40, planning_steps=3))\n'
        't.train()\n'
        'done = t.episode\n'
        'np.savez(sys.argv[1], values=t.value_table(), path=np.array(t.final_path() or []),\n'
        '         steps=t.history["steps"][:done], returns=t.history["return"][:done],\n'
        '         learned=t.learned_cells())\n')
    assert_both_modes_agree(script, tmp_path, algorithm)


def test_compiled_and_plain_python_runs_are_bit_identical(tmp_path):
    script = (
        'import sys, numpy as np\n'
        'from aeq_ros.core.config import LearnerConfig\n'
        'from aeq_ros.core.learning.trainer import new_trainer\n'
        'from aeq_ros.core.maps.scenes import load_scene\n'
        'arrays = {}\n'
        'for scene in ("scene2", "maze:15x15:2"):\n'
        '    t = new_trainer(load_scene(scene), LearnerConfig(\n'
        '        algorithm="prioritized_sweeping", seed=5, episodes=400, planning_steps=0))\n'
        '    t.train()\n'
        '    arrays[scene] = t.q\n'
        '    arrays[scene + " steps"] = t.history["steps"]\n'
        '    arrays[scene + " counters"] = t.counters\n'
        'np.savez(sys.argv[1], **arrays)\n')
    assert_both_modes_agree(script, tmp_path)


def test_go_explore_compiled_and_plain_are_bit_identical(tmp_path):
    script = (
        'import sys, numpy as np\n'
        'from aeq_ros.core.config import LearnerConfig\n'
        'from aeq_ros.core.learning.trainer import new_trainer\n'
        'from aeq_ros.core.maps.scenes import load_scene\n'
        'arrays = {}\n'
        'for scene, moves in (("scene2", 4), ("maze:15x15:2", 4), ("random:30x20:0.3:1", 8)):\n'
        '    t = new_trainer(load_scene(scene), LearnerConfig(\n'
        '        algorithm="go_explore", episodes=900, connectivity=moves))\n'
        '    t.train()\n'
        '    arrays[scene] = t.path\n'
        '    arrays[scene + " values"] = t.value_table()\n'
        '    arrays[scene + " steps"] = t.history["steps"][:t.episode]\n'
        '    arrays[scene + " counters"] = t.counters\n'
        'np.savez(sys.argv[1], **arrays)\n')
    assert_both_modes_agree(script, tmp_path)
