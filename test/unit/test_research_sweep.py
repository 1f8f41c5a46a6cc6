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


"""A sweep in this process: its tasks, records, results file, resume and summary."""

import json
import os

from aeq_ros.core.maps.movingai import is_optimal
from aeq_ros.experiment import main as experiment_main
from aeq_ros.research.command import sweep
from aeq_ros.research.results import ResultsFile, summarize
from aeq_ros.research.tasks import make_tasks, parse_buckets, TIMING_FIELDS
from conftest import TEST_DATA
import pytest

SCEN = os.path.join(TEST_DATA, 'movingai', 'terrain.scen')


def lines_of(path):
    with open(path, encoding='utf-8') as stream:
        return [json.loads(line) for line in stream]


def without_timings(records):
    return sorted((tuple(sorted((name, str(value)) for name, value in record.items()
                                if name not in TIMING_FIELDS)) for record in records))


def test_buckets_and_scenarios_choose_the_tasks():
    assert parse_buckets('1-2') == (1, 2) and parse_buckets('3') == (3, 3)
    with pytest.raises(ValueError, match='A-B'):
        parse_buckets('2-1')
    tasks = make_tasks([SCEN], ['go_explore', 'qlearning'], range(2), {}, buckets=(1, 2),
                       per_bucket=1)
    assert [(task.scenario.index, task.algorithm, task.seed) for task in tasks] == [
        (1, 'go_explore', 0), (1, 'go_explore', 1), (1, 'qlearning', 0), (1, 'qlearning', 1),
        (3, 'go_explore', 0), (3, 'go_explore', 1), (3, 'qlearning', 0), (3, 'qlearning', 1)]
    # The benchmark's moves for go_explore, the paper's four for Q-learning.
    assert dict(tasks[0].settings)['connectivity'] == 8
    assert dict(tasks[2].settings)['connectivity'] == 4
    assert len({task.key for task in tasks}) == len(tasks)


def test_a_serial_sweep_records_every_run_and_go_explore_is_optimal(tmp_path):
    results_path = str(tmp_path / 'runs.jsonl')
    tasks = make_tasks([SCEN], ['go_explore'], range(2), {}, check_optimum=True)
    records = sweep(tasks, ResultsFile(results_path), workers=0)
    assert [record['key'] for record in records] == [task.key for task in tasks]
    for record in records:
        assert record['success'] and record['optimal'] and record['optimum_agrees']
        assert is_optimal(record['least_cost_length'], record['optimal_length'])
        for name in ('map', 'scenario', 'bucket', 'algorithm', 'seed', 'optimal_length',
                     'path_length', 'setup_s', 'run_time_s', 'env_steps'):
            assert name in record
        assert 'convergence_time_s' not in record  # no replay unless asked
    start_is_goal = [record for record in records if record['scenario'] == 0]
    assert all(record['path_length'] == 0.0 and record['env_steps'] == 0
               for record in start_is_goal)
    assert without_timings(lines_of(results_path)) == without_timings(records)
    rows = summarize(records)
    assert [(row['bucket'], row['runs'], row['optimal']) for row in rows] == \
        [(0, 2, 2), (1, 4, 4), (2, 4, 4)]


def test_the_same_seed_gives_the_same_records(tmp_path):
    tasks = make_tasks([SCEN], ['qlearning', 'go_explore'], [3], {'episodes': 50})
    first = sweep(tasks, ResultsFile(None), workers=1)
    second = sweep(tasks, ResultsFile(None), workers=1)
    assert without_timings(first) == without_timings(second)


def test_a_resumed_sweep_runs_only_what_is_missing(tmp_path):
    results_path = str(tmp_path / 'runs.jsonl')
    tasks = make_tasks([SCEN], ['go_explore'], range(2), {})
    sweep(tasks[:3], ResultsFile(results_path), workers=0)
    with open(results_path, 'a', encoding='utf-8') as out:
        out.write('{"key": "cut short')  # a line cut by a kill: dropped on reading
    ran = []
    records = sweep(tasks, ResultsFile(results_path), workers=0, on_record=ran.append)
    assert sorted(record['key'] for record in ran) == sorted(task.key for task in tasks[3:])
    keys = [record['key'] for record in lines_of(results_path)]
    assert sorted(keys) == sorted(task.key for task in tasks) == sorted(
        record['key'] for record in records)
    again = []
    sweep(tasks, ResultsFile(results_path), workers=0, on_record=again.append)
    assert again == [] and len(lines_of(results_path)) == len(tasks)
    # Other settings are other runs.
    other = make_tasks([SCEN], ['go_explore'], range(2), {'episodes': 40})
    assert not {task.key for task in other} & {task.key for task in tasks}


def test_the_command_sweeps_resumes_and_summarizes(tmp_path, run_main):
    results_path = str(tmp_path / 'runs.jsonl')
    arguments = ('--scen', os.path.dirname(SCEN), '--buckets', '1-2', '--scenarios', '1',
                 '--seeds', '2', '--workers', '0', '--results', results_path)
    done = run_main(experiment_main, *arguments)
    assert done.returncode == 0, done.stderr
    assert '4 runs (2 scenarios x 1 algorithms x 2 seeds); 0 already in' in done.stdout
    # Without --algorithms: the real-maps preset's learner (msg_configs/learner_real_maps.yaml).
    assert '| terrain.map | 1 | goal_tree | 2 | 2 | 2/2 |' in done.stdout
    again = run_main(experiment_main, *arguments)
    assert '4 already in' in again.stdout and '0 to run' in again.stdout
    assert len(lines_of(results_path)) == 4


def test_the_command_refuses_bad_files_and_options(tmp_path, run_main):
    bad = tmp_path / 'bad.scen'
    bad.write_text('version 1\n0\tterrain.map\t7\t5\t0\n')
    refused = run_main(experiment_main, '--scen', str(bad), '--workers', '0')
    assert refused.returncode == 2 and 'bad.scen:2: truncated' in refused.stderr
    missing_map = tmp_path / 'alone.scen'
    missing_map.write_text('0\tnowhere.map\t7\t5\t0\t0\t1\t0\t1\n')
    refused = run_main(experiment_main, '--scen', str(missing_map), '--workers', '0')
    assert refused.returncode == 2 and 'give --map' in refused.stderr
    refused = run_main(experiment_main, '--scen', SCEN, '--buckets', 'x')
    assert refused.returncode == 2 and '--buckets' in refused.stderr
    refused = run_main(experiment_main, '--scen', SCEN, '--workers', '0', '--results',
                       str(tmp_path / 'no' / 'such' / 'folder.jsonl'))
    assert refused.returncode == 2 and 'cannot write' in refused.stderr
    refused = run_main(experiment_main, '--scen', SCEN, '--algorithms', 'nope')
    assert refused.returncode == 2 and 'unknown algorithm nope' in refused.stderr
