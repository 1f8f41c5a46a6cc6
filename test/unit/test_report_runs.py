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

"""The report's one run function and its blocks of work, against the core's run_once."""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.runs import run_once
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.report import runs
from aeq_ros.report.variants import scaling_episodes, VARIANTS
import numpy as np

RUN_KEYS = {'algorithm', 'seed', 'converged', 'convergence_episode', 'convergence_time_s',
            'run_time_s', 'setup_s', 'env_steps', 'path_length', 'turns', 'path'}


def test_run_is_run_once_without_a_warm_start_or_a_cap():
    grid = load_scene('scene2')
    config = LearnerConfig(algorithm='sarsa', seed=4)
    (ours, trainer), theirs = runs.run(grid, config), run_once(grid, config)
    assert RUN_KEYS | {'convergence_env_steps', 'episodes', 'stop_reason',
                       'certified_episode'} == set(ours) == set(theirs)
    for key in RUN_KEYS - {'run_time_s', 'setup_s', 'convergence_time_s'}:
        assert ours[key] == theirs[key]
    assert ours['converged'] and ours['convergence_time_s'] > 0
    steps = trainer.history['steps']
    assert ours['convergence_env_steps'] == int(steps[:ours['convergence_episode'] + 1].sum())
    assert ours['convergence_env_steps'] < ours['env_steps'] == int(steps.sum())


def test_run_with_a_cap_stops_after_the_chunk_that_passes_it():
    grid = load_scene('scene2')
    config = LearnerConfig(algorithm='sarsa', seed=4)
    capped, trainer = runs.run(grid, config, max_env_steps=500)
    assert capped['stopped_early'] and capped['episodes_trained'] < config.episodes
    assert capped['episodes_trained'] % (config.episodes // 100) == 0
    assert capped['env_steps'] >= 500 and RUN_KEYS <= set(capped)
    assert trainer.episode == capped['episodes_trained']


def test_a_warm_start_begins_from_the_table_it_is_given():
    grid = load_scene('scene1')
    config = LearnerConfig(seed=2)
    _, first = runs.run(grid, config, time_convergence=False)
    again, trainer = runs.run(grid, config, initial_q=first.q)
    cold, _ = runs.run(grid, config)
    assert again['path'] is not None
    assert not np.array_equal(trainer.q, first.q)
    assert again['env_steps'] != cold['env_steps']
    untimed, _ = runs.run(grid, config, time_convergence=False)
    assert untimed['convergence_time_s'] is None and untimed['converged']


def test_scaling_task_on_a_small_map():
    result = runs.task_scale('random:12x12:0.2:1', 'dyna_fast', [0])
    assert result['episodes'] == 300 and result['max_env_steps'] == 600 * 144
    (run,) = result['runs']
    assert RUN_KEYS | {'convergence_env_steps', 'episodes_trained', 'stopped_early', 'episodes',
                       'stop_reason', 'certified_episode'} == set(run)
    assert scaling_episodes(load_scene('maze:25x25:1')) == 1302
    config = VARIANTS['aeq'].config(0, 1302)
    assert (config.T1, config.T2, config.T3, config.episodes) == (434, 434, 434, 1302)


def test_main_task_keeps_the_history_of_the_same_runs():
    result = runs.task_main('scene1', 'aeq', [0, 1])
    assert [run['seed'] for run in result['runs']] == [0, 1]
    assert result['success'].shape == (2, 300)
    assert [int(steps.sum()) for steps in result['steps']] == \
        [run['env_steps'] for run in result['runs']]


def test_merge_scaling_orders_by_map_variant_and_seed():
    blocks = [{'scene': scene, 'variant': name, 'runs': [{'seed': seed}], 'cpu_s': 1.0}
              for seed in (2, 0, 1) for scene, name in (('b', 'x'), ('a', 'y'), ('a', 'x'))]
    merged = runs.merge_scaling(blocks)
    assert [(m['scene'], m['variant']) for m in merged] == [('a', 'x'), ('a', 'y'), ('b', 'x')]
    assert all([run['seed'] for run in m['runs']] == [0, 1, 2] for m in merged)
    assert all(m['cpu_s'] == 3.0 for m in merged)
