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
Map validation, as nav2 validates the maps it is given: every problem named, nothing raised.

The learner calls :func:`map_problem` on every OccupancyGrid before it uses it.
"""

import math
from typing import Optional, Sequence

MAX_SIDE = 2 ** 15


def map_problem(width: int, height: int, cells: int, resolution: float,
                origin: Sequence[float], orientation: Sequence[float], frame_id: str,
                max_cells: int) -> Optional[str]:
    """
    Return what makes a map unusable, or None when it can be used.

    ``cells`` is the length of the data; ``origin`` the origin's (x, y, z) and ``orientation``
    its quaternion (x, y, z, w).
    """
    if width <= 0 or height <= 0:
        return f'the map is {width} x {height} cells: width and height must be at least 1'
    if width > MAX_SIDE or height > MAX_SIDE:
        return f'the map is {width} x {height} cells: no side may exceed {MAX_SIDE}'
    if width * height > max_cells:
        return (f'the map has {width * height} cells, more than max_cells ({max_cells}); '
                f'raise max_cells to accept it')
    if cells != width * height:
        return f'the map has {cells} data values for {width} x {height} = {width * height} cells'
    if not (isinstance(resolution, (int, float)) and math.isfinite(resolution)
            and resolution > 0):
        return f'the map resolution is {resolution}: it must be a finite number above 0'
    if not all(math.isfinite(value) for value in origin):
        return f'the map origin {tuple(origin)} is not finite'
    if not all(math.isfinite(value) for value in orientation):
        return f'the map origin orientation {tuple(orientation)} is not finite'
    norm = math.sqrt(sum(value * value for value in orientation))
    if abs(norm - 1.0) > 1e-3:
        return (f'the map origin orientation {tuple(orientation)} is not a unit quaternion '
                f'(norm {norm:.4g})')
    if not frame_id:
        return 'the map has an empty frame_id'
    return None
