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

"""Whole training runs in the experiment command's run format, and their summary per algorithm."""

import statistics
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

from aeq_ros.core.config import derive_for_grid, LearnerConfig
from aeq_ros.core.learning.paths import count_turns
from aeq_ros.core.learning.trainer import new_trainer, Trainer
from aeq_ros.core.maps.grid import Grid
import numpy as np


def train_run(grid: Grid, config: LearnerConfig, initial_q: Optional[np.ndarray] = None,
              max_env_steps: Optional[int] = None, time_convergence: bool = True,
              greedy_only: bool = False) -> Tuple[Dict[str, Any], Trainer]:
    """
    Train one run and describe it as the experiment's JSON does; return it and the trainer.

    The whole budget is one kernel call, timed. The time to convergence (READING 8) is measured
    by replaying the same seed (and warm start, ``initial_q``) up to the end of the convergence
    episode, also in one call: the replay trains exactly the same episodes, and per-episode
    calls would mostly time the calls. ``convergence_env_steps`` is the work up to then: exact,
    where times vary with load; ``time_convergence=False`` skips the replay (its time is then
    None). With ``max_env_steps`` training goes in chunks of a hundredth of the budget and stops
    after the first chunk that passes the cap, adding ``episodes_trained`` and
    ``stopped_early``. The path is the final plan (the greedy path, or the best earlier one when
    it misses the goal), or with ``greedy_only`` the greedy path after the last episode.
    """
    config = derive_for_grid(config, grid.rows, grid.cols)[0]
    trainer = new_trainer(grid, config, initial_q=initial_q)
    began = time.perf_counter()
    if max_env_steps is None:
        trainer.train()
    else:
        chunk = max(1, config.episodes // 100)
        while not trainer.finished and trainer.env_steps < max_env_steps:
            trainer.train(chunk)
    run_time = time.perf_counter() - began
    path = trainer.greedy_path() if greedy_only else trainer.final_path()
    convergence = trainer.convergence_episode
    convergence_time = convergence_steps = None
    if convergence is not None:
        convergence_steps = int(trainer.history['steps'][:convergence + 1].sum())
    if convergence is not None and time_convergence:
        replay = new_trainer(grid, config, initial_q=initial_q)
        began = time.perf_counter()
        replay.train(convergence + 1)
        # The replay trains a prefix of the run's episodes: a longer time is the load's noise.
        convergence_time = min(time.perf_counter() - began, run_time)
    described = {
        'algorithm': config.algorithm,
        'seed': config.seed,
        'converged': convergence is not None,
        'convergence_episode': convergence,
        'convergence_time_s': None if convergence_time is None else round(convergence_time, 7),
        'run_time_s': round(run_time, 7),
        # The trainer's construction (initial values, tables), apart from training.
        'setup_s': round(trainer.setup_s, 7),
        'env_steps': trainer.env_steps,
        'convergence_env_steps': convergence_steps,
        'path_length': None if path is None else len(path) - 1,
        'turns': None if path is None else count_turns(path),
        'path': None if path is None else [list(cell) for cell in path],
        # Beyond the paper's measures: where a run stopped, for the learners that stop early.
        'episodes': trainer.episode,
        'stop_reason': trainer.stop_reason,
        'certified_episode': trainer.certified_episode,
    }
    if max_env_steps is not None:
        described['episodes_trained'] = trainer.episode
        described['stopped_early'] = not trainer.finished
    return described, trainer


def run_once(grid: Grid, config: LearnerConfig, **options: Any) -> Dict[str, Any]:
    """Train one run and describe it as the experiment's JSON does (:func:`train_run`)."""
    return train_run(grid, config, **options)[0]


def _median(values: Sequence[float]) -> Optional[float]:
    return statistics.median(values) if values else None


def _mean(values: Sequence[float]) -> Optional[float]:
    return statistics.fmean(values) if values else None


def is_least_cost(cost: Optional[float], least_cost: float) -> bool:
    """Say whether a plan's cost is the least cost (within rounding)."""
    return cost is not None and abs(cost - least_cost) <= 1e-6 * max(1.0, least_cost)


def summarize(runs: List[Dict[str, Any]], optimal_length: Optional[int],
              optimal_cost: Optional[float] = None) -> Dict[str, Any]:
    """
    Summarise the runs of one algorithm: the experiment table's row.

    A run is optimal by the measure it learns on: with ``optimal_cost`` (a least-cost path's
    cost, as ``path_cost``: with costs or diagonals) by its cost, else by its moves.
    """
    converged = [run for run in runs if run['converged']]
    reached = [run for run in runs if run['path_length'] is not None]
    if optimal_cost is not None:
        optimal = sum(1 for run in reached if is_least_cost(run.get('path_cost'), optimal_cost))
    else:
        optimal = sum(1 for run in reached if run['path_length'] == optimal_length)
    return {
        'runs': len(runs),
        'optimal': optimal,
        'converged': len(converged),
        'median_convergence_episode': _median([run['convergence_episode'] for run in converged]),
        'median_convergence_time_s': _median([run['convergence_time_s'] for run in converged]),
        'median_run_time_s': _median([run['run_time_s'] for run in runs]),
        'median_setup_s': _median([run.get('setup_s', 0.0) for run in runs]),
        'mean_path_length': _mean([run['path_length'] for run in reached]),
        'mean_turns': _mean([run['turns'] for run in reached]),
    }
