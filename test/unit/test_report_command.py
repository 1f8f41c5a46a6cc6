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
The report command: its blocks in an order that does not depend on the workers.

The whole command, end to end, is test/system/test_report_end_to_end.py.
"""

import random

from aeq_ros.report import command, real_map_plans
from aeq_ros.report.variants import MAIN_VARIANTS, RECONVERGENCE_MAPS, SCENES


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


def test_report_refuses_a_folder_of_the_users_and_replaces_its_own(tmp_path, capsys):
    users = tmp_path / 'mine'
    users.mkdir()
    (users / 'README.md').write_text('my notes')
    outside = tmp_path / 'outside.md'
    outside.write_text('mine')
    os.symlink(outside, users / 'table.md')
    quick = ['--seeds', '1', '--no-scaling', '--no-tuning', '--no-real-maps', '--jobs', '1']
    assert report.main(quick + ['--out', str(users)]) == 2
    assert 'did not make' in capsys.readouterr().err
    assert (users / 'README.md').read_text() == 'my notes' and outside.read_text() == 'mine'
    out = tmp_path / 'results'
    assert report.main(quick + ['--out', str(out)]) == 0
    (out / 'schedules.png').rename(out / 'old_picture.png')  # a picture of an older report
    seal = (out / '.aeq_ros-output').read_text().replace('schedules.png', 'old_picture.png')
    (out / '.aeq_ros-output').write_text(seal)
    assert report.main(quick + ['--out', str(out)]) == 0
    assert not (out / 'old_picture.png').exists() and (out / 'schedules.png').exists()
