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
The Moving AI Lab's grid benchmarks (Sturtevant 2012), read as the files give them.

A ``.map`` file is ``type octile``, ``height H``, ``width W``, ``map``, then H rows of W
terrain letters: ``.``, ``G`` and ``S`` free; ``@``, ``O``, ``T`` and ``W`` blocked. A ``.scen``
file is ``version 1`` (tolerated when absent) and one scenario a line: bucket, map, map width,
map height, start x, start y, goal x, goal y, optimal length. x is the column and y the row
counted from the top, which is this project's (row, column) as they stand: no flip. The optimal
length is octile (a straight move 1, a diagonal sqrt 2, never past a blocked corner), which is
``environment.step_cost``'s rule on 8 moves with no costs.

A wrong or truncated file is refused with its line and the reason, quoting none of its text.
"""

from dataclasses import dataclass
import math
import os
from typing import List, Optional, Tuple

from aeq_ros.core.maps.grid import Cell, Grid, SceneError
import numpy as np

MAP_SUFFIX = '.map'
SCEN_SUFFIX = '.scen'
FREE_TERRAIN = '.GS'
BLOCKED_TERRAIN = '@OTW'
TERRAIN = FREE_TERRAIN + BLOCKED_TERRAIN
HEADER_KEYS = ('type', 'height', 'width')
# The benchmark's own check: a path is optimal within this relative difference.
OPTIMAL_TOLERANCE = 1e-4
# A benchmark map's cells are 1 unit, the metre of the planning grid.
CELL_SIZE = 1.0
SCEN_FIELDS = 9
# Bytes read at most from one file: the largest benchmark maps are a few MB.
MAX_FILE_BYTES = 256 * 1024 * 1024


class BenchmarkFileError(SceneError):
    """A .map or .scen file that cannot be used, with the line (1-based) and the reason."""


@dataclass(frozen=True)
class OctileMap:
    """A benchmark map: ``blocked[row, col]``, row 0 the file's first map line (the top)."""

    blocked: np.ndarray
    name: str

    @property
    def rows(self) -> int:
        """Return the map's height."""
        return int(self.blocked.shape[0])

    @property
    def cols(self) -> int:
        """Return the map's width."""
        return int(self.blocked.shape[1])


@dataclass(frozen=True)
class Scenario:
    """One line of a .scen file; ``index`` counts its scenarios from 0, in the file's order."""

    index: int
    bucket: int
    map_name: str
    width: int
    height: int
    start: Cell  # (row, column), from the file's (x, y)
    goal: Cell
    optimal_length: float
    line: int


def _read_text(path: str) -> str:
    try:
        with open(path, 'rb') as stream:
            raw = stream.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise BenchmarkFileError(f'cannot read: {error.strerror}', path) from None
    if len(raw) > MAX_FILE_BYTES:
        raise BenchmarkFileError(f'larger than {MAX_FILE_BYTES} bytes', path)
    try:
        return raw.decode('ascii')
    except UnicodeDecodeError as error:
        line = raw[:error.start].count(b'\n') + 1
        raise BenchmarkFileError('a byte that is not ASCII', path, line) from None


def _count(text: str, what: str, source: str, line: int) -> int:
    if not text.isdigit() or int(text) < 1:
        raise BenchmarkFileError(f'{what} must be a whole number at least 1', source, line)
    return int(text)


def parse_map(text: str, source: str = '<map>') -> OctileMap:
    """Read a .map file's text; raise BenchmarkFileError naming the line and the reason."""
    lines = text.splitlines()
    header = {}
    for number, key in enumerate(HEADER_KEYS + ('map',), start=1):
        if number > len(lines):
            raise BenchmarkFileError(f"truncated: the header has no '{key}' line", source, number)
        words = lines[number - 1].split()
        if not words or words[0] != key or len(words) != (1 if key == 'map' else 2):
            expected = 'map' if key == 'map' else f'{key} VALUE'
            raise BenchmarkFileError(f"expected the header line '{expected}'", source, number)
        if key != 'map':
            header[key] = words[1]
    if header['type'] != 'octile':
        raise BenchmarkFileError("the type must be 'octile'", source, 1)
    height = _count(header['height'], 'the height', source, 2)
    width = _count(header['width'], 'the width', source, 3)
    first = len(HEADER_KEYS) + 1
    rows = lines[first:first + height]
    if len(rows) < height:
        raise BenchmarkFileError(f'truncated: {len(rows)} of {height} map rows',
                                 source, first + len(rows) + 1)
    extra = [number for number, row in enumerate(lines[first + height:], first + height + 1)
             if row.strip()]
    if extra:
        raise BenchmarkFileError(f'more than the {height} map rows of the header', source,
                                 extra[0])
    blocked = np.empty((height, width), dtype=np.bool_)
    for row, letters in enumerate(rows):
        number = first + row + 1
        letters = letters.rstrip('\r')
        if len(letters) != width:
            raise BenchmarkFileError(f'{len(letters)} cells where the width is {width}',
                                     source, number)
        codes = np.frombuffer(letters.encode('ascii'), dtype=np.uint8)
        known = np.isin(codes, np.frombuffer(TERRAIN.encode(), dtype=np.uint8))
        if not known.all():
            column = int(np.argmin(known))
            raise BenchmarkFileError(f'column {column + 1}: not a terrain letter '
                                     f'({" ".join(TERRAIN)})', source, number)
        blocked[row] = np.isin(codes, np.frombuffer(BLOCKED_TERRAIN.encode(), dtype=np.uint8))
    return OctileMap(blocked, os.path.basename(source))


def load_map(path: str) -> OctileMap:
    """Read a .map file (BenchmarkFileError names its line and the reason)."""
    return parse_map(_read_text(path), path)


def _number(text: str, what: str, source: str, line: int) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value < 0:
        raise BenchmarkFileError(f'{what} must be a finite number at least 0', source, line)
    return value


def _whole(text: str, what: str, source: str, line: int) -> int:
    if not text.isdigit():
        raise BenchmarkFileError(f'{what} must be a whole number at least 0', source, line)
    return int(text)


def parse_scen(text: str, source: str = '<scen>') -> List[Scenario]:
    """Read a .scen file's text: every scenario, in order (BenchmarkFileError: line, reason)."""
    scenarios: List[Scenario] = []
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        words = line.split()
        if number == 1 and words[0] == 'version':
            if len(words) != 2 or words[1] not in ('1', '1.0'):
                raise BenchmarkFileError("only 'version 1' is read", source, number)
            continue
        # The map's name may hold spaces: the eight numbers are the last fields.
        fields = line.split('\t') if '\t' in line else words
        fields = [field.strip() for field in fields if field.strip()]
        if len(fields) < SCEN_FIELDS:
            raise BenchmarkFileError(f'truncated: {len(fields)} of the {SCEN_FIELDS} fields '
                                     '(bucket, map, width, height, start x, start y, goal x, '
                                     'goal y, optimal length)', source, number)
        if len(fields) > SCEN_FIELDS and '\t' in line:
            raise BenchmarkFileError(f'{len(fields)} fields where a scenario has '
                                     f'{SCEN_FIELDS}', source, number)
        bucket = _whole(fields[0], 'the bucket', source, number)
        map_name = ' '.join(fields[1:len(fields) - 7])
        width, height, start_x, start_y, goal_x, goal_y = (
            _whole(value, what, source, number) for value, what in zip(
                fields[-7:-1], ('the width', 'the height', 'start x', 'start y', 'goal x',
                                'goal y')))
        optimal = _number(fields[-1], 'the optimal length', source, number)
        for what, x, y in (('start', start_x, start_y), ('goal', goal_x, goal_y)):
            if x >= width or y >= height:
                raise BenchmarkFileError(f'the {what} ({x}, {y}) is outside the {width} x '
                                         f'{height} map', source, number)
        scenarios.append(Scenario(len(scenarios), bucket, map_name, width, height,
                                  (start_y, start_x), (goal_y, goal_x), optimal, number))
    return scenarios


def load_scen(path: str) -> List[Scenario]:
    """Read a .scen file (BenchmarkFileError names its line and the reason)."""
    return parse_scen(_read_text(path), path)


def scen_map_path(scen_path: str, scenarios: List[Scenario],
                  map_path: Optional[str] = None) -> str:
    """
    Return the .map a .scen file plans on: ``map_path`` when given, else the one beside it.

    Beside it is the scenarios' map name taken from the .scen file's folder, or, when the name
    holds folders that do not exist here, its file name there.
    """
    if map_path:
        return map_path
    names = sorted({scenario.map_name for scenario in scenarios})
    if len(names) != 1:
        raise BenchmarkFileError(f'{len(names)} maps named where one is read; give --map',
                                 scen_path)
    folder = os.path.dirname(scen_path)
    for candidate in (os.path.join(folder, names[0]),
                      os.path.join(folder, os.path.basename(names[0]))):
        if os.path.isfile(candidate):
            return candidate
    raise BenchmarkFileError('its map is not beside it; give --map', scen_path)


def scenario_grid(octile_map: OctileMap, scenario: Scenario, source: str = '<scen>') -> Grid:
    """Return the grid of one scenario on its map; BenchmarkFileError when they disagree."""
    if (scenario.width, scenario.height) != (octile_map.cols, octile_map.rows):
        raise BenchmarkFileError(
            f'the scenario is for a {scenario.width} x {scenario.height} map, the map is '
            f'{octile_map.cols} x {octile_map.rows}', source, scenario.line)
    for what, cell in (('start', scenario.start), ('goal', scenario.goal)):
        if octile_map.blocked[cell]:
            raise BenchmarkFileError(f'the {what} (x {cell[1]}, y {cell[0]}) is on a blocked '
                                     'cell', source, scenario.line)
    return Grid(octile_map.blocked, scenario.start, scenario.goal,
                f'{octile_map.name}#{scenario.index}')


def is_optimal(length: Optional[float], optimal_length: float) -> bool:
    """Say whether a path's length is the optimum within the benchmark's 1e-4 (relative)."""
    if length is None:
        return False
    return abs(length - optimal_length) <= OPTIMAL_TOLERANCE * max(1.0, optimal_length)


def write_map(path: str, blocked: np.ndarray) -> None:
    """Write ``blocked`` (row 0 the top) as a .map file: '@' blocked, '.' free."""
    rows = ['type octile', f'height {blocked.shape[0]}', f'width {blocked.shape[1]}', 'map']
    rows += [''.join('@' if cell else '.' for cell in row) for row in blocked]
    with open(path, 'w', encoding='ascii') as out:
        out.write('\n'.join(rows) + '\n')


def write_scen(path: str, map_name: str, shape: Tuple[int, int],
               scenarios: List[Tuple[int, Cell, Cell, float]]) -> None:
    """Write scenarios (bucket, start, goal, optimal length; cells (row, column)) as .scen."""
    height, width = shape
    lines = ['version 1']
    lines += [f'{bucket}\t{map_name}\t{width}\t{height}\t{start[1]}\t{start[0]}\t{goal[1]}\t'
              f'{goal[0]}\t{optimal:.8f}' for bucket, start, goal, optimal in scenarios]
    with open(path, 'w', encoding='ascii') as out:
        out.write('\n'.join(lines) + '\n')
