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

"""The report's tables on made-up rows: numbers as they are, rows in a fixed order."""

from aeq_ros.report import tables
from aeq_ros.report.variants import scaling_specs, SCALING_VARIANTS, VARIANTS
from aeq_ros.report.verdicts import Row
from test_report_verdicts import made_row, made_run


def test_number_text_quotes_medians_as_they_are():
    assert tables.number_text(180.5) == '180.5'
    assert tables.number_text(180.0) == '180'
    assert tables.number_text(20833) == '20833'
    assert tables.number_text(1234567.5) == '1234567.5'
    assert tables.number_text(None) == '-'
    assert tables.p_text(0.0314) == 'p = 0.031' and tables.p_text(1e-12) == 'p < 1e-10'


def scaling_rows_for(specs, optimal_of):
    """Rows for every scaling variant on ``specs``: ``optimal_of(spec, name)`` of 4 optimal."""
    return {spec: {name: made_row([10, 20, 30, 41], optimal=optimal_of(spec, name), name=name)
                   for name in SCALING_VARIANTS} for spec in specs}


def test_pick_lines_in_the_fixed_map_order_whatever_the_insertion_order():
    specs = scaling_specs()[:3]
    rows = scaling_rows_for(specs, lambda spec, name: 4 if name == 'sarsa' else 2)
    shuffled = {spec: rows[spec] for spec in reversed(specs)}
    lines = tables.pick_lines(shuffled)
    assert lines == tables.pick_lines(rows)
    assert [line.split(' | ')[0].lstrip('| ') for line in lines[2:]] == specs
    assert all(f'| {VARIANTS["sarsa"].label} | 4/4 | 25 |' in line for line in lines[2:])
    # The runner-up: the first of the listing among the equal ones.
    assert all(f'{VARIANTS["aeq"].label} (2/4, 25)' in line for line in lines[2:])


def test_pick_lines_when_nothing_reaches_the_shortest_path():
    specs = scaling_specs()[:1]
    lines = tables.pick_lines(scaling_rows_for(specs, lambda spec, name: 0))
    assert lines[2] == f'| {specs[0]} | none reaches the shortest path | 0/4 | - | - | - |'


def test_scaling_table_quotes_median_steps_exactly():
    spec = scaling_specs()[0]
    rows = {spec: {name: Row(name, [made_run(5, env_steps=steps, seed=i)
                                    for i, steps in enumerate((100, 201))], 22, 300)
                   for name in SCALING_VARIANTS}}
    lines = tables.scaling_table_lines(rows, {spec: {'0.9': 22, '0.99': None}})
    assert len(lines) == 2 + len(SCALING_VARIANTS)
    assert '| 150.5 |' in lines[2] and '| 22 / loops |' in lines[2]


def test_aim_lines_say_yes_only_when_the_rule_says_so():
    rows = {scene: {'aeq': made_row([90, 90, 90]), 'dyna_aeq': made_row([95, 95, 95]),
                    'dyna_fast': made_row([30, 30, 30]),
                    'aeq_optimistic': made_row([31, 31, 31]),
                    'dyna_admissible': made_row([1, 1, 1], optimal=2)}
            for scene in ('scene1', 'scene2')}
    verdicts = [line.rsplit('|', 2)[1].strip() for line in tables.aim_lines(rows)[2:]]
    assert verdicts == ['no', 'yes', 'no', 'no'] * 2


def test_tuning_table_ranks_as_scored():
    scored = [{'setting': (1, 0.5, 2), 'medians': [6.0, 6.5], 'per_scene': {
        'scene1': {'optimal': 10, 'runs': 10}, 'scene2': {'optimal': 9, 'runs': 10}}}]
    assert tables.tuning_table_lines(scored)[2] == '| 1 | 1 | 0.5 | 2 | 10/10 | 9/10 | 6 | 6.5 |'
