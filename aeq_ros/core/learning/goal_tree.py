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
The goal-rooted learner's values: a tree of certain costs to the goal, kept between requests.

The learner's value of a cell is V(c), the least cost from c to the goal. It learns them by a
backward best-first search from the goal (as D* Lite does), aimed at the current start with a
consistent heuristic h (octile distance to the start with 8 moves, Manhattan with 4: no move
costs less than its length): a popped (certain) cell v tries the move into v from each
neighbour u not yet certain, and u is open with the least cost through a certain neighbour.
The moves and their costs are go_explore's (``environment.step_cost``: 4 or 8 moves, no corner
cutting, length times 1 + the travel cost of the cell entered).

**Re-aiming is sound.** Certain cells hold exact costs; each open cell holds the least cost
through a certain neighbour. Let p be popped (keyed for any start, with any consistent h) and
P an optimal path from p to the goal; walking P back from the goal, the first cell x not
certain is open and its cost is exact (its successor on P is certain and exact), so
f(x) = V(x) + h(x) <= V(x) + cost(p..x) + h(p) = V(p) + h(p). As p was popped first,
g(p) + h(p) <= f(x), so g(p) <= V(p): p's cost is exact. So a new start only re-keys the open
cells (O(open)); nothing learned is lost, and a start already certain is answered at once.

**Repair is sound** (:mod:`goal_tree_repair`). After a map change, (a) a certain cell is
dropped when it is now blocked, its tree edge enters a cell whose cost changed or that is now
blocked, or its diagonal edge cuts a corner now blocked, and so is every cell below it (its
``toward`` chain reaches a dropped cell). (b) A path made cheaper has a last cheaper edge
u -> v; the rest of it, from v, is unchanged or dearer, so costs at least V_old(v), and the
edge at least 1: the path costs at least T = min over the heads v of cheaper edges (the cells
freed or cheaper; for a freed cell its neighbours too) of V_old(v) + 1, where V_old of a cell
not certain is bounded below by its distance to the goal. Every certain cell with
V_old > T is dropped. A kept cell c has V_old(c) <= T, and its tree path has no dearer edge
(by a), so on the new map that path costs at most V_old(c), every path made cheaper at least
T >= V_old(c) and every other path at least V_old(c): V_old(c) is exact, and so is its path.
The kept cells stay certain. The cells that may be open now (those dropped, those open
before, the changed cells and their neighbours) try their moves into certain cells again, on
the new map; any other cell next to a certain one tried that move before, with an outcome
that has not changed. A blocked goal drops everything (``rebuilt``).

**What it assumes of the simulator.** go_explore resets to cells it reached; this learner
resets to a free cell next to one whose cost it knows and tries the move into it (a backward
step). A grid simulator gives that, and so does a robot's map. It is fair: the same moves, the
same costs, and the same information, the outcome of a tried move (where it ends, what it
costs). It reads the map only for the cells a tried move enters, leaves or cuts the corner of;
a repair compares the old map with the new one to find where it changed (what a map source
marks), and learns again only the moves whose outcome may differ. It is deterministic: the
heap orders by key, then the higher cost to the goal, then the lower cell index.
"""

from typing import NamedTuple, Optional, Tuple

from aeq_ros.core.learning.go_explore import _unknown_cost, heuristic
from aeq_ros.core.learning.goal_tree_repair import (N_SUMMARY, repair_kernel, S_CHANGED, S_CHEAPER,
                                                    S_DEARER, S_DROPPED, S_KEPT, S_MOVES, S_OPEN,
                                                    S_REBUILT)
from aeq_ros.core.learning.goal_tree_search import (C_CERTAIN, C_GOAL, C_MADE_CERTAIN, C_MOVES,
                                                    C_MOVES_TRIED, CERTAIN, entry_costs, MORE,
                                                    new_arrays, path_kernel, plan_kernel, SURE,
                                                    UNREACHABLE)
from aeq_ros.core.maps.environment import DIAGONAL
from aeq_ros.core.maps.grid import MAX_COST, MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from numba import njit
import numpy as np

__all__ = ('CERTAIN', 'GoalTree', 'MORE', 'move_values', 'RepairSummary', 'UNREACHABLE')
MAX_TREE_CELLS = 2 ** 31 - 1  # int32 cell indices


class RepairSummary(NamedTuple):
    """What :meth:`GoalTree.update_map` found and did."""

    changed_cells: int  # cells whose blocked flag or cost changed
    dearer_cells: int  # of them, blocked now or costlier
    cheaper_cells: int  # of them, freed or cheaper
    threshold: float  # T: no path made cheaper costs less (inf: none)
    dropped: int  # certain cells that lost their certainty
    kept: int  # certain cells kept
    reopened: int  # open cells after the repair
    moves_tried: int  # moves tried again to open them
    rebuilt: bool  # whether the tree started again from nothing (the goal is blocked now)


class GoalTree:
    """A goal-rooted tree of certain costs to ``goal`` on a map, kept between requests."""

    def __init__(self, blocked: np.ndarray, costs: Optional[np.ndarray], multiplier: float,
                 moves: int, goal: Tuple[int, int]):
        blocked = np.asarray(blocked)
        if blocked.ndim != 2 or blocked.dtype != np.bool_ or blocked.size == 0:
            raise ValueError(f'blocked must be a non-empty 2-d bool array, got '
                             f'{blocked.dtype} of shape {blocked.shape}')
        if blocked.size > MAX_TREE_CELLS:
            raise ValueError(f'at most {MAX_TREE_CELLS} cells, got {blocked.size}')
        if moves not in (4, 8):
            raise ValueError(f'moves must be 4 or 8, got {moves}')
        if not (np.isfinite(multiplier) and multiplier >= 0.0):
            raise ValueError(f'the cost travel multiplier must be finite and >= 0, got '
                             f'{multiplier}')
        self.shape = blocked.shape
        self.multiplier = float(multiplier)
        self.goal = self._cell(goal, 'goal')
        self.arrays = new_arrays(blocked, self._costs(costs), self.multiplier, moves,
                                 self.goal[0] * self.shape[1] + self.goal[1])
        self._fields = tuple(self.arrays)

    @property
    def moves(self) -> int:
        """Return the moves a cell has: 4 or 8."""
        return int(self.arrays.counters[C_MOVES])

    @property
    def nbytes(self) -> int:
        """Return the bytes of every array the tree holds, the map's included."""
        return sum(array.nbytes for array in self.arrays)

    @property
    def moves_tried(self) -> int:
        """Return the moves tried so far (environment steps), repairs included."""
        return int(self.arrays.counters[C_MOVES_TRIED])

    @property
    def cells_made_certain(self) -> int:
        """Return the cells made certain so far (popped from the heap)."""
        return int(self.arrays.counters[C_MADE_CERTAIN])

    @property
    def certain_cells(self) -> int:
        """Return how many cells' costs to the goal are certain now."""
        return int(self.arrays.counters[C_CERTAIN])

    def certain_mask(self) -> np.ndarray:
        """Return which cells' costs to the goal are certain, one flag per cell (row-major)."""
        return self.arrays.state == SURE

    def plan(self, start: Tuple[int, int], max_expansions: Optional[int] = None) -> int:
        """
        Learn until ``start``'s cost is certain; return CERTAIN, UNREACHABLE or MORE.

        MORE: ``max_expansions`` cells were made certain and the start is not yet; call again
        (after a deadline or preemption check) to go on from there. None: no budget.
        """
        row, col = self._cell(start, 'start')
        budget = self.arrays.state.size + 1 if max_expansions is None else int(max_expansions)
        if budget < 1:
            raise ValueError(f'max_expansions must be at least 1, got {max_expansions}')
        return int(plan_kernel(self._fields, row * self.shape[1] + col, budget))

    def path(self, start: Tuple[int, int]) -> np.ndarray:
        """Return the cells (k x 2 int32) of the least-cost path from a certain start."""
        row, col = self._cell(start, 'start')
        return path_kernel(self._fields, row * self.shape[1] + col)

    def cost(self, start: Tuple[int, int]) -> float:
        """Return the start's least cost to the goal if it is certain, else inf."""
        row, col = self._cell(start, 'start')
        cell = row * self.shape[1] + col
        if self.arrays.state[cell] != SURE:
            return float('inf')
        return float(self.arrays.cost_to_goal[cell])

    def update_map(self, blocked: np.ndarray, costs: Optional[np.ndarray]) -> RepairSummary:
        """Repair the tree for a changed map of the same shape (a new goal: a new tree)."""
        blocked = np.asarray(blocked)
        if blocked.shape != self.shape or blocked.dtype != np.bool_:
            raise ValueError(f'the new map must be a bool array of shape {self.shape}, got '
                             f'{blocked.dtype} of shape {blocked.shape}: make a new tree')
        summary = np.zeros(N_SUMMARY, dtype=np.int64)
        threshold = repair_kernel(self._fields, np.ascontiguousarray(blocked),
                                  self._costs(costs), summary)
        return RepairSummary(int(summary[S_CHANGED]), int(summary[S_DEARER]),
                             int(summary[S_CHEAPER]), float(threshold), int(summary[S_DROPPED]),
                             int(summary[S_KEPT]), int(summary[S_OPEN]), int(summary[S_MOVES]),
                             bool(summary[S_REBUILT]))

    def _cell(self, cell: Tuple[int, int], name: str) -> Tuple[int, int]:
        row, col = int(cell[0]), int(cell[1])
        if not (0 <= row < self.shape[0] and 0 <= col < self.shape[1]):
            raise ValueError(f'the {name} {tuple(cell)} is off the map of shape {self.shape}')
        return row, col

    def _costs(self, costs: Optional[np.ndarray]) -> np.ndarray:
        """Return the costs as the tree keeps them: zeros when none or they count for 0."""
        if costs is None or self.multiplier == 0.0:
            return np.zeros(self.shape, dtype=np.uint8)
        costs = np.asarray(costs)
        if costs.shape != self.shape or costs.dtype != np.uint8:
            raise ValueError(f'costs must be uint8 of shape {self.shape}, got {costs.dtype} '
                             f'of shape {costs.shape}')
        if costs.size and int(costs.max()) > MAX_COST:
            raise ValueError(f'costs must be at most {MAX_COST}, got {int(costs.max())}')
        return np.ascontiguousarray(costs)


def move_values(tree: GoalTree, goal_reward: float, q_out: np.ndarray) -> None:
    """
    Fill ``q_out`` (cells x moves) with each move's value, for the views.

    As go_explore's ``model_values``: a tried move (into a certain cell) is worth
    ``goal_reward`` less its cost and the value of where it ends; an untried one its optimistic
    value (obstacle-free costs) made ``UNTRIED_MARGIN`` worse.
    """
    _move_values(tree._fields, goal_reward, q_out)


@njit(cache=True)
def _move_values(fields: tuple, goal_reward: float, q_out: np.ndarray) -> None:
    blocked, costs, cost_to_goal, _, _, state, _, _, counters, multiplier = fields
    rows, cols = blocked.shape
    moves = counters[C_MOVES]
    goal = counters[C_GOAL]
    goal_row, goal_col = goal // cols, goal % cols
    for cell in range(rows * cols):
        row, col = cell // cols, cell % cols
        here = cost_to_goal[cell] if state[cell] == SURE else \
            _unknown_cost(heuristic(row, col, goal_row, goal_col, moves))
        for move in range(moves):
            length = DIAGONAL if move >= 4 else 1.0
            next_row, next_col = row + MOVE_ROW_OFFSETS[move], col + MOVE_COL_OFFSETS[move]
            inside = 0 <= next_row < rows and 0 <= next_col < cols
            if not inside:
                next_row, next_col = row, col
            target = next_row * cols + next_col
            if inside and state[target] == SURE and not blocked[row, col]:
                if move >= 4 and (blocked[row, next_col] or blocked[next_row, col]):
                    q_out[cell, move] = goal_reward - (length + here)  # it stayed
                    continue
                straight, diagonal = entry_costs(costs, multiplier[0], next_row, next_col)
                step = diagonal if move >= 4 else straight
                q_out[cell, move] = goal_reward - (step + cost_to_goal[target])
                continue
            q_out[cell, move] = goal_reward - _unknown_cost(
                length + heuristic(next_row, next_col, goal_row, goal_col, moves))
