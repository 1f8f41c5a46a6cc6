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

"""The planning grid updated where its map changed equals the one built whole."""

from aeq_ros.core.maps.planning_grid import build_planning_grid
from aeq_ros.core.maps.planning_grid_update import changed_window, update_planning_grid
import numpy as np
import pytest

SETTINGS = [  # robot_radius, planning_resolution, inflation_radius (metres, cells of 0.05 m)
    (0.0, 0.0, 0.0), (0.15, 0.0, 0.0), (0.1, 0.0, 0.55), (0.0, 0.0, 0.3), (0.1, 0.1, 0.55),
    (0.12, 0.15, 0.4)]


def _map(rng: np.random.Generator, rows: int, cols: int) -> np.ndarray:
    values = np.zeros((rows, cols), dtype=np.int8)
    values[rng.random((rows, cols)) < 0.04] = 100
    values[rng.random((rows, cols)) < 0.01] = -1
    return values


def _changed(rng: np.random.Generator, values: np.ndarray) -> np.ndarray:
    changed = values.copy()
    rows, cols = values.shape
    row, col = int(rng.integers(0, rows - 6)), int(rng.integers(0, cols - 6))
    changed[row:row + int(rng.integers(1, 6)), col:col + int(rng.integers(1, 6))] = \
        rng.choice(np.array([0, 100, -1], dtype=np.int8))
    return changed


@pytest.mark.parametrize('robot_radius,planning_resolution,inflation_radius', SETTINGS)
def test_an_updated_grid_equals_one_built_whole(robot_radius, planning_resolution,
                                                inflation_radius):
    rng = np.random.default_rng(7)
    arguments = (0.05, (1.0, -2.0, 0.0), robot_radius, planning_resolution, False, 50,
                 inflation_radius, 3.0)
    for _ in range(12):
        old = _map(rng, int(rng.integers(70, 130)), int(rng.integers(70, 130)))
        previous = build_planning_grid(old, *arguments)
        new = _changed(rng, old)
        updated = update_planning_grid(previous, old, new, *arguments)
        whole = build_planning_grid(new, *arguments)
        assert np.array_equal(updated.blocked, whole.blocked)
        assert (updated.costs is None) == (whole.costs is None)
        if whole.costs is not None:
            assert np.array_equal(updated.costs, whole.costs)
        assert updated.geometry == whole.geometry


def test_the_previous_grid_is_left_as_it_was():
    old = np.zeros((80, 80), dtype=np.int8)
    arguments = (0.05, (0.0, 0.0, 0.0), 0.1, 0.0, False, 50, 0.5, 3.0)
    previous = build_planning_grid(old, *arguments)
    before = previous.blocked.copy(), previous.costs.copy()
    new = old.copy()
    new[40:44, 40:44] = 100
    old[0, 0] = 100  # a map with an obstacle, so the window is not the whole
    previous = build_planning_grid(old, *arguments)
    before = previous.blocked.copy(), previous.costs.copy()
    new[0, 0] = 100
    updated = update_planning_grid(previous, old, new, *arguments)
    assert np.array_equal(previous.blocked, before[0]) and np.array_equal(previous.costs,
                                                                          before[1])
    assert updated.blocked is not previous.blocked and updated.blocked.sum() > before[0].sum()


def test_the_changed_window_holds_every_changed_cell():
    old = np.zeros((20, 30), dtype=np.int8)
    assert changed_window(old, old.copy()) is None
    new = old.copy()
    new[3, 7] = new[11, 2] = 100
    assert changed_window(old, new) == (3, 12, 2, 8)
