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
Where a map comes from, by its name: a scene, a generator spec, a map file or a benchmark map.

The one place that tells them apart: the gridmap node, bringup and the experiment command load
what they are given with :func:`load_source`. A name ending in ``.yaml`` or ``.yml`` is a map
file; one ending in ``.map`` is a benchmark map (core.maps.movingai: 1 cell = 1 unit, planned on 8
moves with no corner cutting, no inflation, radius 0: BENCHMARK_SETTINGS); ``random:``,
``maze:``, ``office:`` and ``aisles:`` are generator specs (core.maps.generators); anything else is
a built-in scene (``scene1``) or a scene file's path.
"""

from dataclasses import dataclass
from typing import List, Optional

from aeq_ros.core.files import outside_folder_problem
from aeq_ros.core.maps.generators import is_generated
from aeq_ros.core.maps.grid import Grid, SceneError
from aeq_ros.core.maps.mapfile import load_map_yaml, MapData, MapFileError
from aeq_ros.core.maps.movingai import CELL_SIZE, load_map, MAP_SUFFIX, OctileMap
from aeq_ros.core.maps.scenes import builtin_scene_path, load_scene
import numpy as np

SCENE = 'scene'
GENERATED = 'generated'
MAP_FILE = 'map file'
MAP_FILE_SUFFIXES = ('.yaml', '.yml')
BENCHMARK_MAP = 'benchmark map'
# How a benchmark map is planned on, as the benchmark's optimal lengths are measured (octile):
# 8 moves, never past a blocked corner, a cell 1 unit, no inflation, no radius.
BENCHMARK_SETTINGS = {'connectivity': 8, 'robot_radius': 0.0, 'inflation_radius': 0.0,
                      'planning_resolution': 0.0}
# What load_source raises: a scene's problem or a map file's, each naming it.
SOURCE_ERRORS = (SceneError, MapFileError)


@dataclass(frozen=True)
class MapSource:
    """A loaded map: a scene's or generated map's cells, or a map file's values."""

    name: str
    kind: str
    grid: Optional[Grid] = None  # SCENE and GENERATED: cells top row first, with S and G
    data: Optional[MapData] = None  # MAP_FILE, BENCHMARK_MAP: values bottom row first, ...
    octile: Optional[OctileMap] = None  # BENCHMARK_MAP: its cells top row first


def source_kind(name: str) -> str:
    """Say what a map's name is: SCENE, GENERATED, MAP_FILE or BENCHMARK_MAP."""
    if is_generated(name):
        return GENERATED
    if name.lower().endswith(MAP_FILE_SUFFIXES):
        return MAP_FILE
    if name.lower().endswith(MAP_SUFFIX):
        return BENCHMARK_MAP
    return SCENE


def named_file(name: str, kind: Optional[str] = None) -> Optional[str]:
    """Return the file a map's name makes load_source read; None for a generator or built-in."""
    kind = kind or source_kind(name)
    if kind == GENERATED or kind == SCENE and builtin_scene_path(name):
        return None
    return name


def run_time_map_problem(name: str, kind: Optional[str], folder: str,
                         setting: str) -> Optional[str]:
    """Say why a map ``setting`` names at run time may not be read: a file outside ``folder``."""
    path = named_file(name, kind)
    return None if path is None else outside_folder_problem(path, folder, setting)


def changed_map_problems(current, candidate, folder: str) -> List[str]:
    """
    Say why the maps a run-time change names may not be read; [] when they may.

    ``current`` and ``candidate`` are settings with ``map_yaml`` and ``scene`` (GridmapConfig):
    each one changed to a file must name one inside ``folder``.
    """
    problems = []
    for setting, kind in (('map_yaml', MAP_FILE), ('scene', None)):
        name = getattr(candidate, setting)
        if name and name != getattr(current, setting):
            problems.append(run_time_map_problem(name, kind, folder, setting))
    return [problem for problem in problems if problem]


def load_source(name: str, max_cells: Optional[int] = None,
                kind: Optional[str] = None) -> MapSource:
    """
    Load a map by its name; ``kind`` (MAP_FILE for a map_yaml setting) overrides the name's.

    ``max_cells`` bounds a map file as the nodes bound it. A benchmark map comes as its cells
    and as a map file's values (blocked 100, free 0; 1 unit a cell, from the origin), which
    the gridmap node publishes as it publishes a map file. Raises one of SOURCE_ERRORS.
    """
    kind = kind or source_kind(name)
    if kind == MAP_FILE:
        return MapSource(name, kind, data=load_map_yaml(name, max_cells))
    if kind == BENCHMARK_MAP:
        octile = load_map(name)
        if max_cells is not None and octile.rows * octile.cols > max_cells:
            raise SceneError(f'{octile.cols} x {octile.rows} cells, more than {max_cells}', name)
        values = np.ascontiguousarray(np.where(octile.blocked[::-1], 100, 0).astype(np.int8))
        values.setflags(write=False)
        return MapSource(name, kind, data=MapData(values, CELL_SIZE, (0.0, 0.0, 0.0), name),
                         octile=octile)
    return MapSource(name, kind, grid=load_scene(name))
