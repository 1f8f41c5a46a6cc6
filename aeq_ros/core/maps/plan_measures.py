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

"""What a plan is like for a robot: its length and cost in metres, and its clearance."""

import math
from typing import Dict, List, Optional

from aeq_ros.core.maps.grid import Cell
from aeq_ros.core.maps.planning_grid import GridGeometry
import numpy as np
from scipy import spatial


def path_length(path: Optional[List[Cell]], resolution: float = 1.0) -> Optional[float]:
    """Return a path's length: its moves' (1, or sqrt 2 diagonally) times ``resolution``."""
    if path is None:
        return None
    cells = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    return float(np.hypot(*np.diff(cells, axis=0).T).sum()) * resolution


def plan_measures(path: Optional[List[Cell]], geometry: GridGeometry, travel: np.ndarray,
                  occupied_xy: np.ndarray) -> Dict[str, Optional[float]]:
    """
    Return a plan's ``path_length_m``, ``path_cost`` and clearances (None without a plan).

    The cost is the learners': each move's length in metres times 1 + ``travel`` of the cell it
    enters (``Trainer.travel``; 1 x 1: none). Clearance is the distance from each pose (a cell
    centre) to the nearest centre of ``occupied_xy`` (map-frame metres, n x 2), its least and
    its mean; infinite where nothing is occupied.
    """
    keys = ('path_length_m', 'path_cost', 'min_clearance_m', 'mean_clearance_m')
    if not path:
        return dict.fromkeys(keys)
    cells = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    steps = np.hypot(*np.diff(cells, axis=0).T) * geometry.resolution
    entered = np.zeros(len(steps)) if travel.shape[0] <= 1 else \
        travel[cells[1:, 0], cells[1:, 1]]
    if len(occupied_xy):
        distances, _ = spatial.cKDTree(occupied_xy).query(
            geometry.centres_of(cells.astype(np.float64)))
    else:
        distances = np.full(len(cells), math.inf)
    return dict(zip(keys, (round(float(steps.sum()), 6),
                           round(float((steps * (1.0 + entered)).sum()), 6),
                           round(float(distances.min()), 6), round(float(distances.mean()), 6))))


def occupied_centres(blocked_bottom_up: np.ndarray, geometry: GridGeometry) -> np.ndarray:
    """Return the map-frame centres of the occupied cells of a map (row 0 at the origin)."""
    rows = blocked_bottom_up.shape[0]
    cells = np.argwhere(blocked_bottom_up)
    top_first = np.stack((rows - 1 - cells[:, 0], cells[:, 1]), axis=1).astype(np.float64)
    return geometry.centres_of(top_first) if len(cells) else np.zeros((0, 2))
