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
What a Q-table says about the map, cell by cell: the greedy value and action, and where it learned.

A Q-table has one row per cell, in the grid's order (row 0 on top, row-major), and one column
per action (left, right, up, down). These give grids of the map's shape, for pictures of what was
learned (the learner's aeq/value and aeq/policy).
"""

import numpy as np

SCALE_TOP = 100  # scaled values run from 0 (the lowest learned) to this (the highest)


def greedy_values(q: np.ndarray, shape) -> np.ndarray:
    """Return each cell's greedy value max_a Q(s, a), as a (rows, cols) float grid."""
    return q.max(axis=1).reshape(shape)


def greedy_actions(q: np.ndarray, shape) -> np.ndarray:
    """Return each cell's greedy action (ties to the first action, as the greedy path's)."""
    return np.argmax(q, axis=1).reshape(shape)


def learned_cells(q: np.ndarray, q_init: float, shape) -> np.ndarray:
    """
    Return which cells the agent has learned in: those whose Q row is no longer all ``q_init``.

    Every update moves Q(s, a) towards a reward that is never 0, so a cell the agent acted in
    differs from ``q_init`` unless an update lands on it exactly; blocked cells and the goal,
    where no action is ever taken, stay unlearned.
    """
    return np.any(q != q_init, axis=1).reshape(shape)


def scaled_values(values: np.ndarray, learned: np.ndarray) -> np.ndarray:
    """
    Scale the learned cells' values linearly to 0..SCALE_TOP (int8); -1 where nothing was learned.

    The lowest learned value becomes 0 and the highest SCALE_TOP; when they are equal (or only one
    cell was learned), every learned cell is 0.
    """
    scaled = np.full(values.shape, -1, dtype=np.int8)
    if not learned.any():
        return scaled
    known = values[learned]
    low, high = float(known.min()), float(known.max())
    span = high - low
    scaled[learned] = 0 if span <= 0.0 else np.rint((known - low) / span * SCALE_TOP)
    return scaled
