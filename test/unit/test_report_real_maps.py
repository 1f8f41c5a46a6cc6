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

"""The report's real-maps section on small maps: runs that repeat, rows, sentences, pictures."""

from aeq_ros.core.maps.map_saver import save_map
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.report import real_maps
from aeq_ros.report.real_maps_figures import figure_name, figure_real_map
import numpy as np

SMALL = 'random:20x20:0.1:1'


def without_times(result):
    """Drop the measured times of a block, keeping everything that must repeat."""
    kept = {key: value for key, value in result.items() if key not in ('bfs_seconds', 'cpu_s')}
    kept['runs'] = [{key: value for key, value in run.items()
                     if key not in ('run_time_s', 'setup_s', 'convergence_time_s')}
                    for run in result['runs']]
    return kept


def test_sweeping_ends_on_the_shortest_path_and_repeats_exactly():
    first = real_maps.task_real_map(SMALL, 'prioritized_sweeping', [0, 1])
    assert first['optimal_length'] == 38 and (first['rows'], first['cols']) == (20, 20)
    assert first['resolution'] == 1.0 and first['max_env_steps'] is None
    assert [run['path_length'] for run in first['runs']] == [38, 38]
    assert all(run['stop_reason'] == 'path certain and converged' for run in first['runs'])
    assert first['bfs_seconds'] > 0
    assert without_times(real_maps.task_real_map(SMALL, 'prioritized_sweeping', [0, 1])) == \
        without_times(first)


def test_the_other_learners_stop_at_the_step_cap_with_their_presets():
    result = real_maps.task_real_map('maze:31x31:2', 'dyna_fast', [0])
    cap = real_maps.ENV_STEPS_PER_CELL * 31 * 31
    (run,) = result['runs']
    assert result['max_env_steps'] == cap and run['algorithm'] == 'dyna_aeq'
    assert run['stopped_early'] == (run['episodes_trained'] < 300)
    assert run['env_steps'] <= cap + 3 * 31 * 31  # at most one chunk of 3 capped episodes past
    fast = real_maps.config('dyna_fast', 4)
    assert (fast.seed, fast.planning_steps, fast.q_init, fast.T1) == (4, 2, 0.75, 1)
    sweeping = real_maps.config('prioritized_sweeping', 0)
    assert sweeping.derive_from_map and sweeping.max_training_s == 0.0
    preset = real_maps.config('go_explore', 0)
    assert preset.algorithm == 'go_explore' and preset.max_training_s == 0.0
    # Here it looks for the shortest path, as every other row does: 4 moves, no costs.
    assert (preset.connectivity, preset.inflation_radius) == (4, 0.0)
    assert real_maps.config('sarsa', 2).episodes == 300


def test_seeds_and_blocks_follow_the_map_size(tmp_path):
    assert real_maps.seed_count('prioritized_sweeping', 10**5) == real_maps.SWEEPING_SEEDS
    assert real_maps.seed_count('prioritized_sweeping', 10**6) == real_maps.LARGE_SWEEPING_SEEDS
    assert real_maps.seed_count('aeq', 10**6) == 0
    assert real_maps.seed_count('aeq', 10**4) == real_maps.OTHER_SEEDS
    assert real_maps.seed_count('go_explore', 10**6) == real_maps.SWEEPING_SEEDS
    # No nav2 maps in an empty folder: only the generated maps, the 10^6 one seed by seed.
    assert not real_maps.nav2_present(str(tmp_path))
    assert real_maps.map_names(str(tmp_path)) == list(real_maps.GENERATED_MAPS)
    tasks = [task for _, task in real_maps.build_tasks(str(tmp_path))]
    large = [task for task in tasks if task[1] == 'random:1000x1000:0.1:4']
    for algorithm, seeds in (('go_explore', real_maps.SWEEPING_SEEDS),
                             ('prioritized_sweeping', real_maps.LARGE_SWEEPING_SEEDS)):
        assert [task[3] for task in large if task[2] == algorithm] == \
            [[seed] for seed in range(seeds)]
    assert {task[2] for task in large} == {'go_explore', 'prioritized_sweeping'}
    assert len(tasks) == 2 * len(real_maps.ALGORITHMS) + real_maps.SWEEPING_SEEDS + \
        real_maps.LARGE_SWEEPING_SEEDS


def made_result(name, variant, lengths, optimum=10, seconds=0.01):
    """Make a block with only what the rows and sentences read."""
    runs = [{'seed': seed, 'path_length': length, 'episodes': 300, 'env_steps': 1000,
             'run_time_s': seconds} for seed, length in enumerate(lengths)]
    return {'scene': name, 'variant': variant, 'runs': runs, 'bfs_seconds': 0.001,
            'rows': 5, 'cols': 6, 'resolution': 0.05, 'optimal_length': optimum,
            'max_env_steps': None}


def test_blocks_merge_in_the_fixed_order_and_the_sentences_read_the_numbers():
    blocks = [made_result('b', 'aeq', [None]), made_result('a', 'prioritized_sweeping', [10]),
              made_result('b', 'prioritized_sweeping', [10, 12]),
              made_result('a', 'aeq', [None, 14])]
    blocks[2]['runs'][1]['seed'] = 7
    blocks.append(dict(made_result('b', 'prioritized_sweeping', [10]), bfs_seconds=0.003))
    merged = real_maps.merge(blocks, ['a', 'b'])
    assert [(r['scene'], r['variant']) for r in merged] == [
        ('a', 'prioritized_sweeping'), ('a', 'aeq'), ('b', 'prioritized_sweeping'), ('b', 'aeq')]
    assert [run['seed'] for run in merged[2]['runs']] == [0, 0, 7]
    assert merged[2]['bfs_seconds'] == 0.002
    table = real_maps.table_lines(merged)
    assert table[2] == ('| a | 0.05 m | 6 x 5 | 10 | prioritized sweeping '
                        '| 1/1 | 300 | 0.0100 | 0.001000 | 10x |')
    assert table[3].endswith('| AEQ | 0/2 | 300 | 0.0100 | 0.001000 | - |')
    sweeping = real_maps.certain_sentence(merged, 'prioritized_sweeping')
    assert 'in every seed except on b (2/3)' in sweeping and '3 of 4 runs on 2 maps' in sweeping
    others = real_maps.others_sentence(merged)
    assert 'AEQ: a plan to the goal in 1 of 3 runs, a shortest one in 0' in others
    assert 'none of them ends on a shortest path in every seed of any map' in others
    good = real_maps.others_sentence([made_result('a', 'sarsa', [10, 10])])
    assert '1 (map, algorithm) pairs end on a shortest path in every seed' in good
    lines = real_maps.section_lines(merged, ['real_map_a.png'], nav2=False)
    assert lines[0] == '## Real robot maps' and '![real_map_a.png](real_map_a.png)' in lines
    assert 'absent here, so their rows are skipped' in lines[2]


def test_the_picture_of_a_map_file_and_of_a_generated_map(tmp_path):
    # A nav2-shaped map under the name the section looks for: 60 x 40 cells of 0.05 m, a wall.
    values = np.zeros((40, 60), dtype=np.int8)
    values[:, 30] = 100
    values[5:8, 30] = 0
    values[0, :] = -1
    save_map(values, 0.05, (-1.0, 2.0, 0.0), str(tmp_path / 'tb3_sandbox.yaml'))
    problem = real_maps.load_problem('tb3_sandbox', str(tmp_path))
    assert problem.geometry.resolution == 0.05 and problem.data is not None
    result = real_maps.task_real_map('tb3_sandbox', 'prioritized_sweeping', [0], str(tmp_path))
    assert result['runs'][0]['path_length'] == shortest_path_length(problem.grid)
    name = figure_real_map(result, str(tmp_path), str(tmp_path))
    assert name == 'real_map_tb3_sandbox.png' and (tmp_path / name).stat().st_size > 0
    generated = real_maps.task_real_map(SMALL, 'aeq', [0])
    name = figure_real_map(generated, str(tmp_path))
    assert name == figure_name(SMALL) == 'real_map_random_20x20_0.1_1.png'
    assert (tmp_path / name).stat().st_size > 0


def test_a_drawn_map_is_read_as_a_map_file_with_its_costs():
    problem = real_maps.load_problem('office:300x260:4')
    assert problem.geometry.resolution == 0.05 and problem.data is not None
    assert problem.data.values.shape == (260, 300) and problem.grid.costs is not None
    assert problem.grid.costs.max() > 0 and problem.grid.blocked.sum() > \
        (problem.data.values == 100).sum()  # the robot's radius inflates the walls
    result = real_maps.task_real_map('office:300x260:4', 'go_explore', [0])
    assert result['runs'][0]['path_length'] == result['optimal_length']
