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


"""Whole runs in the experiment's format: the optional replay, its time, the summary."""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.runs import run_once, summarize
from aeq_ros.core.maps.scenes import load_scene


def test_the_replay_runs_only_when_asked_and_never_outlasts_the_run():
    grid = load_scene('scene1')
    for seed in range(3):
        timed = run_once(grid, LearnerConfig(algorithm='aeq', seed=seed))
        assert timed['converged'] and timed['convergence_time_s'] <= timed['run_time_s']
        untimed = run_once(grid, LearnerConfig(algorithm='aeq', seed=seed),
                           time_convergence=False)
        assert untimed['convergence_time_s'] is None
        assert untimed['convergence_episode'] == timed['convergence_episode']


def test_optimal_counts_by_cost_when_an_optimal_cost_is_given():
    runs = [{'converged': True, 'convergence_episode': 1, 'convergence_time_s': 0.1,
             'run_time_s': 0.2, 'setup_s': 0.0, 'path_length': moves, 'turns': 0,
             'path_cost': cost} for moves, cost in ((10, 12.0), (11, 12.0), (10, 13.0))]
    assert summarize(runs, 10)['optimal'] == 2  # by moves
    assert summarize(runs, 10, 12.0)['optimal'] == 2  # by cost: another two
    assert summarize(runs, 10, 12.0)['optimal'] == sum(1 for run in runs
                                                       if run['path_cost'] == 12.0)
