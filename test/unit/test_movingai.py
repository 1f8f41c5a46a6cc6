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


"""The Moving AI readers on hand-written files, and their optimal lengths against two searches."""

import heapq
import math
import os

from aeq_ros.core.maps.grid import Grid, SceneError
from aeq_ros.core.maps.map_source import BENCHMARK_MAP, load_source, source_kind
from aeq_ros.core.maps.movingai import (BenchmarkFileError, is_optimal, load_map, load_scen,
                                        parse_map, parse_scen, scen_map_path, scenario_grid,
                                        write_map, write_scen)
from aeq_ros.core.maps.search import least_cost_path
from conftest import TEST_DATA
import numpy as np
import pytest

FOLDER = os.path.join(TEST_DATA, 'movingai')
TERRAIN_MAP = os.path.join(FOLDER, 'terrain.map')
TERRAIN_SCEN = os.path.join(FOLDER, 'terrain.scen')
HEADER = 'type octile\nheight 2\nwidth 3\nmap\n'


def octile_dijkstra(blocked, start, goal):
    """Return the octile least cost by a Dijkstra of the test's own (no corner cutting)."""
    rows, cols = blocked.shape
    best = {start: 0.0}
    queue = [(0.0, start)]
    while queue:
        cost, (row, col) = heapq.heappop(queue)
        if (row, col) == goal:
            return cost
        if cost > best[(row, col)]:
            continue
        for d_row in (-1, 0, 1):
            for d_col in (-1, 0, 1):
                row2, col2 = row + d_row, col + d_col
                if (d_row, d_col) == (0, 0) or not (0 <= row2 < rows and 0 <= col2 < cols):
                    continue
                if blocked[row2, col2]:
                    continue
                if d_row and d_col and (blocked[row, col2] or blocked[row2, col]):
                    continue
                step = math.sqrt(2.0) if d_row and d_col else 1.0
                if cost + step < best.get((row2, col2), math.inf):
                    best[(row2, col2)] = cost + step
                    heapq.heappush(queue, (cost + step, (row2, col2)))
    return None


def test_every_terrain_letter_is_read_as_the_format_says():
    octile = load_map(TERRAIN_MAP)
    assert (octile.rows, octile.cols) == (5, 7)
    # '.', 'G', 'S' free; '@', 'O', 'T', 'W' blocked; row 0 the file's first map line.
    assert not octile.blocked[0, 0] and not octile.blocked[0, 1] and not octile.blocked[0, 3]
    assert octile.blocked[0, 4] and octile.blocked[1, 2] and octile.blocked[1, 4]
    assert octile.blocked[2, 0] and octile.blocked[3, 3]
    assert not octile.blocked[4, 0] and not octile.blocked[4, 6]
    assert int(octile.blocked.sum()) == 5


def test_scenarios_are_read_as_the_file_gives_them():
    scenarios = load_scen(TERRAIN_SCEN)
    assert [scenario.bucket for scenario in scenarios] == [0, 1, 1, 2, 2]
    # x is the column, y the row from the top: (row, column) = (y, x), no flip.
    assert scenarios[2].start == (0, 6) and scenarios[2].goal == (4, 0)
    assert scenarios[0].start == scenarios[0].goal == (0, 0)
    assert scenarios[1].map_name == 'terrain.map' and scenarios[1].line == 3
    assert scen_map_path(TERRAIN_SCEN, scenarios) == TERRAIN_MAP


def test_the_version_line_may_be_absent_and_a_map_name_may_hold_spaces():
    with_version = parse_scen('version 1\n0\tmy map.map\t3\t2\t0\t0\t2\t1\t2.41421356\n')
    without = parse_scen('0\tmy map.map\t3\t2\t0\t0\t2\t1\t2.41421356\n')
    assert len(with_version) == 1 and with_version[0].line == 2
    assert [(s.map_name, s.start, s.goal) for s in without] == \
        [(s.map_name, s.start, s.goal) for s in with_version] == [('my map.map', (0, 0), (1, 2))]


def test_coordinates_at_the_borders_are_inside_and_one_past_is_refused():
    corner = parse_scen('0\tm.map\t3\t2\t2\t1\t0\t0\t2.41421356\n')[0]
    assert corner.start == (1, 2)
    with pytest.raises(BenchmarkFileError) as raised:
        parse_scen('version 1\n0\tm.map\t3\t2\t3\t1\t0\t0\t1\n', 'x.scen')
    assert raised.value.line == 2 and 'outside the 3 x 2 map' in str(raised.value)
    with pytest.raises(BenchmarkFileError):
        parse_scen('0\tm.map\t3\t2\t0\t2\t0\t0\t1\n')


@pytest.mark.parametrize('text, line, reason', [
    ('height 2\nwidth 3\nmap\n...\n...\n', 1, "'type VALUE'"),
    ('type octile\nwidth 3\nmap\n...\n...\n', 2, "'height VALUE'"),
    ('type octile\nheight 2\nwidth 3\n...\n...\n', 4, "'map'"),
    ('type grid\nheight 2\nwidth 3\nmap\n...\n...\n', 1, "'octile'"),
    ('type octile\nheight 2\n', 3, 'truncated'),
    (HEADER + '...\n', 6, 'truncated: 1 of 2 map rows'),
    (HEADER + '...\n..\n', 6, '2 cells where the width is 3'),
    (HEADER + '...\n.x.\n', 6, 'column 2: not a terrain letter'),
    (HEADER + '...\n...\n...\n', 7, 'more than the 2 map rows'),
    ('type octile\nheight -1\nwidth 3\nmap\n', 2, 'height must be'),
])
def test_a_wrong_or_truncated_map_is_refused_with_the_line_and_the_reason(text, line, reason):
    with pytest.raises(BenchmarkFileError) as raised:
        parse_map(text, 'bad.map')
    assert raised.value.line == line and reason in raised.value.reason
    assert isinstance(raised.value, SceneError) and 'bad.map' in str(raised.value)


def test_a_refusal_quotes_nothing_of_the_file():
    with pytest.raises(BenchmarkFileError) as raised:
        parse_map(HEADER + '...\n.SECRETWORD\n', 'bad.map')
    assert 'SECRET' not in str(raised.value)
    with pytest.raises(BenchmarkFileError) as raised:
        parse_scen('0\tSECRET.map\t3\t2\t0\n', 'bad.scen')
    assert 'SECRET' not in str(raised.value) and raised.value.line == 1


@pytest.mark.parametrize('text, line, reason', [
    ('version 1\n0\tm.map\t3\t2\t0\t0\t2\n', 2, 'truncated: 7 of the 9 fields'),
    ('version 2\n', 1, "only 'version 1'"),
    ('0\tm.map\t3\t2\t0\t0\t2\t1\tfar\n', 1, 'optimal length must be'),
    ('0\tm.map\t3\t2\t0\t-1\t2\t1\t1\n', 1, 'start y must be'),
    ('0\tm.map\t3\t2\t0\t0\t2\t1\t1\t9\n', 1, '10 fields'),
])
def test_a_wrong_or_truncated_scen_is_refused_with_the_line_and_the_reason(text, line, reason):
    with pytest.raises(BenchmarkFileError) as raised:
        parse_scen(text, 'bad.scen')
    assert raised.value.line == line and reason in raised.value.reason


def test_a_scenario_that_disagrees_with_its_map_is_refused():
    octile = load_map(TERRAIN_MAP)
    on_wall = parse_scen('0\tterrain.map\t7\t5\t4\t0\t0\t0\t4\n')[0]
    with pytest.raises(BenchmarkFileError, match='start .* blocked cell'):
        scenario_grid(octile, on_wall)
    other_size = parse_scen('0\tterrain.map\t8\t5\t0\t0\t1\t0\t1\n')[0]
    with pytest.raises(BenchmarkFileError, match='8 x 5 map, the map is 7 x 5'):
        scenario_grid(octile, other_size)


def test_start_equal_to_goal_has_length_zero():
    octile = load_map(TERRAIN_MAP)
    grid = scenario_grid(octile, load_scen(TERRAIN_SCEN)[0])
    assert grid.start == grid.goal and least_cost_path(grid, 8)[0] == 0.0
    assert is_optimal(0.0, 0.0) and not is_optimal(1.0, 0.0) and not is_optimal(None, 0.0)


def test_the_files_optimal_lengths_equal_the_project_search_and_an_independent_dijkstra():
    octile = load_map(TERRAIN_MAP)
    for scenario in load_scen(TERRAIN_SCEN):
        grid = scenario_grid(octile, scenario)
        project = least_cost_path(grid, 8)[0]
        own = octile_dijkstra(octile.blocked, scenario.start, scenario.goal)
        assert is_optimal(project, scenario.optimal_length), scenario
        assert is_optimal(own, scenario.optimal_length), scenario


def test_written_files_read_back_and_agree_on_random_maps(tmp_path):
    rng = np.random.default_rng(5)
    for trial in range(5):
        blocked = rng.random((12, 17)) < 0.3
        free = np.argwhere(~blocked)
        pairs = []
        for _ in range(6):
            start, goal = (tuple(int(v) for v in free[rng.integers(len(free))])
                           for _ in range(2))
            own = octile_dijkstra(blocked, start, goal)
            if own is not None:
                pairs.append((int(own // 4), start, goal, own))
        write_map(str(tmp_path / f'r{trial}.map'), blocked)
        write_scen(str(tmp_path / f'r{trial}.scen'), f'r{trial}.map', blocked.shape, pairs)
        octile = load_map(str(tmp_path / f'r{trial}.map'))
        assert np.array_equal(octile.blocked, blocked)
        for scenario in load_scen(str(tmp_path / f'r{trial}.scen')):
            found = least_cost_path(scenario_grid(octile, scenario), 8)
            assert is_optimal(found[0], scenario.optimal_length)


def test_a_benchmark_map_is_a_map_source_of_its_own():
    assert source_kind('maps/arena.map') == source_kind('ARENA.MAP') == BENCHMARK_MAP
    source = load_source(TERRAIN_MAP)
    assert source.kind == BENCHMARK_MAP and source.grid is None
    assert source.data.resolution == 1.0 and source.data.origin == (0.0, 0.0, 0.0)
    # A map file's values: the bottom row first, blocked 100.
    assert np.array_equal(source.data.values == 100, source.octile.blocked[::-1])
    with pytest.raises(SceneError, match='more than 10'):
        load_source(TERRAIN_MAP, max_cells=10)
    assert isinstance(Grid(source.octile.blocked, (0, 0), (4, 6)), Grid)
