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
nav2 map_server map files (a YAML file and an image), read without ROS (map_saver writes them).

``load_map_yaml`` gives the cell values nav2's map_server (``nav2_map_server/src/map_io.cpp``,
``loadMapYaml`` and ``loadMapFromFile``) puts in the OccupancyGrid it publishes:

* YAML keys: ``image`` (a file name; relative names are relative to the YAML file's folder),
  ``resolution``, ``origin`` ``[x, y, yaw]``, ``free_thresh``, ``occupied_thresh`` and ``negate``
  are required; ``mode`` is optional (``trinary`` by default, or ``scale`` or ``raw``, in any
  letter case).
* A pixel's shade is the average of its red, green and blue samples, from 0.0 (black) to 1.0
  (white); in trinary mode an image with an alpha channel has its alpha averaged in as a fourth
  channel. ``occ = shade`` if ``negate`` else ``1 - shade``.
* trinary: ``occ > occupied_thresh`` -> 100, else ``occ < free_thresh`` -> 0, else -1.
* scale: a pixel that is not fully opaque -> -1; otherwise as trinary, except that between the
  thresholds the value is ``rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100)``.
* raw: ``v = round(shade * 255)`` (negate and alpha play no part); ``v`` if ``0 <= v <= 100``,
  else -1.
* Image row ``r`` becomes grid row ``height - 1 - r``: OccupancyGrid row 0 is the bottom row of
  the image, because the map origin is the lower-left corner.

Samples are scaled as GraphicsMagick with 16-bit quanta (the build Ubuntu and the ROS packages
use) scales them, an 8-bit sample ``v`` to ``257 * v``, so that values on a threshold compare
as they do in map_server.

Like map_server, the loader does not check the thresholds: values outside [0, 1], or a
``free_thresh`` at or above ``occupied_thresh``, load the way map_server loads them. Unlike
map_server, it refuses a resolution that is not a positive number a float32 holds (the
OccupancyGrid's type: 1e-320 would be 0 there, 1e300 infinite), an origin that is
not finite, and a scale-mode map whose in-between formula is undefined (a 0 / 0).

A MapFileError says which part failed, as map_server's LoadMap result does: ``MISSING`` (no
readable regular file at the YAML's path: missing, unreadable or a folder alike), ``METADATA``
(the YAML: not YAML, a bad or missing key) or
``IMAGE`` (the image: missing, unreadable, empty, or values scale mode cannot compute).
"""

from dataclasses import dataclass
import math
import os
from typing import Any, Dict, Optional, Tuple

from aeq_ros.core.files import NO_FILE, open_regular, read_named_file, UnreadableFile
from aeq_ros.core.maps.yaml_scalars import as_bool_word, as_double, as_int
import numpy as np
from PIL import Image
import yaml

FREE = 0
OCCUPIED = 100
UNKNOWN = -1
MODES = ('trinary', 'scale', 'raw')

_QUANTUM_MAX = 65535.0  # GraphicsMagick Q16: an 8-bit sample v is the quantum 257 * v.


# Which part of a map failed to load (MapFileError.part), the failures map_server tells apart
# in its LoadMap result: no YAML file at the path, the YAML's content, or the image's.
MISSING = 'missing'
METADATA = 'metadata'
IMAGE = 'image'


class MapFileError(ValueError):
    """A map file (the YAML or its image) that cannot be loaded; the message says which and why."""

    def __init__(self, path: str, problem: str, part: str = METADATA):
        """Name the file ``path``, what is wrong with it, and the ``part`` that failed."""
        super().__init__(f'map file {path!r}: {problem}')
        self.path = path
        self.problem = problem
        self.part = part

    def __reduce__(self):
        """Pickle with the constructor's arguments (the default would pass the message)."""
        return (type(self), (self.path, self.problem, self.part))


@dataclass(frozen=True)
class MapData:
    """
    A loaded map: the OccupancyGrid's cells and metadata.

    ``values`` is int8 of shape ``(height, width)`` in the OccupancyGrid's order: row 0 is the
    bottom row of the image, so ``values.ravel()`` is exactly ``OccupancyGrid.data``. It is
    read-only; copy it to change it. ``origin`` is ``(x, y, yaw)`` of the lower-left corner of
    cell (0, 0) in the map frame; ``source`` is the YAML file it came from.
    """

    values: np.ndarray
    resolution: float
    origin: Tuple[float, float, float]
    source: str

    @property
    def width(self) -> int:
        """Cells in a row (the image's width)."""
        return int(self.values.shape[1])

    @property
    def height(self) -> int:
        """Rows of cells (the image's height)."""
        return int(self.values.shape[0])


# --- YAML -----------------------------------------------------------------------------------


def _require(doc: Dict[Any, Any], key: str, yaml_path: str) -> Any:
    if key not in doc:
        raise MapFileError(yaml_path, f'missing required key {key!r}')
    return doc[key]


def _number(doc: Dict[Any, Any], key: str, yaml_path: str) -> float:
    value = _require(doc, key, yaml_path)
    number = as_double(value)
    if number is None:
        raise MapFileError(yaml_path, f'{key!r} must be a number')
    return number


def _negate(doc: Dict[Any, Any], yaml_path: str) -> bool:
    # map_server reads negate as an int and, failing that, as a bool.
    value = _require(doc, 'negate', yaml_path)
    if isinstance(value, bool):
        return value
    number = as_int(value)
    if number is not None:
        return number != 0
    if isinstance(value, str) and as_bool_word(value) is not None:
        return as_bool_word(value)
    raise MapFileError(yaml_path, "'negate' must be 0, 1 or a boolean")


def _read_yaml(yaml_path: str) -> Dict[Any, Any]:
    # Missing, unreadable or not a file: one answer (map_server's MAP_DOES_NOT_EXIST for all).
    try:
        text = read_named_file(yaml_path, 'a map')
    except UnreadableFile:
        raise MapFileError(yaml_path, f'cannot be read as a map: {NO_FILE}', MISSING) from None
    # Like yaml-cpp's LoadFile, take the first document of the stream.
    try:
        documents = yaml.safe_load_all(text)
        try:
            doc = next(documents, None)
        finally:
            documents.close()
    except Exception:  # noqa: B902 PyYAML raises others too, e.g. ValueError on a date
        raise MapFileError(yaml_path, 'cannot be read as a map: it is not valid YAML') from None
    if not isinstance(doc, dict):
        raise MapFileError(yaml_path, 'cannot be read as a map: a map YAML file is a mapping '
                           'of keys to values')
    return doc


def _parse(doc: Dict[Any, Any], yaml_path: str) -> Dict[str, Any]:
    """Check and convert the keys, in map_server's order, so the first problem is reported."""
    image = _require(doc, 'image', yaml_path)
    if not isinstance(image, str):
        raise MapFileError(yaml_path, "'image' must be a file name (a string)")
    if not image:
        raise MapFileError(yaml_path, "'image' is empty")
    if '\x00' in image:
        raise MapFileError(yaml_path, "'image' contains a NUL character")
    resolution = _number(doc, 'resolution', yaml_path)
    # OccupancyGrid holds it as a float32: 1e-320 would be 0 there, 1e300 infinite.
    held = float(np.float32(resolution)) if abs(resolution) < 3.4e38 else math.inf
    if not (math.isfinite(held) and held > 0.0):
        raise MapFileError(yaml_path, "'resolution' must be a positive number of metres per "
                           'cell that a float32 holds (about 1.2e-38 to 3.4e38)')
    origin = _require(doc, 'origin', yaml_path)
    if not isinstance(origin, list):
        raise MapFileError(yaml_path, "'origin' must be a list [x, y, yaw]")
    if len(origin) != 3:
        raise MapFileError(yaml_path, "'origin' must have 3 elements [x, y, yaw]")
    numbers = [as_double(element) for element in origin]
    for element, number in zip(origin, numbers):
        if number is None or not math.isfinite(number):
            raise MapFileError(yaml_path, "'origin' elements must be finite numbers")
    free_thresh = _number(doc, 'free_thresh', yaml_path)
    occupied_thresh = _number(doc, 'occupied_thresh', yaml_path)
    mode = 'trinary'
    if 'mode' in doc:
        value = doc['mode']
        if not isinstance(value, str) or value.lower() not in MODES:
            raise MapFileError(yaml_path, f"unknown 'mode'; map_server knows "
                               f'{", ".join(MODES)}')
        mode = value.lower()
    negate = _negate(doc, yaml_path)
    return {'image': image, 'resolution': resolution, 'origin': tuple(numbers),
            'free_thresh': free_thresh, 'occupied_thresh': occupied_thresh, 'mode': mode,
            'negate': negate}


def _image_path(image: str, yaml_path: str) -> str:
    if image.startswith('/'):
        return image
    return os.path.join(os.path.dirname(yaml_path) or '.', image)


# --- image ----------------------------------------------------------------------------------

def _samples(img: Image.Image) -> Tuple[np.ndarray, Optional[np.ndarray], int]:
    """
    Return (sum of red, green and blue samples, alpha samples or None, sample maximum).

    The sum and alpha are integer arrays of shape (h, w); the maximum is 255 for 8-bit samples
    and 65535 for 16-bit ones. Alpha is in the usual sense (the maximum is opaque) and None for
    an image without an alpha channel.
    """
    mode = img.mode
    transparent = 'transparency' in img.info
    if mode in ('I', 'I;16', 'I;16B', 'I;16L', 'I;16N', 'F'):
        samples = np.asarray(img, dtype=np.float64)
        if samples.ndim != 2:
            raise ValueError(f'unexpected {mode} image layout {samples.shape}')
        if mode == 'F':
            samples = samples * _QUANTUM_MAX
        samples = np.rint(np.clip(np.nan_to_num(samples), 0.0, _QUANTUM_MAX))
        return samples.astype(np.int64) * 3, None, int(_QUANTUM_MAX)
    if mode in ('1', 'L') and not transparent:
        gray = np.asarray(img.convert('L'), dtype=np.int32)
        return gray * 3, None, 255
    if mode in ('1', 'L', 'LA', 'La'):
        gray_alpha = np.asarray(img.convert('LA'), dtype=np.int32)
        return gray_alpha[:, :, 0] * 3, gray_alpha[:, :, 1], 255
    if mode in ('RGBA', 'RGBa', 'PA') or transparent:
        rgba = np.asarray(img.convert('RGBA'), dtype=np.int32)
        return rgba[:, :, :3].sum(axis=2), rgba[:, :, 3], 255
    rgb = np.asarray(img.convert('RGB'), dtype=np.int32)
    return rgb.sum(axis=2), None, 255


class _TooLarge(Exception):
    """An image of more cells than allowed, found from its header alone."""


def _read_image(image_path: str, yaml_path: str,
                max_cells: Optional[int] = None) -> Tuple[np.ndarray, Optional[np.ndarray], int]:
    # Missing or unreadable alike; nor is what Pillow says of the bytes repeated.
    try:
        handle = open_regular(image_path, os.O_RDONLY)
    except (OSError, ValueError):
        raise MapFileError(yaml_path, f'its image {image_path!r} cannot be read as an image: '
                           f'{NO_FILE}', IMAGE) from None
    try:
        with os.fdopen(handle, 'rb') as stream, Image.open(stream) as img:
            if max_cells is not None and img.width * img.height > max_cells:
                raise _TooLarge(f'its image has {img.width} x {img.height} = '
                                f'{img.width * img.height} cells, more than max_cells '
                                f'({max_cells})')
            img.load()
            total, alpha, top = _samples(img)
    except _TooLarge as exc:
        raise MapFileError(yaml_path, str(exc), IMAGE) from None
    except Exception:  # noqa: B902 Pillow raises many exception types on a corrupt file.
        raise MapFileError(yaml_path, f'its image {image_path!r} cannot be read as an image: '
                           'it is no PGM, PNG or other image Pillow reads', IMAGE) from None
    if total.ndim != 2 or total.shape[0] == 0 or total.shape[1] == 0:
        raise MapFileError(yaml_path, 'its image has no pixels', IMAGE)
    return total, alpha, top


def _round_half_away(x: np.ndarray) -> np.ndarray:
    """Round like C's round() for x >= 0: halves go up (np.rint would go to the even one)."""
    low = np.floor(x)
    return np.where(x - low >= 0.5, low + 1.0, low)


def cell_table(channels: int, top: int, mode: str, negate: bool, occupied_thresh: float,
               free_thresh: float) -> np.ndarray:
    """
    Return the cell value for every possible sum of ``channels`` samples of 0..``top``.

    This is map_server's per-pixel formula, done once per possible channel sum. Samples are
    scaled to GraphicsMagick's 16-bit quanta first. The result is float64; NaN marks a sum for
    which scale mode's in-between formula is undefined.
    """
    sums = np.arange(channels * top + 1, dtype=np.float64) * (_QUANTUM_MAX / top)
    shade = (sums / channels) / _QUANTUM_MAX
    if mode == 'raw':
        level = _round_half_away(shade * 255.0)
        return np.where((level >= FREE) & (level <= OCCUPIED), level, float(UNKNOWN))
    occ = shade if negate else 1.0 - shade
    occupied = occupied_thresh < occ
    free = ~occupied & (occ < free_thresh)
    table = np.full(occ.shape, float(UNKNOWN))
    table[occupied] = OCCUPIED
    table[free] = FREE
    if mode == 'scale':
        between = ~occupied & ~free
        with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
            scaled = np.rint(
                (occ[between] - free_thresh) / (occupied_thresh - free_thresh) * 100.0)
        scaled[~((scaled >= FREE) & (scaled <= OCCUPIED))] = np.nan
        table[between] = scaled
    return table


def _cells(total: np.ndarray, alpha: Optional[np.ndarray], top: int,
           params: Dict[str, Any]) -> np.ndarray:
    """Cell values (int8) in image row order, or ValueError where scale mode is undefined."""
    mode = params['mode']
    channels = 3
    if mode == 'trinary' and alpha is not None:
        # map_server averages alpha in as a fourth channel in trinary mode only.
        total = total + alpha
        channels = 4
    table = cell_table(channels, top, mode, params['negate'], params['occupied_thresh'],
                       params['free_thresh'])
    cells = table[total]
    if mode == 'scale' and alpha is not None:
        cells[alpha != top] = UNKNOWN  # not fully opaque
    if np.isnan(table).any() and np.isnan(cells).any():
        raise ValueError(f"scale mode is undefined for free_thresh {params['free_thresh']!r} "
                         f"and occupied_thresh {params['occupied_thresh']!r}: map_server's "
                         'in-between formula divides 0 by 0 for some pixels')
    return cells.astype(np.int8)


# --- public API -----------------------------------------------------------------------------

def load_map_yaml(path: str, max_cells: Optional[int] = None) -> MapData:
    """
    Load a map_server map (YAML + image) with the cell values map_server would publish.

    Raises MapFileError, naming the file and the problem, for any file that cannot be loaded,
    and, before its pixels are decoded, for an image of more than ``max_cells`` cells.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f'path must be a str or os.PathLike, not {type(path).__name__}')
    yaml_path = os.fspath(path)
    if isinstance(yaml_path, bytes):
        yaml_path = os.fsdecode(yaml_path)
    if yaml_path.startswith('~/'):
        yaml_path = os.path.expanduser(yaml_path)
    params = _parse(_read_yaml(yaml_path), yaml_path)
    image_path = _image_path(params['image'], yaml_path)
    total, alpha, top = _read_image(image_path, yaml_path, max_cells)
    try:
        cells = _cells(total, alpha, top, params)
    except ValueError as exc:
        raise MapFileError(yaml_path, str(exc), IMAGE) from None
    values = np.ascontiguousarray(cells[::-1])
    values.flags.writeable = False
    return MapData(values=values, resolution=params['resolution'], origin=params['origin'],
                   source=yaml_path)
