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

"""The optimum a learner's plan is compared with: the moves of a shortest or least-cost path."""

from typing import Optional

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import travel_costs
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.search import least_cost_path, shortest_path_length

# The largest planning grid on which a learner node computes the least-cost optimum it logs.
OPTIMUM_MAX_CELLS = 250_000


def optimal_moves(grid: Grid, config: LearnerConfig, shortest: Optional[int] = None,
                  max_cells: Optional[int] = OPTIMUM_MAX_CELLS) -> Optional[int]:
    """
    Return the moves of the plan a certain learner ends on (None: unreachable, or not computed).

    A shortest 4-connected path's (``shortest``, when already known), or with costs or
    diagonals (the costed learners) a least-cost path's, by Dijkstra on the same moves and
    costs: the optimum the logs and the monitor compare with. The Dijkstra is skipped above
    ``max_cells`` (None: never): on such a map it costs about as much as the learner, which ends
    on a least-cost path anyway (docs/real_maps.md).
    """
    travel = travel_costs(grid, config)
    if config.connectivity == 4 and travel.shape[0] <= 1:
        return shortest_path_length(grid) if shortest is None else shortest
    if max_cells is not None and grid.rows * grid.cols > max_cells:
        return None
    found = least_cost_path(grid, config.connectivity, travel)
    return None if found is None else len(found[1]) - 1
