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
The report's runs: one run function for every kind of run, and the blocks of work built on it.

:func:`run` is the core's one run loop, :func:`aeq_ros.core.learning.runs.train_run` (the
experiment command's run and its JSON), with the trainer returned for the per-episode history and
the learned Q-table (test/unit/test_report_runs.py checks it against ``run_once`` key for key). The
blocks (``task_*``) are top-level functions so that worker processes can run them.
"""

from dataclasses import asdict
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.runs import train_run
from aeq_ros.core.learning.trainer import Trainer, warm_up
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.report.map_editing import moved_grid
from aeq_ros.report.real_map_plans import task_plans
from aeq_ros.report.real_maps import task_real_map
from aeq_ros.report.value_iteration import reward_optimal_path
from aeq_ros.report.variants import (ENV_STEPS_PER_CELL, scaling_episodes, STARTS, TUNED,
                                     VARIANTS, WARM_GREEDY)
import numpy as np

HISTORY_KEYS = ('success', 'steps', 'epsilon')


def run(grid: Grid, config: LearnerConfig, initial_q: Optional[np.ndarray] = None,
        max_env_steps: Optional[int] = None,
        time_convergence: bool = True) -> Tuple[Dict[str, Any], Trainer]:
    """
    Train one run with :func:`core.learning.runs.train_run`; return its description and trainer.

    The report judges the paper's measure, the greedy path after the last episode, so a run
    that ends off the goal has no path even if an earlier episode found one.
    """
    return train_run(grid, config, initial_q=initial_q, max_env_steps=max_env_steps,
                     time_convergence=time_convergence, greedy_only=True)


def task_main(scene: str, variant_name: str, seeds: Sequence[int]) -> Dict[str, Any]:
    """Run one variant on a scene for every seed; keep the per-episode history for curves."""
    warm_up()
    grid = load_scene(scene)
    variant = VARIANTS[variant_name]
    run(grid, variant.config(seeds[0]))  # untimed: the first run of a process is slower
    runs, history = [], {key: [] for key in HISTORY_KEYS}
    for seed in seeds:
        described, trainer = run(grid, variant.config(seed))
        runs.append(described)
        for key in HISTORY_KEYS:
            history[key].append(trainer.history[key].copy())
    return dict({key: np.array(values) for key, values in history.items()},
                kind='main', scene=scene, variant=variant_name, runs=runs)


def tuning_config(setting: Tuple[int, float, int], seed: int) -> LearnerConfig:
    """Return the tuned learner's configuration for a setting (planning_steps, q_init, T)."""
    planning, q_init, stage = setting
    return LearnerConfig(algorithm=TUNED, seed=seed, planning_steps=planning,
                         q_init=q_init, T1=stage, T2=stage, T3=stage)


def task_tune(scene: str, setting: Tuple[int, float, int],
              seeds: Sequence[int]) -> Dict[str, Any]:
    """Run Dyna-AEQ with (planning_steps, q_init, T) on the tuning seeds."""
    warm_up()
    grid = load_scene(scene)
    optimum = shortest_path_length(grid)
    runs = [run(grid, tuning_config(setting, seed), time_convergence=False)[0]
            for seed in seeds]
    return {'kind': 'tune', 'scene': scene, 'setting': tuple(setting),
            'optimal': sum(1 for each in runs if each['path_length'] == optimum),
            'runs': len(runs), 'episodes': [each['convergence_episode'] for each in runs]}


def task_scale(spec: str, variant_name: str, seeds: Sequence[int]) -> Dict[str, Any]:
    """Run one variant on a generated map with the scaled budget and the step cap."""
    warm_up()
    grid = load_scene(spec)
    variant = VARIANTS[variant_name]
    episodes = scaling_episodes(grid)
    cap = ENV_STEPS_PER_CELL * grid.rows * grid.cols
    runs = [run(grid, variant.config(seed, episodes), max_env_steps=cap)[0] for seed in seeds]
    return {'kind': 'scale', 'scene': spec, 'variant': variant_name, 'runs': runs,
            'episodes': episodes, 'max_env_steps': cap}


def task_qstar(spec: str) -> Dict[str, Any]:
    """Find the reward-optimal path of a map at gamma 0.9 and 0.99."""
    grid = load_scene(spec)
    lengths = {}
    for gamma in (0.9, 0.99):
        path = reward_optimal_path(grid, gamma)
        lengths[str(gamma)] = None if path is None else len(path) - 1
    return {'kind': 'qstar', 'scene': spec, 'lengths': lengths}


def task_reconverge(key: str, variant_name: str, seeds: Sequence[int]) -> Dict[str, Any]:
    """Train on the map, move obstacles, train again: cold, warm, and warm but greedy."""
    warm_up()
    before, after, moves = moved_grid(key)
    variant = VARIANTS[variant_name]
    found: Dict[str, List[Dict[str, Any]]] = {start: [] for start in STARTS}
    blocked = 0
    for seed in seeds:
        config = variant.config(seed)
        _, old = run(before, config, time_convergence=False)
        blocked += any(after.blocked[cell] for cell in old.greedy_path() or [])
        found['cold'].append(run(after, config)[0])
        found['warm'].append(run(after, config, initial_q=old.q)[0])
        greedy = LearnerConfig(**dict(asdict(config), **WARM_GREEDY))
        found['warm_greedy'].append(run(after, greedy, initial_q=old.q)[0])
    return dict(found, kind='reconverge', scene=key, variant=variant_name, blocked=blocked,
                moves=[[list(old), list(new)] for old, new in moves])


TASKS = {'main': task_main, 'tune': task_tune, 'scale': task_scale, 'qstar': task_qstar,
         'reconverge': task_reconverge, 'real': task_real_map, 'plans': task_plans}


def run_task(task: Tuple) -> Dict[str, Any]:
    """Run one block of work, ``(kind, *arguments)``, and add the CPU seconds it took."""
    began = time.perf_counter()
    result = TASKS[task[0]](*task[1:])
    result['cpu_s'] = time.perf_counter() - began
    return result


def merge_scaling(results: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """Join the scaling blocks of one map and variant (split by seed), runs in seed order."""
    merged: Dict[Tuple[str, str], Dict[str, Any]] = {}
    for result in results:
        key = (result['scene'], result['variant'])
        if key not in merged:
            merged[key] = dict(result, runs=[], cpu_s=0.0)
        merged[key]['runs'] += result['runs']
        merged[key]['cpu_s'] += result.get('cpu_s', 0.0)
    for value in merged.values():
        value['runs'].sort(key=lambda each: each['seed'])
    return [merged[key] for key in sorted(merged)]
