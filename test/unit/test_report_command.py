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

"""The report command: every file written, in an order that does not depend on the workers."""

import json
import os
import random

from aeq_ros import report
from aeq_ros.report import command, real_map_plans
from aeq_ros.report.variants import MAIN_VARIANTS, RECONVERGENCE_MAPS, SCENES

RUN_KEYS = {'algorithm', 'seed', 'converged', 'convergence_episode', 'convergence_time_s',
            'run_time_s', 'env_steps', 'path_length', 'turns', 'path'}


def test_report_command_writes_every_file(tmp_path, capsys):
    out = tmp_path / 'results'
    assert report.main(['--seeds', '2', '--out', str(out), '--no-scaling', '--no-tuning',
                        '--no-real-maps', '--no-benchmark', '--jobs', '1']) == 0
    printed = capsys.readouterr().out
    assert 'main scene1 aeq: 2 runs' in printed and 'wrote' in printed
    names = set(os.listdir(out))
    assert {'table.md', 'README.md', 'results.json', 'paths_scene1.png', 'paths_scene2.png',
            'curves_scene1.png', 'curves_scene2.png', 'schedules.png'} <= names
    for name in names:
        assert os.path.getsize(out / name) > 0
    with open(out / 'results.json', encoding='utf-8') as source:
        document = json.load(source)
    main_docs = [doc for doc in document['documents'] if doc['section'] == 'main']
    assert [(doc['scene'], doc['variant']) for doc in main_docs] == [
        (scene, name) for scene in SCENES for name in MAIN_VARIANTS]
    for doc in document['documents']:
        assert {'scene', 'optimal_length', 'runs'} <= set(doc)
        assert len(doc['runs']) == 2
        for run in doc['runs']:
            assert RUN_KEYS <= set(run)
    assert {doc['start'] for doc in document['documents']
            if doc['section'] == 'reconvergence'} == {'cold', 'warm', 'warm_greedy'}
    table = (out / 'table.md').read_text()
    for heading in ("## The paper's Table 1 beside ours", '## Rank tests',
                    "## The paper's claims, here", '## Beyond the paper',
                    '## Warm against cold'):
        assert heading in table
    assert all(f'{number}. **' in table for number in range(1, 5))
    assert '![paths_scene1.png](paths_scene1.png)' in (out / 'README.md').read_text()


def test_results_are_put_in_a_fixed_order():
    main = [{'kind': 'main', 'scene': scene, 'variant': name}
            for scene in SCENES for name in MAIN_VARIANTS]
    reconverge = [{'kind': 'reconverge', 'scene': key, 'variant': name}
                  for key in RECONVERGENCE_MAPS for name in ('aeq', 'dyna_fast')]
    tune = [{'kind': 'tune', 'scene': scene, 'setting': setting}
            for setting in ((1, 0.5, 1), (1, 0.5, 2), (2, 0.75, 1)) for scene in SCENES]
    shuffled = {'main': main[::-1], 'reconverge': reconverge[::-1], 'tune': list(tune),
                'scale': [], 'qstar': [], 'real': [],
                'plans': [{'kind': 'plans', 'scene': name}
                          for name in reversed(real_map_plans.map_names())]}
    random.Random(3).shuffle(shuffled['tune'])
    command.in_fixed_order(shuffled)
    assert shuffled['main'] == main and shuffled['reconverge'] == reconverge
    assert shuffled['tune'] == tune
    assert [r['scene'] for r in shuffled['plans']] == real_map_plans.map_names()


def test_the_real_maps_blocks_include_both_plans_of_every_map_unless_skipped():
    tasks = command.build_tasks(command.parse_args(['--no-scaling', '--no-tuning']))
    assert [task for task in tasks if task[0] == 'plans'] == [
        ('plans', name) for name in real_map_plans.map_names()]
    skipped = command.build_tasks(command.parse_args(['--no-real-maps']))
    assert not [task for task in skipped if task[0] in ('plans', 'real')]
