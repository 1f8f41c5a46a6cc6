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

"""Both plans on a small drawn office: measures, yardsticks, rows, results.json, the picture."""

import json

from aeq_ros.core.learning.trainer import travel_costs
from aeq_ros.core.maps.search import least_cost_path
from aeq_ros.report import command, real_map_plans, real_maps
from aeq_ros.report.real_maps_figures import figure_name, figure_plans
import numpy as np
import pytest

SMALL_OFFICE = 'office:300x260:4'  # 15 x 13 m at 0.05 m: rooms, doors, desks


@pytest.fixture(scope='module')
def office():
    return real_map_plans.task_plans(SMALL_OFFICE, seeds=[0, 1])


def test_both_plans_reach_the_goal_each_by_its_yardstick(office):
    assert set(office['plans']) == {'shortest', 'cost_aware'}
    grid = real_maps.load_problem(SMALL_OFFICE).grid
    shortest = office['plans']['shortest'][0]
    aware = office['plans']['cost_aware'][0]
    for run in (shortest, aware):
        assert run['algorithm'] == 'goal_tree' and run['stop_reason'] == \
            'path certain and converged'
        assert tuple(run['path'][0]) == grid.start and tuple(run['path'][-1]) == grid.goal
    steps = np.abs(np.diff(np.array(shortest['path']), axis=0)).sum(axis=1)
    assert set(steps) == {1}  # 4 moves only
    assert shortest['path_length'] == office['shortest_moves']
    aware_steps = np.abs(np.diff(np.array(aware['path']), axis=0)).sum(axis=1)
    assert 2 in set(aware_steps)  # diagonals
    # Dijkstra on the preset's moves and costs, here again by hand: the plan's cost is its.
    preset = real_map_plans.plan_config('cost_aware')
    assert (preset.connectivity, preset.inflation_radius) == (8, 0.55)
    best, path = least_cost_path(grid, 8, travel_costs(grid, preset))
    assert office['least_cost_moves'] == len(path) - 1
    assert aware['path_cost'] == pytest.approx(best * 0.05, abs=1e-6)
    assert office['least_cost_m'] == pytest.approx(best * 0.05, abs=1e-6)
    rows = real_map_plans.rows([office])
    assert [(row['plan'], row['optimal'], row['repeats']) for row in rows] == [
        ('shortest', True, True), ('cost_aware', True, True)]


def test_the_cost_aware_plan_keeps_off_the_walls_for_less_cost(office):
    short, aware = real_map_plans.rows([office])
    assert aware['mean_clearance_m'] > short['mean_clearance_m'] + 0.1
    assert aware['min_clearance_m'] >= short['min_clearance_m']
    key = 'min_clearance_between_ends_m'
    assert aware[key] > short[key] and short[key] >= short['min_clearance_m']
    # Both measured on the preset's costs: the 4-move path is one the preset could have taken.
    assert aware['path_cost'] < short['path_cost']
    assert short['path_cost'] > short['path_length_m']  # it runs through costly cells
    assert aware['path_length_m'] < short['path_length_m']  # diagonals
    sentence = real_map_plans.summary_sentence([office])
    assert sentence.startswith('The cost-aware plan costs what Dijkstra finds on 1 of 1 maps.')
    assert "above the shortest plan's on 1 of 1 maps" in sentence
    assert 'Every seed gave the same plans.' in sentence
    assert "between start and goal is above the shortest plan's on 1 of 1 maps" in sentence


def test_the_rows_results_json_and_table_agree(office, tmp_path):
    results = {kind: [] for kind in command.KINDS}
    results['plans'] = [office]
    command.write_json(str(tmp_path / 'results.json'), results, {})
    documents = json.loads((tmp_path / 'results.json').read_text())['documents']
    assert [(doc['section'], doc['variant']) for doc in documents] == [
        ('real_map_plans', 'shortest'), ('real_map_plans', 'cost_aware')]
    rows = real_map_plans.rows([office])
    for doc, row in zip(documents, rows):
        assert doc['scene'] == SMALL_OFFICE and doc['least_cost_m'] == office['least_cost_m']
        assert doc['optimal_length'] == office[
            'shortest_moves' if row['plan'] == 'shortest' else 'least_cost_moves']
        assert doc['settings']['connectivity'] == (4 if row['plan'] == 'shortest' else 8)
        first = doc['runs'][0]
        for key in ('path_length_m', 'path_cost', 'min_clearance_m', 'mean_clearance_m',
                    'min_clearance_between_ends_m'):
            assert first[key] == row[key]
        assert first['path_length'] == row['moves']
    table = real_map_plans.table_lines([office])
    assert len(table) == 4
    assert table[2].startswith(f'| {SMALL_OFFICE} | 300 x 260 at 0.05 m | 4-connected shortest '
                               f'| {rows[0]["moves"]} | {rows[0]["path_length_m"]:.2f} |')
    assert table[3].endswith(f'| yes (least cost: Dijkstra {office["least_cost_m"]:.3f} m) |')
    lines = real_map_plans.section_lines([office], ['real_map_a.png'], nav2=False)
    assert 'absent here, so only drawn ones' in lines[2]
    assert '![real_map_a.png](real_map_a.png)' in lines


def test_the_maps_without_nav2_and_the_picture(office, tmp_path):
    assert real_map_plans.map_names(str(tmp_path)) == list(real_map_plans.DRAWN_MAPS)
    name = figure_plans(office, str(tmp_path))
    assert name == figure_name(SMALL_OFFICE) == 'real_map_office_300x260_4.png'
    assert (tmp_path / name).stat().st_size > 0


def test_a_map_without_a_plan_is_said_so():
    block = {'scene': 'x', 'rows': 2, 'cols': 2, 'resolution': 1.0, 'shortest_moves': None,
             'least_cost_m': None, 'least_cost_moves': None, 'plans': {plan: [{
                 'path_length': None, 'path': None, 'path_length_m': None, 'path_cost': None,
                 'min_clearance_m': None, 'mean_clearance_m': None, 'run_time_s': 0.1,
                 'min_clearance_between_ends_m': None,
                 'setup_s': 0.0}] for plan in real_map_plans.PLANS}}
    assert [row['optimal'] for row in real_map_plans.rows([block])] == [False, False]
    assert real_map_plans.table_lines([block])[2].endswith(
        '| - | - | - | - | - | 0.1000 | no (shortest: BFS no path) |')
    assert real_map_plans.summary_sentence([block]) == 'No map had both plans.'
