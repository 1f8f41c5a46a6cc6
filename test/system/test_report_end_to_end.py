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

"""The report command end to end (seconds of runs): every file written, every section there."""

import json
import os

from aeq_ros import report
from aeq_ros.report.variants import MAIN_VARIANTS, SCENES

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


def test_report_refuses_a_folder_of_the_users_and_replaces_its_own(tmp_path, capsys):
    users = tmp_path / 'mine'
    users.mkdir()
    (users / 'README.md').write_text('my notes')
    outside = tmp_path / 'outside.md'
    outside.write_text('mine')
    os.symlink(outside, users / 'table.md')
    quick = ['--seeds', '1', '--no-scaling', '--no-tuning', '--no-real-maps', '--no-benchmark',
             '--jobs', '1']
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
