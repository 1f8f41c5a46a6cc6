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
An indexed binary min-heap of cells, compiled: the one queue of the learners and the searches.

``heap[:size]`` holds cells, ``position[cell]`` a cell's slot; a cell comes first by the lowest
``key``, then the highest ``tie`` (a return's queue: the deeper cell), then the lowest index, so
every order is fixed. The caller keeps ``size`` and the positions of cells not in the heap.
"""

from numba import njit
import numpy as np


@njit(cache=True)
def _before(a: int, b: int, key: np.ndarray, tie: np.ndarray) -> bool:
    """Whether cell a comes before b: lower key, then higher ``tie``, then lower index."""
    if key[a] != key[b]:
        return key[a] < key[b]
    if tie[a] != tie[b]:
        return tie[a] > tie[b]
    return a < b


@njit(cache=True)
def sift_up(heap: np.ndarray, position: np.ndarray, key: np.ndarray,
            tie: np.ndarray, slot: int) -> None:
    """Move the cell at ``slot`` up to its place (after its key fell)."""
    cell = heap[slot]
    while slot > 0:
        parent_slot = (slot - 1) // 2
        above = heap[parent_slot]
        if not _before(cell, above, key, tie):
            break
        heap[slot] = above
        position[above] = slot
        slot = parent_slot
    heap[slot] = cell
    position[cell] = slot


@njit(cache=True)
def pop_first(heap: np.ndarray, position: np.ndarray, key: np.ndarray, tie: np.ndarray,
              size: int) -> None:
    """Remove the first cell of the heap of ``size`` cells (the caller counts one less)."""
    size -= 1
    if size > 0:
        last = heap[size]
        slot = 0
        while True:
            child = 2 * slot + 1
            if child >= size:
                break
            if child + 1 < size and _before(heap[child + 1], heap[child], key, tie):
                child += 1
            if not _before(heap[child], last, key, tie):
                break
            heap[slot] = heap[child]
            position[heap[slot]] = slot
            slot = child
        heap[slot] = last
        position[last] = slot
