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
The behaviour policy's statistics (``updates.choose_action``), over 100k draws.

A few hundred draws are in test/unit/test_updates.py; these count many, which takes seconds.
"""

from aeq_ros.core.learning.updates import choose_action
from conftest import RIGHT
import numpy as np
import pytest


def test_greedy_ties_are_broken_uniformly():
    rng = np.random.default_rng(0)
    picks = np.array([choose_action(np.zeros(4), 1.0, rng) for _ in range(40_000)])
    assert np.allclose(np.bincount(picks, minlength=4) / picks.size, 0.25, atol=0.01)
    picks = np.array([choose_action(np.array([1.0, 0.0, 1.0, 0.0]), 1.0, rng)
                      for _ in range(20_000)])
    counts = np.bincount(picks, minlength=4) / picks.size
    assert counts[1] == counts[3] == 0 and counts[0] == pytest.approx(0.5, abs=0.015)


def test_epsilon_is_the_greedy_probability():
    rng = np.random.default_rng(1)
    q_row = np.array([0.0, 1.0, 0.0, 0.0])
    picks = np.array([choose_action(q_row, 0.8, rng) for _ in range(40_000)])
    # greedy with 0.8, plus a quarter of the 0.2 of random actions
    assert np.mean(picks == RIGHT) == pytest.approx(0.8 + 0.2 / 4, abs=0.01)
    picks = np.array([choose_action(q_row, 0.0, rng) for _ in range(40_000)])
    assert np.allclose(np.bincount(picks, minlength=4) / picks.size, 0.25, atol=0.01)
