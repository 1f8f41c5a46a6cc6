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

"""map_problem, the check of every received map's header, fed generated garbage."""

from aeq_ros.core.validation import map_problem
from conftest import examples
from hypothesis import given, settings, strategies
import numpy as np

finite = strategies.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=examples(700), deadline=None)
@given(width=strategies.integers(-3, 2 ** 16), height=strategies.integers(-3, 2 ** 16),
       cells=strategies.integers(0, 10 ** 7), resolution=finite,
       origin=strategies.tuples(finite, finite, finite),
       orientation=strategies.tuples(finite, finite, finite, finite),
       frame_id=strategies.sampled_from(['', 'map', 'odom']))
def test_generated_maps_are_refused_with_a_reason_or_valid(width, height, cells, resolution,
                                                           origin, orientation, frame_id):
    problem = map_problem(width, height, cells, resolution, origin, orientation, frame_id,
                          4_000_000)
    with np.errstate(over='ignore'):  # a huge quaternion's norm overflows to inf: not unit
        norm = np.linalg.norm(orientation)
    valid = (0 < width <= 2 ** 15 and 0 < height <= 2 ** 15 and width * height <= 4_000_000
             and cells == width * height and np.isfinite(resolution) and resolution > 0
             and all(np.isfinite(origin)) and all(np.isfinite(orientation))
             and abs(norm - 1) <= 1e-3 and frame_id != '')
    assert (problem is None) == valid
    if problem is not None:
        assert isinstance(problem, str) and problem
