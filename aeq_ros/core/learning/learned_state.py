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
What a learner has learned, one NamedTuple of arrays a kind: the state its registry entry names.

A Trainer holds exactly the arrays of its entry's state (``AlgorithmSpec.state``): no learner
carries another's. Their names are those of a checkpoint's arrays, so a checkpoint saves and
checks a state field by field. Nothing here imports a kernel: the registry reads these types
when the settings are read, before anything is compiled.
"""

from typing import NamedTuple

import numpy as np


class TableState(NamedTuple):
    """A Q-table with the run's counters and paths: what every learner of values keeps."""

    q: np.ndarray  # (cells, actions)
    counters: np.ndarray  # int64, indexed by kernel's C_* constants
    path: np.ndarray  # (cells, 2): the greedy path after the last episode
    best_path: np.ndarray  # (cells, 2): the shortest greedy path any episode ended with


class PairsState(NamedTuple):
    """A table and a model of the moves tried, with the pairs that planning draws (Dyna)."""

    q: np.ndarray
    counters: np.ndarray
    path: np.ndarray
    best_path: np.ndarray
    model_next: np.ndarray  # (cells, moves): the cell a move led to
    model_reward: np.ndarray  # (cells, moves)
    model_terminal: np.ndarray  # (cells, moves) int8: 1 ended the episode, 0 not, -1 untried
    seen_pairs: np.ndarray  # state * 4 + action of each tried move, first tried first


class SweepState(NamedTuple):
    """A table, a model of the moves tried and a priority queue over the cells (sweeping)."""

    q: np.ndarray
    counters: np.ndarray
    path: np.ndarray
    best_path: np.ndarray
    model_next: np.ndarray
    model_reward: np.ndarray
    model_terminal: np.ndarray
    heap: np.ndarray  # the queued cells in heap order; counters[C_HEAP_SIZE] of them
    heap_position: np.ndarray  # each cell's slot in ``heap``; negative: not queued
    heap_priority: np.ndarray  # each cell's key, lowest first


class SearchState(NamedTuple):
    """A model, a queue and the known cost of reaching each cell: a search that learns."""

    q: np.ndarray  # empty: its values are derived from its model when the views ask
    counters: np.ndarray
    path: np.ndarray  # sized to the known path, not the grid
    best_path: np.ndarray
    model_next: np.ndarray
    model_reward: np.ndarray
    model_terminal: np.ndarray
    heap: np.ndarray
    heap_position: np.ndarray
    heap_priority: np.ndarray
    cost_to_come: np.ndarray  # the least known cost from the start, per reached cell
    parent: np.ndarray  # the cell that least-cost return came from
    progress: np.ndarray  # the search's own few numbers (its module's P_* constants)
