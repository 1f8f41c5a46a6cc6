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
Writing map_server maps (YAML + image), as nav2's map_saver does: ``save_map``.

The reading side, and the cell values, are in ``mapfile``; what this writes, it reads back.
"""

import math
import os
from typing import Any, Sequence

from aeq_ros.core.maps.mapfile import cell_table, FREE, MODES, OCCUPIED
import numpy as np
from PIL import Image
import yaml

# Thresholds save_map writes. nav2's map_saver defaults to 0.65 and 0.25, but with 0.25 its own
# unknown level 205 (occ = 50 / 255 = 0.196) loads back as free (slam_toolbox issue 587,
# navigation2 PR 5138); ROS 1's map_saver wrote 0.196, which keeps 205 unknown.
SAVE_OCCUPIED_THRESH = 0.65
SAVE_FREE_THRESH = 0.196
# map_saver's trinary image levels.
PIXEL_FREE = 254
PIXEL_OCCUPIED = 0
PIXEL_UNKNOWN = 205


def _scale_gray_levels() -> np.ndarray:
    """Gray level (0..255) to write for each value 0..100 so that scale mode reads it back."""
    table = cell_table(3, 255, 'scale', False, SAVE_OCCUPIED_THRESH, SAVE_FREE_THRESH)
    read = table[np.arange(256) * 3]
    levels = np.zeros(OCCUPIED + 1, dtype=np.uint8)
    for value in range(FREE, OCCUPIED + 1):
        candidates = np.nonzero(read == value)[0]
        if candidates.size == 0:
            raise RuntimeError(f'no gray level reads back as {value} in scale mode')
        # Of the levels that read back right, the one nearest map_saver's (100 - v) / 100 gray.
        target = (OCCUPIED - value) / OCCUPIED * 255.0
        levels[value] = candidates[np.argmin(np.abs(candidates - target))]
    return levels


def save_map(values: Any, resolution: float, origin: Sequence[float], yaml_path: str,
             mode: str = 'trinary') -> None:
    """
    Write ``values`` as a map_server YAML file and image that load_map_yaml reads back.

    ``values`` is (height, width) in OccupancyGrid order (row 0 at the bottom). The image goes
    beside the YAML file, with its name and ``.pgm`` (``.png`` in scale mode, which needs an
    alpha channel). The YAML gets ``occupied_thresh: 0.65`` and ``free_thresh: 0.196`` (not
    map_saver's 0.25, with which its unknown gray 205 loads as free). As with map_saver,
    trinary keeps -1, 0 and 100 (1..20 save as free, 65..99 as occupied, the rest as
    unknown); scale keeps every value in -1..100; raw keeps 0..100 and -1. Values outside
    0..100 save as unknown.
    """
    cells = np.asarray(values)
    if cells.ndim != 2 or cells.shape[0] == 0 or cells.shape[1] == 0:
        raise ValueError(f'values must be a non-empty 2-D array, not shape {cells.shape}')
    if not (np.issubdtype(cells.dtype, np.integer) or np.issubdtype(cells.dtype, np.floating)):
        raise ValueError(f'values must be numbers, not {cells.dtype}')
    if np.issubdtype(cells.dtype, np.floating) and not (
            np.all(np.isfinite(cells)) and np.array_equal(cells, np.rint(cells))):
        raise ValueError('values must be whole numbers (cell values -1..100)')
    cells = cells.astype(np.int64)
    mode_name = str(mode).lower()
    if mode_name not in MODES:
        raise ValueError(f'unknown mode {mode!r}; expected one of {", ".join(MODES)}')
    resolution = float(resolution)
    if not (math.isfinite(resolution) and resolution > 0.0):
        raise ValueError(f'resolution must be a positive number, not {resolution!r}')
    pose = [float(element) for element in origin]
    if len(pose) != 3 or not all(math.isfinite(element) for element in pose):
        raise ValueError(f'origin must be 3 finite numbers (x, y, yaw), not {origin!r}')

    rows = cells[::-1]  # image row 0 is the top of the map
    known = (rows >= FREE) & (rows <= OCCUPIED)
    free_int = int(round(SAVE_FREE_THRESH * 100))
    occupied_int = int(round(SAVE_OCCUPIED_THRESH * 100))
    if mode_name == 'trinary':
        pixels = np.full(rows.shape, PIXEL_UNKNOWN, dtype=np.uint8)
        pixels[known & (rows <= free_int)] = PIXEL_FREE
        pixels[known & (rows >= occupied_int)] = PIXEL_OCCUPIED
        image = Image.fromarray(pixels)
        extension = '.pgm'
    elif mode_name == 'raw':
        pixels = np.where(known, rows, 255).astype(np.uint8)
        image = Image.fromarray(pixels)
        extension = '.pgm'
    else:
        gray = np.full(rows.shape, 128, dtype=np.uint8)
        gray[known] = _scale_gray_levels()[rows[known]]
        alpha = np.where(known, 255, 0).astype(np.uint8)
        image = Image.fromarray(np.dstack([gray, alpha]))
        extension = '.png'

    yaml_path = os.fspath(yaml_path)
    stem = os.path.splitext(os.path.basename(yaml_path))[0] or 'map'
    image_name = stem + extension
    image.save(os.path.join(os.path.dirname(yaml_path) or '.', image_name))
    meta = {'image': image_name, 'mode': mode_name, 'resolution': resolution, 'origin': pose,
            'negate': 0, 'occupied_thresh': SAVE_OCCUPIED_THRESH,
            'free_thresh': SAVE_FREE_THRESH}
    with open(yaml_path, 'w', encoding='utf-8') as stream:
        yaml.safe_dump(meta, stream, default_flow_style=None, sort_keys=False)
