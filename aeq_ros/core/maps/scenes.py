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
The paper's scene files: parse, load and draw them (``#`` occupied, ``.`` free, ``S``, ``G``).

Cells are ``(row, column)`` with row 0 the top row, as the file draws it.
"""

import os
from typing import List, Optional

from aeq_ros.core.files import read_named_file, UnreadableFile
from aeq_ros.core.maps.endpoints import endpoints_grid, PlanError
from aeq_ros.core.maps.generators import generate, is_generated
from aeq_ros.core.maps.grid import Cell, Grid, SceneError
import numpy as np

SCENE_OCCUPIED = '#'
SCENE_FREE = '.'
SCENE_START = 'S'
SCENE_GOAL = 'G'
# The source tree's scenes (a venv's editable install); an installed package has them in share/.
SCENES_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, os.pardir,
                          os.pardir, 'msg_configs', 'scenes')


def parse_scene(text: str, source: str = '<scene>') -> Grid:
    """
    Read a scene drawn with ``#`` occupied, ``.`` free, ``S`` start and ``G`` goal.

    Trailing blank lines are ignored. Raises :class:`SceneError` naming the problem and the line.
    """
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise SceneError('the scene is empty (no rows)', source)
    width = len(lines[0].rstrip())
    blocked = np.zeros((len(lines), width), dtype=np.bool_)
    found = {SCENE_START: [], SCENE_GOAL: []}
    allowed = {SCENE_OCCUPIED, SCENE_FREE, SCENE_START, SCENE_GOAL}
    for row, raw in enumerate(lines):
        line = raw.rstrip()
        if len(line) != width:
            raise SceneError('ragged rows: its rows are not all as wide as the first', source)
        for col, char in enumerate(line):
            if char not in allowed:
                raise SceneError('a scene holds only # . S G (and spaces at the ends of rows); '
                                 'this holds other characters', source)
            if char in found:
                found[char].append((row, col))
            blocked[row, col] = char == SCENE_OCCUPIED
    for char, what in ((SCENE_START, 'start'), (SCENE_GOAL, 'goal')):
        if not found[char]:
            raise SceneError(f'no {what} ({char}) in the scene', source)
        if len(found[char]) > 1:
            raise SceneError(f'more than one {what} ({char})', source)
    grid = Grid(blocked, found[SCENE_START][0], found[SCENE_GOAL][0], source)
    check_endpoints(grid, source)
    return grid


def check_endpoints(grid: Grid, source: str = '<grid>') -> None:
    """Raise :class:`SceneError` unless start and goal are free cells joined by a free path."""
    try:
        endpoints_grid(grid.blocked, grid.start, grid.goal,
                       places=[describe_cell(grid.start), describe_cell(grid.goal)],
                       blocked_means='on an obstacle')
    except PlanError as error:
        raise SceneError(str(error), source,
                         None if error.cell is None else error.cell[0] + 1) from None


def describe_cell(cell: Cell) -> str:
    """Describe a cell as a person counts it in a scene file: line and column from 1."""
    return f'(line {cell[0] + 1}, column {cell[1] + 1})'


def builtin_scene_names() -> List[str]:
    """Names of the scenes shipped in ``msg_configs/scenes`` (``scene1``, ``scene2``)."""
    return sorted(name[:-4] for name in os.listdir(scenes_dir()) if name.endswith('.txt'))


def scenes_dir() -> str:
    """Folder of the shipped scene files: the source tree's, or the installed share folder's."""
    if os.path.isdir(SCENES_DIR):
        return SCENES_DIR
    try:
        from ament_index_python.packages import get_package_share_directory
        return os.path.join(get_package_share_directory('aeq_ros'), 'msg_configs', 'scenes')
    except (ImportError, LookupError, OSError):
        import sys
        return os.path.join(sys.prefix, 'share', 'aeq_ros', 'msg_configs', 'scenes')


def builtin_scene_path(name: str) -> Optional[str]:
    """Return the shipped file of the built-in scene ``name``; None when it names no such scene."""
    builtin = os.path.join(scenes_dir(), name + '.txt')
    if os.sep not in name and os.path.isfile(builtin) and not os.path.lexists(name):
        return builtin
    return None


def load_scene(name_or_path: str) -> Grid:
    """Load a built-in scene (``scene1``), a generated map (``random:``, ``maze:``) or a file."""
    if is_generated(name_or_path):
        return generate(name_or_path)
    path = builtin_scene_path(name_or_path) or name_or_path
    # Missing or unreadable alike: a refusal does not say whether a file is there.
    try:
        text = read_named_file(path, 'a scene').decode('utf-8')
    except (UnreadableFile, UnicodeDecodeError):
        known = ', '.join(builtin_scene_names())
        raise SceneError(f'cannot be read as a scene: no built-in scene of that name (built-in: '
                         f'{known}) and no readable scene file (UTF-8 text) there',
                         name_or_path) from None
    grid = parse_scene(text, name_or_path)
    return Grid(grid.blocked, grid.start, grid.goal, os.path.basename(name_or_path))


def scene_text(grid: Grid) -> str:
    """Draw a grid as a scene file (the inverse of :func:`parse_scene`)."""
    chars = np.where(grid.blocked, SCENE_OCCUPIED, SCENE_FREE).astype('<U1')
    chars[grid.start] = SCENE_START
    chars[grid.goal] = SCENE_GOAL
    return '\n'.join(''.join(row) for row in chars) + '\n'


def draw_path(grid: Grid, path: Optional[List[Cell]]) -> str:
    """Draw a grid as a scene file does, with the path's cells as ``*`` between S and G."""
    chars = np.where(grid.blocked, SCENE_OCCUPIED, SCENE_FREE).astype('<U1')
    for cell in path or []:
        chars[cell] = '*'
    chars[grid.start], chars[grid.goal] = SCENE_START, SCENE_GOAL
    return '\n'.join(''.join(row) for row in chars)
