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
The results report: the paper's experiments with statistics and pictures, then beyond them.

    report [--seeds N] [--out DIR] [--jobs J] [--no-scaling] [--no-tuning]

Writes into DIR (default docs/results/): table.md (every table and the verdict on each claim of
the paper), README.md (the pictures and the main table), results.json (every run) and PNG
figures. No ROS graph is needed. Every run is seeded, so the tables repeat exactly except for the
timings; the work is spread over J worker processes (default: one per CPU).
"""

import argparse
from concurrent.futures import as_completed, ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
import json
import os
import platform
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.environment import OUTCOME_COLLISION, OUTCOME_GOAL, step_cell
from aeq_ros.core.grid import Cell, Grid
from aeq_ros.core.learners import Trainer, warm_up
from aeq_ros.core.paths import count_turns, greedy_path
from aeq_ros.core.runs import run_once
from aeq_ros.core.scenes import load_scene
from aeq_ros.core.schedules import aeq_epsilon, linear_epsilon
from aeq_ros.core.search import shortest_path, shortest_path_length
from aeq_ros.core.stats import format_p, mann_whitney, mean_ci, median, wilson_ci
from matplotlib.figure import Figure
import numpy as np

DEFAULT_OUT = os.path.join('docs', 'results')
SCENES = ('scene1', 'scene2')
# Table 1 of the paper: average computing time in seconds (Windows 7, Python 3.6, i5-4200U).
PAPER_TABLE1 = {'scene1': {'qlearning': 13.98, 'sarsa': 13.86, 'aeq': 13.08},
                'scene2': {'qlearning': 14.20, 'sarsa': 13.72, 'aeq': 12.53}}
PAPER_PATHS = {'scene1': 'AEQ and Q-learning 22 steps, SARSA 24',
               'scene2': 'all three 23 steps, AEQ with fewer turns'}
TUNING_SEEDS = range(1000, 1200)  # never the reported seeds 0..N-1
MAIN_WINDOW = 10  # episodes in the windowed success rate of the learning curves


@dataclass(frozen=True)
class Variant:
    """An algorithm with settings: what one row of a table reports."""

    name: str
    label: str
    overrides: Dict[str, Any]
    scale_stages: bool = True  # T1 = T2 = T3 = episodes / 3 when the budget is scaled
    note: str = ''

    def config(self, seed: int, episodes: Optional[int] = None) -> LearnerConfig:
        """Return the LearnerConfig of one run; ``episodes`` scales the budget (and stages)."""
        settings = dict(self.overrides)
        if episodes is not None and episodes != LearnerConfig.episodes:
            settings['episodes'] = episodes
            if self.scale_stages:
                third = max(1, episodes // 3)
                settings.update(T1=third, T2=third, T3=third)
        return LearnerConfig(seed=seed, **settings)


# Chosen by the tuning sweep's rule on seeds 1000..1199 (table.md, "Tuning"; the report checks
# that its own sweep still picks it).
FAST = {'planning_steps': 2, 'q_init': 0.75, 'T1': 1, 'T2': 1, 'T3': 1}
SHORT_STAGES = {'T1': 2, 'T2': 2, 'T3': 2}
VARIANTS = {variant.name: variant for variant in (
    Variant('aeq', 'AEQ', {'algorithm': 'aeq'}),
    Variant('qlearning', 'Q-learning', {'algorithm': 'qlearning'}),
    Variant('sarsa', 'SARSA', {'algorithm': 'sarsa'}),
    Variant('dyna_aeq', 'Dyna-AEQ (defaults)', {'algorithm': 'dyna_aeq'},
            note='planning_steps 10, q_init 0, T1 = T2 = T3 = 100'),
    Variant('dyna_fast', 'Dyna-AEQ fast', dict(algorithm='dyna_aeq', **FAST),
            scale_stages=False, note=f'planning_steps {FAST["planning_steps"]}, q_init '
            f'{FAST["q_init"]}, T1 = T2 = T3 = {FAST["T1"]}'),
    Variant('aeq_optimistic', f'AEQ, q_init {FAST["q_init"]}, T {FAST["T1"]} (no planning)',
            {'algorithm': 'aeq', 'q_init': FAST['q_init'], 'T1': FAST['T1'],
             'T2': FAST['T2'], 'T3': FAST['T3']}, scale_stages=False,
            note='ablation of Dyna-AEQ fast: the same without planning'),
    # q_init = 2 = 0.2 / (1 - gamma) bounds every return of eq. 6 (READING 5) from above, so
    # every untried action looks at least as good as it can be; alpha 1 because moves are
    # deterministic, so the remembered transition is exact.
    Variant('dyna_admissible', 'Dyna-AEQ admissible',
            dict(algorithm='dyna_aeq', planning_steps=10, q_init=2.0, alpha_start=1.0,
                 alpha_end=1.0, **SHORT_STAGES), scale_stages=False,
            note='planning_steps 10, q_init 2 (the bound 0.2 / (1 - gamma)), alpha 1, '
                 'T1 = T2 = T3 = 2'),
    Variant('dyna_admissible_g99', 'Dyna-AEQ admissible, gamma 0.99',
            dict(algorithm='dyna_aeq', planning_steps=10, q_init=20.0, alpha_start=1.0,
                 alpha_end=1.0, gamma=0.99, **SHORT_STAGES), scale_stages=False,
            note='as Dyna-AEQ admissible with gamma 0.99 and q_init 20 = 0.2 / (1 - 0.99)'),
)}
MAIN_VARIANTS = ('aeq', 'qlearning', 'sarsa', 'dyna_aeq', 'dyna_fast', 'aeq_optimistic',
                 'dyna_admissible')
PAPER_VARIANTS = ('aeq', 'qlearning', 'sarsa')
CURVE_VARIANTS = ('aeq', 'qlearning', 'sarsa', 'dyna_aeq', 'dyna_fast', 'dyna_admissible')
PATH_VARIANTS = ('qlearning', 'sarsa', 'aeq', 'dyna_aeq', 'dyna_fast', 'dyna_admissible')
SCALING_VARIANTS = ('aeq', 'qlearning', 'sarsa', 'dyna_aeq', 'dyna_fast', 'dyna_admissible',
                    'dyna_admissible_g99')
SCALING_SIZES = (12, 25, 50, 100)
# Learner seeds per size: fewer on large maps, for the time budget.
SCALING_SEEDS = {'random': (20, 20, 10, 4), 'maze': (20, 20, 5, 3)}
SCALING_MAP_SEED = 1
ENV_STEPS_PER_CELL = 600  # a scaling run also stops after 600 * cells environment steps
RECONVERGENCE_VARIANTS = ('aeq', 'dyna_fast')
# Obstacles moved on scene1 as (from, to), (row, column) from 0: (10, 8) and (9, 8) close the
# two rows every 22-move path takes from the gap under the wall to the goal, so the optimum
# becomes 24 moves and almost every learned path is blocked.
SCENE1_MOVES = (((7, 1), (10, 8)), ((3, 9), (9, 8)), ((2, 2), (10, 3)))
# The warm start that keeps exploiting: a constant schedule, greedy with probability 0.9.
WARM_GREEDY = {'schedule': 'constant', 'epsilon': 0.9}
RECONVERGENCE_RANDOM = 'random:12x12:0.2:1'
TUNING_PLANNING = (0, 1, 2, 5)  # 0 is AEQ with an optimistic start: shown, never picked
TUNING_Q_INIT = (0.5, 0.75, 1.0)
TUNING_STAGES = (1, 2)
START_LABELS = {'cold': 'cold (from q_init)', 'warm': 'warm (schedule from episode 0)',
                'warm_greedy': 'warm, greedy (constant epsilon 0.9)'}
COLOURS = {'aeq': '#d62728', 'qlearning': '#1f77b4', 'sarsa': '#2ca02c', 'dyna_aeq': '#9467bd',
           'dyna_fast': '#ff7f0e', 'aeq_optimistic': '#8c564b', 'dyna_admissible': '#17becf',
           'dyna_admissible_g99': '#e377c2'}


# --- runs ---------------------------------------------------------------------------------

def budgeted_run(grid: Grid, config: LearnerConfig, initial_q: Optional[np.ndarray] = None,
                 max_env_steps: Optional[int] = None) -> Dict[str, Any]:
    """
    Train one run as :func:`aeq_ros.core.runs.run_once` does, with a warm start or a step cap.

    Returns run_once's dictionary; with ``max_env_steps`` training stops after the first chunk
    of episodes (a hundredth of the budget) that passes it, and two keys are added:
    ``episodes_trained`` and ``stopped_early``.
    """
    trainer = Trainer(grid, config, initial_q=initial_q)
    chunk = max(1, config.episodes // 100)
    began = time.perf_counter()
    if max_env_steps is None:
        trainer.train()
    else:
        while not trainer.finished and trainer.env_steps < max_env_steps:
            trainer.train(chunk)
    run_time = time.perf_counter() - began
    path = trainer.greedy_path()
    convergence = trainer.convergence_episode
    convergence_time = None
    if convergence is not None:
        replay = Trainer(grid, config, initial_q=initial_q)
        began = time.perf_counter()
        replay.train(convergence + 1)
        convergence_time = time.perf_counter() - began
    run = {
        'algorithm': config.algorithm, 'seed': config.seed,
        'converged': convergence is not None, 'convergence_episode': convergence,
        'convergence_time_s': None if convergence_time is None else round(convergence_time, 7),
        'run_time_s': round(run_time, 7), 'env_steps': trainer.env_steps,
        'path_length': None if path is None else len(path) - 1,
        'turns': None if path is None else count_turns(path),
        'path': None if path is None else [list(cell) for cell in path],
    }
    if max_env_steps is not None:
        run['episodes_trained'] = trainer.episode
        run['stopped_early'] = not trainer.finished
    return run


def reward_optimal_path(grid: Grid, gamma: float) -> Optional[List[Cell]]:
    """
    Return the greedy path of Q*, the optimal Q-table of eq. 6 on this map, by value iteration.

    A yardstick like BFS (it reads the whole map; no learner does): where this path is not a
    shortest one, or misses the goal, no learner that converges to Q* can end on the optimum.
    """
    cells = grid.rows * grid.cols
    following = np.zeros((cells, 4), dtype=np.int64)
    reward = np.zeros((cells, 4))
    terminal = np.zeros((cells, 4), dtype=np.bool_)
    for row in range(grid.rows):
        for col in range(grid.cols):
            for action in range(4):
                n_row, n_col, value, outcome = step_cell(grid.blocked, row, col, action,
                                                         grid.goal[0], grid.goal[1])
                state = row * grid.cols + col
                following[state, action] = n_row * grid.cols + n_col
                reward[state, action] = value
                terminal[state, action] = outcome in (OUTCOME_GOAL, OUTCOME_COLLISION)
    q = np.zeros((cells, 4))
    for _ in range(200_000):
        updated = reward + gamma * np.where(terminal, 0.0, q.max(axis=1)[following])
        change = float(np.abs(updated - q).max())
        q = updated
        if change < 1e-12:
            break
    return greedy_path(q, grid)


def moved_grid(key: str) -> Tuple[Grid, Grid, List[Tuple[Cell, Cell]]]:
    """Return the map before and after a few obstacles move, and the moves (from, to)."""
    if key == 'scene1':
        before = load_scene('scene1')
        moves = [tuple(move) for move in SCENE1_MOVES]
    else:
        before = load_scene(key)
        rng = np.random.default_rng(0)
        path = shortest_path(before)[1:-1]
        while True:
            obstacles = np.argwhere(before.blocked)
            taken = rng.choice(len(obstacles), size=3, replace=False)
            placed = rng.choice(len(path), size=3, replace=False)
            moves = [(tuple(int(v) for v in obstacles[a]), path[b])
                     for a, b in zip(taken, placed)]
            if _apply_moves(before, moves) is not None:
                break
    after = _apply_moves(before, moves)
    return before, after, moves


def _apply_moves(grid: Grid, moves: Sequence[Tuple[Cell, Cell]]) -> Optional[Grid]:
    blocked = grid.blocked.copy()
    for old, new in moves:
        blocked[old] = False
    for old, new in moves:
        blocked[new] = True
    moved = Grid(blocked, grid.start, grid.goal, grid.name + ' (obstacles moved)')
    return moved if shortest_path_length(moved) is not None else None


# --- worker tasks (top-level functions, so that worker processes can run them) -------------

def task_main(scene: str, variant_name: str, seeds: Sequence[int]) -> Dict[str, Any]:
    """Run one variant on a scene for every seed; keep the per-episode history for curves."""
    warm_up()
    grid = load_scene(scene)
    variant = VARIANTS[variant_name]
    runs, success, steps, epsilon = [], [], [], []
    run_once(grid, variant.config(seeds[0]))  # untimed: the first run of a process is slower
    for seed in seeds:
        config = variant.config(seed)
        runs.append(run_once(grid, config))
        trainer = Trainer(grid, config)  # the same seed trains exactly the same episodes again
        trainer.train()
        success.append(trainer.history['success'].copy())
        steps.append(trainer.history['steps'].copy())
        epsilon.append(trainer.history['epsilon'].copy())
    return {'kind': 'main', 'scene': scene, 'variant': variant_name, 'runs': runs,
            'success': np.array(success), 'steps': np.array(steps),
            'epsilon': np.array(epsilon)}


def task_tune(scene: str, setting: Tuple[int, float, int],
              seeds: Sequence[int]) -> Dict[str, Any]:
    """Run Dyna-AEQ with (planning_steps, q_init, T) on the tuning seeds."""
    warm_up()
    grid = load_scene(scene)
    optimum = shortest_path_length(grid)
    planning, q_init, stage = setting
    optimal, episodes = 0, []
    for seed in seeds:
        config = LearnerConfig(algorithm='dyna_aeq', seed=seed, planning_steps=planning,
                               q_init=q_init, T1=stage, T2=stage, T3=stage)
        trainer = Trainer(grid, config)
        trainer.train()
        path = trainer.greedy_path()
        optimal += path is not None and len(path) - 1 == optimum
        episodes.append(trainer.convergence_episode)
    return {'kind': 'tune', 'scene': scene, 'setting': setting, 'optimal': optimal,
            'runs': len(seeds), 'episodes': episodes}


def scaling_episodes(grid: Grid) -> int:
    """Return the scaling budget: 300 episodes per 144 cells (the paper's 300 on 12 x 12)."""
    return int(round(LearnerConfig.episodes * grid.rows * grid.cols / 144))


def task_scale(spec: str, variant_name: str, seeds: Sequence[int]) -> Dict[str, Any]:
    """Run one variant on a generated map with the scaled budget."""
    warm_up()
    grid = load_scene(spec)
    variant = VARIANTS[variant_name]
    episodes = scaling_episodes(grid)
    cap = ENV_STEPS_PER_CELL * grid.rows * grid.cols
    runs = [budgeted_run(grid, variant.config(seed, episodes), max_env_steps=cap)
            for seed in seeds]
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
    found = {'cold': [], 'warm': [], 'warm_greedy': []}
    blocked = 0
    for seed in seeds:
        config = variant.config(seed)
        old = Trainer(before, config)
        old.train()
        path = old.greedy_path() or []
        blocked += any(after.blocked[cell] for cell in path)
        found['cold'].append(budgeted_run(after, config))
        found['warm'].append(budgeted_run(after, config, initial_q=old.q))
        greedy = LearnerConfig(**dict(asdict(config), **WARM_GREEDY))
        found['warm_greedy'].append(budgeted_run(after, greedy, initial_q=old.q))
    return dict(found, kind='reconverge', scene=key, variant=variant_name, blocked=blocked,
                moves=[[list(old), list(new)] for old, new in moves])


def _run_task(task: Tuple) -> Dict[str, Any]:
    function = {'main': task_main, 'tune': task_tune, 'scale': task_scale,
                'qstar': task_qstar, 'reconverge': task_reconverge}[task[0]]
    began = time.perf_counter()
    result = function(*task[1:])
    result['cpu_s'] = time.perf_counter() - began
    return result


# --- summaries ----------------------------------------------------------------------------

@dataclass
class Row:
    """One algorithm on one map: what the tables print."""

    variant: str
    runs: List[Dict[str, Any]]
    optimum: int
    budget: int
    extra: Dict[str, Any] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Return the number of runs."""
        return len(self.runs)

    @property
    def optimal(self) -> int:
        """Return the number of runs whose final greedy path is a shortest path."""
        return sum(1 for run in self.runs if run['path_length'] == self.optimum)

    @property
    def converged(self) -> List[Dict[str, Any]]:
        """Return the converged runs (READING 8)."""
        return [run for run in self.runs if run['converged']]

    def episodes_censored(self) -> List[float]:
        """Episodes to convergence, a run that never converged counting as the budget."""
        return [run['convergence_episode'] if run['converged'] else self.budget
                for run in self.runs]

    def median_episodes(self) -> Optional[float]:
        """Return the median episodes to convergence over the converged runs."""
        return median(run['convergence_episode'] for run in self.converged)


def claim_verdict(test, ours: float, theirs: float, fewer_is_better: bool = True) -> str:
    """Say whether 'ours is smaller' holds at the 5 % level, by a two-sided rank test."""
    better = ours < theirs if fewer_is_better else ours > theirs
    if test.p >= 0.05:
        return 'not shown (no significant difference)'
    return 'holds' if better else 'does not hold (the opposite is significant)'


def p_text(p: float) -> str:
    """Write 'p = 0.032' or 'p < 1e-10'."""
    text = format_p(p)
    return f'p {text}' if text.startswith('<') else f'p = {text}'


def _fmt(value: Optional[float], pattern: str = '{:.1f}', scale: float = 1.0) -> str:
    return '-' if value is None else pattern.format(value * scale)


def _share(count: int, total: int) -> str:
    return f'{count}/{total}'


# --- tables -------------------------------------------------------------------------------

def main_rows(results: List[Dict[str, Any]], optimum: Dict[str, int]) -> Dict[str, Dict]:
    """Group the main runs: rows[scene][variant] -> Row."""
    rows: Dict[str, Dict[str, Row]] = {scene: {} for scene in SCENES}
    for result in results:
        rows[result['scene']][result['variant']] = Row(
            result['variant'], result['runs'], optimum[result['scene']],
            LearnerConfig.episodes, {'success': result['success'], 'steps': result['steps'],
                                     'epsilon': result['epsilon']})
    return rows


def table1_lines(rows) -> List[str]:
    """Put the paper's Table 1 beside ours."""
    lines = ['| scene | algorithm | paper: average computing time (s) | paper: vs AEQ | '
             'ours: whole run (ms), mean [95% CI] | ours: time to convergence (ms), mean '
             '[95% CI] | ours: whole run vs AEQ |', '|---|---|---|---|---|---|---|']
    for scene in SCENES:
        paper = PAPER_TABLE1[scene]
        ours_aeq = mean_ci(run['run_time_s'] for run in rows[scene]['aeq'].runs).mean
        for name in PAPER_VARIANTS:
            row = rows[scene][name]
            whole = mean_ci(run['run_time_s'] for run in row.runs)
            converge = mean_ci(run['convergence_time_s'] for run in row.converged)
            lines.append(
                f'| {scene} | {VARIANTS[name].label} | {paper[name]:.2f} | '
                f'{paper[name] / paper["aeq"]:.3f} | {whole.text("{:.3f}", 1e3)} | '
                f'{converge.text("{:.3f}", 1e3)} | {whole.mean / ours_aeq:.3f} |')
    return lines


def main_table_lines(rows, scene: str) -> List[str]:
    """Tabulate one scene: one row per algorithm."""
    lines = ['| algorithm | optimal final path (95% CI) | converged | episodes to convergence, '
             'mean [95% CI] | median | time to convergence (ms), mean [95% CI] | whole run '
             '(ms), mean [95% CI] | mean path length | mean turns |',
             '|---|---|---|---|---|---|---|---|---|']
    for name in MAIN_VARIANTS:
        row = rows[scene][name]
        share = wilson_ci(row.optimal, row.n)
        episodes = mean_ci(run['convergence_episode'] for run in row.converged)
        converge = mean_ci(run['convergence_time_s'] for run in row.converged)
        whole = mean_ci(run['run_time_s'] for run in row.runs)
        reached = [run for run in row.runs if run['path_length'] is not None]
        lines.append(
            f'| {VARIANTS[name].label} | {_share(row.optimal, row.n)} '
            f'({share.low * 100:.0f}-{share.high * 100:.0f} %) | '
            f'{_share(len(row.converged), row.n)} | {episodes.text("{:.1f}")} | '
            f'{_fmt(row.median_episodes(), "{:g}")} | {converge.text("{:.3f}", 1e3)} | '
            f'{whole.text("{:.3f}", 1e3)} | '
            f'{_fmt(mean_ci(r["path_length"] for r in reached).mean, "{:.2f}")} | '
            f'{_fmt(mean_ci(r["turns"] for r in reached).mean, "{:.2f}")} |')
    return lines


def rank_test_lines(rows) -> Tuple[List[str], Dict]:
    """Mann-Whitney U of AEQ against every other algorithm, on episodes to convergence."""
    lines = ['| scene | AEQ vs | AEQ median episodes | other median | U (AEQ) | '
             'P(AEQ needs more) | p (two-sided) |', '|---|---|---|---|---|---|---|']
    tests = {}
    for scene in SCENES:
        aeq = rows[scene]['aeq']
        for name in MAIN_VARIANTS[1:]:
            other = rows[scene][name]
            test = mann_whitney(aeq.episodes_censored(), other.episodes_censored())
            tests[scene, name] = test
            lines.append(
                f'| {scene} | {VARIANTS[name].label} | {median(aeq.episodes_censored()):g} | '
                f'{median(other.episodes_censored()):g} | {test.u:g} | {test.effect:.2f} | '
                f'{format_p(test.p)} |')
    return lines, tests


def claims_lines(rows, tests) -> List[str]:
    """One sentence per claim of the paper, with the numbers."""
    lines = []
    shortest = []
    for scene in SCENES:
        row = rows[scene]['aeq']
        shortest.append(f'{scene} {row.optimal}/{row.n} seeds (optimum {row.optimum} moves)')
    all_optimal = all(rows[s]['aeq'].optimal == rows[s]['aeq'].n for s in SCENES)
    verdict = 'holds' if all_optimal else 'holds only in part'
    lines.append(f'1. **AEQ finds the shortest path**: {verdict} here: its final greedy path '
                 f'is a shortest one on {"; ".join(shortest)}. '
                 f'(The paper has SARSA at 24 moves on scene 1; here SARSA ends on the optimum in '
                 f'{rows["scene1"]["sarsa"].optimal}/{rows["scene1"]["sarsa"].n} seeds.)')
    parts = []
    for scene in SCENES:
        for name in ('qlearning', 'sarsa'):
            test = tests[scene, name]
            aeq_median = median(rows[scene]['aeq'].episodes_censored())
            other_median = median(rows[scene][name].episodes_censored())
            parts.append(f'{scene} vs {VARIANTS[name].label}: '
                         f'{claim_verdict(test, aeq_median, other_median)} (median '
                         f'{aeq_median:g} vs {other_median:g} episodes, {p_text(test.p)})')
    lines.append('2. **AEQ converges in fewer episodes than Q-learning and SARSA**: ' +
                 '; '.join(parts) + '.')
    parts = []
    for scene in SCENES:
        aeq_row = rows[scene]['aeq']
        for name in ('qlearning', 'sarsa'):
            other = rows[scene][name]
            words = []
            for what, key in (('time to convergence', 'convergence_time_s'),
                              ('whole-run time', 'run_time_s')):
                def seconds(row, key=key):
                    return [run[key] if run[key] is not None else run['run_time_s']
                            for run in row.runs]
                test = mann_whitney(seconds(aeq_row), seconds(other))
                ours, theirs = median(seconds(aeq_row)), median(seconds(other))
                words.append(f'{what} {claim_verdict(test, ours, theirs)} (median '
                             f'{ours * 1e3:.3f} vs {theirs * 1e3:.3f} ms, '
                             f'{p_text(test.p)})')
            parts.append(f'{scene} vs {VARIANTS[name].label}: ' + ', '.join(words))
    lines.append('3. **AEQ takes less time**: ' + '; '.join(parts) + '. (A run that did not '
                 'converge counts with its whole-run time; the times are of a compiled kernel, '
                 'so they follow the episodes and the steps per episode.)')
    parts = []
    aeq_turns = [run['turns'] for run in rows['scene2']['aeq'].runs if run['turns'] is not None]
    for name in ('qlearning', 'sarsa'):
        other = [run['turns'] for run in rows['scene2'][name].runs if run['turns'] is not None]
        test = mann_whitney(aeq_turns, other)
        ours, theirs = float(np.mean(aeq_turns)), float(np.mean(other))
        parts.append(f'vs {VARIANTS[name].label}: {claim_verdict(test, ours, theirs)} '
                     f'(mean {ours:.2f} vs {theirs:.2f} turns, {p_text(test.p)})')
    lines.append('4. **AEQ has fewer turns on scene 2**: ' + '; '.join(parts) + '.')
    return lines


def aim_lines(rows) -> List[str]:
    """Check the issue's aim for the faster learner on the reported seeds."""
    lines = ['| scene | algorithm | optimal final path | median episodes to convergence | '
             'AEQ median / 3 | aim met |', '|---|---|---|---|---|---|']
    for scene in SCENES:
        target = median(rows[scene]['aeq'].episodes_censored()) / 3
        for name in ('dyna_aeq', 'dyna_fast', 'aeq_optimistic', 'dyna_admissible'):
            row = rows[scene][name]
            med = median(row.episodes_censored())
            met = row.optimal == row.n and med <= target
            lines.append(f'| {scene} | {VARIANTS[name].label} | {_share(row.optimal, row.n)} | '
                         f'{med:g} | {target:.1f} | {"yes" if met else "no"} |')
    return lines


def tuning_lines(results: List[Dict[str, Any]]) -> Tuple[List[str], Optional[Tuple]]:
    """Tabulate the tuning sweep, and return the setting its rule picks."""
    by_setting: Dict[Tuple, Dict[str, Dict]] = {}
    for result in results:
        by_setting.setdefault(tuple(result['setting']), {})[result['scene']] = result
    scored = []
    for setting, per_scene in by_setting.items():
        optimal = min(per_scene[scene]['optimal'] for scene in SCENES)
        medians = [median(e if e is not None else LearnerConfig.episodes
                          for e in per_scene[scene]['episodes']) for scene in SCENES]
        scored.append((-optimal, max(medians), setting[0], setting, per_scene, medians))
    scored.sort(key=lambda item: item[:3])
    picked = [item[3] for item in scored if item[3][0] >= 1]
    lines = ['| rank | planning_steps | q_init | T1 = T2 = T3 | optimal scene1 | optimal scene2 | '
             'median episodes scene1 | median episodes scene2 |', '|---' * 8 + '|']
    for rank, (_, _, _, setting, per_scene, medians) in enumerate(scored, 1):
        lines.append(f'| {rank} | {setting[0]} | {setting[1]:g} | {setting[2]} | '
                     f'{per_scene["scene1"]["optimal"]}/{per_scene["scene1"]["runs"]} | '
                     f'{per_scene["scene2"]["optimal"]}/{per_scene["scene2"]["runs"]} | '
                     f'{medians[0]:g} | {medians[1]:g} |')
    return lines, (picked[0] if picked else None)


def scaling_rows(results: List[Dict[str, Any]]) -> Dict[str, Dict[str, Row]]:
    """Group the scaling runs: rows[spec][variant] -> Row."""
    rows: Dict[str, Dict[str, Row]] = {}
    for result in results:
        grid = load_scene(result['scene'])
        rows.setdefault(result['scene'], {})[result['variant']] = Row(
            result['variant'], result['runs'], shortest_path_length(grid), result['episodes'],
            {'max_env_steps': result['max_env_steps']})
    return rows


def scaling_specs() -> List[str]:
    """Return the scaling maps: random at density 0.2 and mazes, from 12 x 12 to 100 x 100."""
    specs = []
    for kind in ('random', 'maze'):
        for size in SCALING_SIZES:
            specs.append(f'random:{size}x{size}:0.2:{SCALING_MAP_SEED}' if kind == 'random'
                         else f'maze:{size}x{size}:{SCALING_MAP_SEED}')
    return specs


def scaling_table_lines(rows, qstar) -> List[str]:
    """Tabulate the scaling runs: every map and algorithm, with the budget and the cost."""
    lines = ['| map | cells | shortest path | Q* path, gamma 0.9 / 0.99 | episode budget | '
             'seeds | algorithm | optimal final path | converged | median episodes to '
             'convergence | median env. steps (whole run) | median time to convergence (ms) | '
             'stopped by the step cap |', '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for spec in scaling_specs():
        if spec not in rows:
            continue
        for name in SCALING_VARIANTS:
            row = rows[spec][name]
            grid_cells = _cells(spec)
            star = qstar.get(spec, {})
            stopped = sum(1 for run in row.runs if run.get('stopped_early'))
            lines.append(
                f'| {spec} | {grid_cells} | {row.optimum} | {_qstar_text(star)} | '
                f'{row.budget} | {row.n} | {VARIANTS[name].label} | '
                f'{_share(row.optimal, row.n)} | {_share(len(row.converged), row.n)} | '
                f'{_fmt(row.median_episodes(), "{:g}")} | '
                f'{median(run["env_steps"] for run in row.runs):.0f} | '
                f'{_fmt(median(r["convergence_time_s"] for r in row.converged), "{:.3g}", 1e3)} | '
                f'{stopped}/{row.n} |')
    return lines


def _cells(spec: str) -> int:
    width, height = spec.split(':')[1].split('x')
    return int(width) * int(height)


def _qstar_text(star: Dict[str, Optional[int]]) -> str:
    if not star:
        return '-'
    return ' / '.join('loops' if star[g] is None else str(star[g]) for g in ('0.9', '0.99'))


def scaling_pivot_lines(rows) -> List[str]:
    """One line per algorithm, one column per map: optimal seeds (median episodes)."""
    specs = [spec for spec in scaling_specs() if spec in rows]
    lines = ['| algorithm | ' + ' | '.join(specs) + ' |', '|---' * (len(specs) + 1) + '|']
    for name in SCALING_VARIANTS:
        cells = []
        for spec in specs:
            row = rows[spec][name]
            cells.append(f'{_share(row.optimal, row.n)} ({_fmt(row.median_episodes(), "{:g}")})')
        lines.append(f'| {VARIANTS[name].label} | ' + ' | '.join(cells) + ' |')
    return lines


def stops_converging_lines(rows) -> List[str]:
    """Per algorithm and kind of map: the largest size where at least 90 % end optimal."""
    lines = []
    for name in SCALING_VARIANTS:
        parts = []
        for kind in ('random', 'maze'):
            specs = [spec for spec in scaling_specs() if spec in rows and spec.startswith(kind)]
            good, first_bad = None, None
            for spec in specs:
                row = rows[spec][name]
                if row.optimal >= 0.9 * row.n and first_bad is None:
                    good = spec
                elif first_bad is None:
                    first_bad = (spec, row)
            if first_bad is None:
                parts.append(f'{kind} maps: optimal in at least 90 % of seeds up to the largest '
                             f'({specs[-1].split(":")[1]})')
            else:
                spec, row = first_bad
                size = spec.split(':')[1]
                if good:
                    parts.append(f'{kind} maps: up to {good.split(":")[1]}, stops at {size} '
                                 f'({_share(row.optimal, row.n)} optimal)')
                else:
                    parts.append(f'{kind} maps: below 90 % already at {size} '
                                 f'({_share(row.optimal, row.n)} optimal)')
        lines.append(f'- {VARIANTS[name].label}: ' + '; '.join(parts) + '.')
    return lines


def pick_lines(rows) -> List[str]:
    """Per map: the algorithm with the most optimal seeds, then the fewest median episodes."""
    lines = ['| map | pick | optimal final path | median episodes to convergence | median '
             'time to convergence (ms) | runner-up (optimal, median episodes) |',
             '|---|---|---|---|---|---|']
    for spec in [spec for spec in scaling_specs() if spec in rows]:
        def key(name):
            row = rows[spec][name]
            return (-row.optimal, median(row.episodes_censored()))
        ranked = sorted(SCALING_VARIANTS, key=key)
        best, second = rows[spec][ranked[0]], rows[spec][ranked[1]]
        if best.optimal == 0:
            lines.append(f'| {spec} | none reaches the shortest path | 0/{best.n} | - | - | - |')
            continue
        seconds = median(run['convergence_time_s'] for run in best.converged)
        runner_up = 'none other reaches it' if second.optimal == 0 else \
            f'{VARIANTS[ranked[1]].label} ({_share(second.optimal, second.n)}, ' \
            f'{_fmt(second.median_episodes(), "{:g}")})'
        lines.append(f'| {spec} | {VARIANTS[ranked[0]].label} | {_share(best.optimal, best.n)} | '
                     f'{_fmt(best.median_episodes(), "{:g}")} | {_fmt(seconds, "{:.3g}", 1e3)} | '
                     f'{runner_up} |')
    return lines


def reconvergence_lines(results: List[Dict[str, Any]]) -> List[str]:
    """Re-convergence after obstacles move: cold, warm, warm and greedy."""
    lines = ['| map | moved obstacles (from -> to, row/col from 0) | optimum before -> after | '
             'algorithm | old path blocked | start | optimal final path | converged | episodes '
             'to re-convergence, mean [95% CI] | median | p against cold |',
             '|---|---|---|---|---|---|---|---|---|---|---|']
    for result in results:
        before, after, _ = moved_grid(result['scene'])
        optimum = shortest_path_length(after)
        moves = ', '.join(f'({a[0]},{a[1]})->({b[0]},{b[1]})' for a, b in result['moves'])
        budget = LearnerConfig.episodes
        cold = Row('cold', result['cold'], optimum, budget)
        for start in ('cold', 'warm', 'warm_greedy'):
            row = Row(start, result[start], optimum, budget)
            episodes = mean_ci(run['convergence_episode'] for run in row.converged)
            p = '' if start == 'cold' else format_p(
                mann_whitney(row.episodes_censored(), cold.episodes_censored()).p)
            lines.append(
                f'| {result["scene"]} | {moves} | {shortest_path_length(before)} -> {optimum} | '
                f'{VARIANTS[result["variant"]].label} | {_share(result["blocked"], row.n)} | '
                f'{START_LABELS[start]} | {_share(row.optimal, row.n)} | '
                f'{_share(len(row.converged), row.n)} | {episodes.text("{:.1f}")} | '
                f'{_fmt(median(row.episodes_censored()), "{:g}")} | {p} |')
    return lines


def reconvergence_sentence(results: List[Dict[str, Any]]) -> str:
    """Say what the warm starts bought, in median episodes to re-convergence."""
    parts = []
    for result in results:
        budget = LearnerConfig.episodes
        medians = {start: median(run['convergence_episode'] if run['converged'] else budget
                                 for run in result[start])
                   for start in ('cold', 'warm', 'warm_greedy')}
        parts.append(f'{VARIANTS[result["variant"]].label} on {result["scene"]}: cold '
                     f'{medians["cold"]:g}, warm {medians["warm"]:g}, warm and greedy '
                     f'{medians["warm_greedy"]:g}')
    return ('Median episodes to re-convergence (non-converged as the budget): ' +
            '; '.join(parts) + ". A warm start that starts the paper's schedule again explores "
            'at random for a hundred episodes and so throws most of its head start away; kept '
            'greedy, the old Q-table repairs the path in at most a few dozen episodes. '
            'Dyna-AEQ fast starts cold from optimistic values, which already explore where '
            'they should, so an old, pessimistic Q-table only slows it when its path was '
            'blocked.')


# --- figures ------------------------------------------------------------------------------

def draw_map(axes, grid: Grid, path: Optional[List[Cell]], title: str,
             colour: str = '#d62728') -> None:
    """Draw a map as the paper's figures do: gray obstacles, green start, yellow goal."""
    image = np.ones((grid.rows, grid.cols, 3))
    image[grid.blocked] = (0.55, 0.55, 0.55)
    image[grid.start] = (0.2, 0.7, 0.2)
    image[grid.goal] = (1.0, 0.85, 0.0)
    axes.imshow(image, interpolation='nearest')
    if grid.rows <= 30 and grid.cols <= 30:
        axes.set_xticks(np.arange(-0.5, grid.cols, 1), minor=True)
        axes.set_yticks(np.arange(-0.5, grid.rows, 1), minor=True)
        axes.grid(which='minor', color='#cccccc', linewidth=0.5)
    axes.tick_params(which='both', length=0, labelbottom=False, labelleft=False)
    if path:
        axes.plot([cell[1] for cell in path], [cell[0] for cell in path], color=colour,
                  linewidth=2, marker='o' if len(path) < 60 else None, markersize=3)
    axes.set_title(title, fontsize=9)


def figure_paths(rows, scene: str, out: str) -> str:
    """Each algorithm's learned path on a scene (seed 0 of the report), one panel each."""
    grid = load_scene(scene)
    figure = Figure(figsize=(11, 7.5))
    for index, name in enumerate(PATH_VARIANTS):
        axes = figure.add_subplot(2, 3, index + 1)
        run = rows[scene][name].runs[0]
        path = None if run['path'] is None else [tuple(cell) for cell in run['path']]
        words = 'no path to the goal' if path is None else \
            f'{run["path_length"]} moves, {run["turns"]} turns'
        draw_map(axes, grid, path, f'{VARIANTS[name].label}, seed {run["seed"]}: {words}',
                 COLOURS[name])
    figure.suptitle(f'{scene} (a reconstruction, READING 10): the greedy path after 300 '
                    f'episodes; green start, yellow goal, gray obstacles')
    figure.tight_layout()
    name = f'paths_{scene}.png'
    figure.savefig(os.path.join(out, name), dpi=90)
    return name


def _band(axes, values: np.ndarray, colour: str, label: str) -> None:
    episodes = np.arange(values.shape[1])
    low, mid, high = np.quantile(values, [0.25, 0.5, 0.75], axis=0)
    axes.plot(episodes, mid, color=colour, label=label, linewidth=1.3)
    axes.fill_between(episodes, low, high, color=colour, alpha=0.18, linewidth=0)


def figure_curves(rows, scene: str, out: str) -> str:
    """Windowed success rate and steps per episode: median and inter-quartile band."""
    figure = Figure(figsize=(11, 7))
    top = figure.add_subplot(2, 1, 1)
    bottom = figure.add_subplot(2, 1, 2)
    kernel = np.ones(MAIN_WINDOW)
    for name in CURVE_VARIANTS:
        row = rows[scene][name]
        success = row.extra['success'].astype(np.float64)
        # Trailing window of up to 10 episodes, the current one included.
        sums = np.apply_along_axis(lambda s: np.convolve(s, kernel)[:s.size], 1, success)
        counts = np.minimum(np.arange(1, success.shape[1] + 1), MAIN_WINDOW)
        _band(top, sums / counts, COLOURS[name], VARIANTS[name].label)
        _band(bottom, row.extra['steps'].astype(np.float64), COLOURS[name],
              VARIANTS[name].label)
    top.set_ylabel(f'success rate, last {MAIN_WINDOW} episodes')
    top.set_ylim(-0.02, 1.02)
    top.legend(fontsize=8, loc='lower right')
    bottom.set_ylabel('steps per episode')
    bottom.set_xlabel('episode')
    top.set_title(f'{scene}: median over {rows[scene]["aeq"].n} seeds, band from the first to '
                  f'the third quartile')
    figure.tight_layout()
    name = f'curves_{scene}.png'
    figure.savefig(os.path.join(out, name), dpi=90)
    return name


def figure_schedules(rows, out: str) -> str:
    """Draw AEQ's three stages for a few sRate scenarios, the linear baseline, and the runs."""
    config = LearnerConfig()
    episodes = np.arange(config.episodes)
    figure = Figure(figsize=(11, 4.2))
    left = figure.add_subplot(1, 2, 1)
    for rate, style in ((0.0, ':'), (0.3, '--'), (1.0, '-')):
        values = [aeq_epsilon(int(i), rate, config.T1, config.T2, config.T3, config.step1,
                              config.step2, config.step3, config.rate) for i in episodes]
        left.plot(episodes, values, style, color=COLOURS['aeq'],
                  label=f'AEQ, sRate held at {rate:g}')
    left.plot(episodes, [linear_epsilon(int(i), config.episodes) for i in episodes],
              color=COLOURS['qlearning'], label='linear (Q-learning, SARSA)')
    for edge in (config.T1, config.T1 + config.T2):
        left.axvline(edge, color='#999999', linewidth=0.8)
    left.set_xlabel('episode')
    left.set_ylabel('epsilon (probability of the greedy action)')
    left.set_title('the schedules (READING 1, 2, 7); rate = 0.4', fontsize=10)
    left.legend(fontsize=8)
    right = figure.add_subplot(1, 2, 2)
    for scene, style in zip(SCENES, ('-', '--')):
        for name in ('aeq', 'dyna_fast'):
            values = rows[scene][name].extra['epsilon']
            right.plot(episodes, np.median(values, axis=0), style, color=COLOURS[name],
                       label=f'{VARIANTS[name].label}, {scene}')
    right.set_xlabel('episode')
    right.set_title('epsilon in the runs (median over seeds)', fontsize=10)
    right.legend(fontsize=8)
    figure.tight_layout()
    name = 'schedules.png'
    figure.savefig(os.path.join(out, name), dpi=90)
    return name


def figure_scaling(rows, out: str) -> str:
    """Share of seeds ending optimal, and median episodes to convergence, against map size."""
    figure = Figure(figsize=(11, 7))
    for column, kind in enumerate(('random', 'maze')):
        specs = [spec for spec in scaling_specs() if spec in rows and spec.startswith(kind)]
        sizes = [int(spec.split(':')[1].split('x')[0]) for spec in specs]
        where = list(range(len(sizes)))
        top = figure.add_subplot(2, 2, column + 1)
        bottom = figure.add_subplot(2, 2, column + 3)
        for name in SCALING_VARIANTS:
            shares = [rows[spec][name].optimal / rows[spec][name].n for spec in specs]
            medians = [rows[spec][name].median_episodes() for spec in specs]
            top.plot(where, shares, marker='o', color=COLOURS[name], label=VARIANTS[name].label)
            points = [(x, m) for x, m in zip(where, medians) if m is not None]
            if points:
                bottom.plot(*zip(*points), marker='o', color=COLOURS[name])
        bottom.set_yscale('log')
        for axes in (top, bottom):
            axes.set_xticks(where)
            axes.set_xticklabels([f'{s}x{s}' for s in sizes])
        top.set_ylim(-0.03, 1.03)
        top.set_title(f'{kind} maps: share of seeds ending on a shortest path', fontsize=10)
        bottom.set_title('median episodes to convergence (converged runs)', fontsize=10)
        bottom.set_xlabel('map size')
        if column == 0:
            top.legend(fontsize=7)
    figure.tight_layout()
    name = 'scaling.png'
    figure.savefig(os.path.join(out, name), dpi=90)
    return name


def figure_generated(scale_rows, out: str) -> str:
    """Draw the large generated maps with the best algorithm's path (seed 0)."""
    large, medium = SCALING_SIZES[-1], SCALING_SIZES[1]
    specs = [spec for spec in (f'random:{large}x{large}:0.2:{SCALING_MAP_SEED}',
                               f'maze:{medium}x{medium}:{SCALING_MAP_SEED}',
                               f'maze:{large}x{large}:{SCALING_MAP_SEED}') if spec in scale_rows]
    figure = Figure(figsize=(12, 4.8))
    for index, spec in enumerate(specs):
        axes = figure.add_subplot(1, len(specs), index + 1)
        grid = load_scene(spec)
        preference = ('dyna_admissible', 'dyna_admissible_g99', 'dyna_fast', 'sarsa',
                      'qlearning', 'aeq', 'dyna_aeq')
        best = max(preference, key=lambda name: (scale_rows[spec][name].optimal,
                                                 -preference.index(name)))
        run = scale_rows[spec][best].runs[0]
        path = None if run['path'] is None else [tuple(cell) for cell in run['path']]
        words = 'no path to the goal' if path is None else f'{run["path_length"]} moves'
        draw_map(axes, grid, path, f'{spec} (shortest path {shortest_path_length(grid)})\n'
                 f'{VARIANTS[best].label}, seed 0: {words}', COLOURS[best])
    figure.tight_layout(rect=(0, 0, 1, 0.97))
    name = 'generated_maps.png'
    figure.savefig(os.path.join(out, name), dpi=90)
    return name


# --- the whole report ---------------------------------------------------------------------

def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    """Read the command line."""
    parser = argparse.ArgumentParser(
        prog='report', description="Reproduce the paper's experiments with statistics and "
        'pictures, add a faster learner, larger maps and warm restarts, and write '
        'docs/results/.')
    parser.add_argument('--seeds', type=int, default=100,
                        help='seeds per algorithm and scene (default 100: seeds 0..99)')
    parser.add_argument('--out', default=DEFAULT_OUT, help=f'output folder (default '
                        f'{DEFAULT_OUT})')
    parser.add_argument('--jobs', type=int, default=os.cpu_count() or 1,
                        help='worker processes (default: one per CPU)')
    parser.add_argument('--no-scaling', action='store_true',
                        help='skip the scaling table (the slow part)')
    parser.add_argument('--no-tuning', action='store_true',
                        help='skip the tuning sweep of Dyna-AEQ (seeds 1000..1099)')
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.jobs < 1:
        parser.error('--seeds and --jobs must be at least 1')
    return args


def build_tasks(args: argparse.Namespace) -> List[Tuple]:
    """Every block of work, the most expensive first (so that the pool ends together)."""
    seeds = range(args.seeds)
    tasks = [('main', scene, name, seeds) for scene in SCENES for name in MAIN_VARIANTS]
    if not args.no_scaling:
        weight = {'dyna_admissible': 4, 'dyna_admissible_g99': 4, 'dyna_fast': 2}
        scale_tasks = []
        for spec in scaling_specs():
            size = int(spec.split(':')[1].split('x')[0])
            count = SCALING_SEEDS[spec.split(':')[0]][SCALING_SIZES.index(size)]
            scale_tasks.append((_cells(spec), ('qstar', spec)))
            for name in SCALING_VARIANTS:
                # Split the large blocks by seed, so that the two workers share them.
                for seed in range(count):
                    scale_tasks.append((_cells(spec) * weight.get(name, 1),
                                        ('scale', spec, name, [seed])))
        tasks += [task for _, task in sorted(scale_tasks, key=lambda item: -item[0])]
    if not args.no_tuning:
        for planning in TUNING_PLANNING:
            for q_init in TUNING_Q_INIT:
                for stage in TUNING_STAGES:
                    for scene in SCENES:
                        tasks.append(('tune', scene, (planning, q_init, stage), TUNING_SEEDS))
    for key in ('scene1', RECONVERGENCE_RANDOM):
        for name in RECONVERGENCE_VARIANTS:
            tasks.append(('reconverge', key, name, seeds))
    return tasks


def _merge_scaling(results: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    merged: Dict[Tuple[str, str], Dict[str, Any]] = {}
    for result in results:
        key = (result['scene'], result['variant'])
        if key not in merged:
            merged[key] = dict(result, runs=[])
        merged[key]['runs'] += result['runs']
    for value in merged.values():
        value['runs'].sort(key=lambda run: run['seed'])
    return list(merged.values())


def _describe(result: Dict[str, Any]) -> str:
    kind = result['kind']
    if kind == 'main':
        runs = result['runs']
        return (f'main {result["scene"]} {result["variant"]}: {len(runs)} runs, '
                f'{sum(1 for r in runs if r["converged"])} converged')
    if kind == 'scale':
        run = result['runs'][0]
        state = f'converged at {run["convergence_episode"]}' if run['converged'] else \
            'not converged'
        return (f'scaling {result["scene"]} {result["variant"]} seed {run["seed"]}: {state}, '
                f'path {run["path_length"]}')
    if kind == 'tune':
        return f'tuning {result["scene"]} {result["setting"]}: {result["optimal"]} optimal'
    if kind == 'qstar':
        return f'Q* {result["scene"]}: {_qstar_text(result["lengths"])}'
    return f'warm/cold {result["scene"]} {result["variant"]}: {len(result["warm"])} seeds'


def _code_version() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        commit = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=here,
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(['git', 'status', '--porcelain', '--', 'aeq_ros'], cwd=here,
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return 'unknown (not a git checkout)'
    return f'commit {commit}' + (' with uncommitted changes under aeq_ros/' if dirty else '')


def _cpu_name() -> str:
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as info:
            for line in info:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def write_json(path: str, results: Dict[str, List[Dict[str, Any]]], optimum) -> None:
    """Write every run: a list of experiment documents (the experiment command's format)."""
    documents = []
    for result in results['main']:
        documents.append({'section': 'main', 'variant': result['variant'],
                          'settings': VARIANTS[result['variant']].overrides,
                          'scene': result['scene'], 'optimal_length': optimum[result['scene']],
                          'runs': result['runs']})
    for result in results['scale']:
        documents.append({'section': 'scaling', 'variant': result['variant'],
                          'settings': dict(asdict(VARIANTS[result['variant']].config(
                              0, result['episodes'])), seed=None),
                          'max_env_steps': result['max_env_steps'], 'scene': result['scene'],
                          'optimal_length': shortest_path_length(load_scene(result['scene'])),
                          'runs': result['runs']})
    for result in results['reconverge']:
        _, after, _ = moved_grid(result['scene'])
        for start in ('cold', 'warm', 'warm_greedy'):
            settings = dict(VARIANTS[result['variant']].overrides)
            if start == 'warm_greedy':
                settings.update(WARM_GREEDY)
            documents.append({'section': 'reconvergence', 'variant': result['variant'],
                              'start': start, 'moves': result['moves'], 'settings': settings,
                              'scene': after.name, 'optimal_length': shortest_path_length(after),
                              'runs': result[start]})
    with open(path, 'w', encoding='utf-8') as out:
        json.dump({'format': "a list of documents in the experiment command's format "
                   '({"scene", "optimal_length", "runs"}), one per section, scene and '
                   'variant, with the keys section, variant and settings added',
                   'documents': documents}, out, separators=(',', ':'))


def main(argv: Optional[List[str]] = None) -> int:
    """Run the report command."""
    args = parse_args(argv)
    began = time.perf_counter()
    os.makedirs(args.out, exist_ok=True)
    warm_up()
    optimum = {scene: shortest_path_length(load_scene(scene)) for scene in SCENES}
    tasks = build_tasks(args)
    print(f'report: {len(tasks)} blocks of work on {args.jobs} worker(s), {args.seeds} seeds '
          f'per algorithm and scene', flush=True)
    results: Dict[str, List[Dict[str, Any]]] = {kind: [] for kind in (
        'main', 'tune', 'scale', 'qstar', 'reconverge')}
    cpu_s = dict.fromkeys(results, 0.0)

    def collect(result: Dict[str, Any]) -> None:
        results[result['kind']].append(result)
        cpu_s[result['kind']] += result['cpu_s']
        print(f'[{time.perf_counter() - began:6.1f} s] {_describe(result)}', flush=True)

    # The timed main block runs alone, in this process, so that no other work of the report
    # shares the CPU with it; the rest is spread over the workers.
    for task in [task for task in tasks if task[0] == 'main']:
        collect(_run_task(task))
    rest = [task for task in tasks if task[0] != 'main']
    if args.jobs == 1:
        for task in rest:
            collect(_run_task(task))
    else:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for future in as_completed([pool.submit(_run_task, task) for task in rest]):
                collect(future.result())
    compute_s = time.perf_counter() - began
    results['scale'] = _merge_scaling(results['scale'])
    order = {(s, v): i for i, (s, v) in enumerate(
        (s, v) for s in SCENES for v in MAIN_VARIANTS)}
    results['main'].sort(key=lambda r: order[r['scene'], r['variant']])
    rows = main_rows(results['main'], optimum)
    scale_rows = scaling_rows(results['scale'])
    qstar = {result['scene']: result['lengths'] for result in results['qstar']}

    figures = [figure_paths(rows, scene, args.out) for scene in SCENES]
    figures += [figure_curves(rows, scene, args.out) for scene in SCENES]
    figures.append(figure_schedules(rows, args.out))
    if scale_rows:
        figures.append(figure_scaling(scale_rows, args.out))
        figures.append(figure_generated(scale_rows, args.out))
    print(f'[{time.perf_counter() - began:6.1f} s] figures: {", ".join(figures)}', flush=True)
    write_json(os.path.join(args.out, 'results.json'), results, optimum)
    total_s = time.perf_counter() - began
    text = report_text(args, rows, results, scale_rows, qstar, figures, compute_s, total_s,
                       cpu_s)
    with open(os.path.join(args.out, 'table.md'), 'w', encoding='utf-8') as out:
        out.write(text)
    with open(os.path.join(args.out, 'README.md'), 'w', encoding='utf-8') as out:
        out.write(readme_text(args, rows, figures, total_s, scale_rows))
    print(f'[{time.perf_counter() - began:6.1f} s] wrote {args.out}/table.md, README.md, '
          f'results.json and {len(figures)} figures', flush=True)
    return 0


def _settings_text(name: str) -> str:
    variant = VARIANTS[name]
    return variant.note or ', '.join(f'{k} {v}' for k, v in variant.overrides.items()
                                     if k != 'algorithm') or 'the defaults'


def report_text(args, rows, results, scale_rows, qstar, figures, compute_s, total_s,
                cpu_s) -> str:
    """Compose table.md."""
    config = LearnerConfig()
    n = args.seeds
    lines = ["# Results: the paper's experiments, with statistics, and beyond them", '',
             f'Written by `report{"" if n == 100 else f" --seeds {n}"}` (from the repository '
             f'root: `.venv/bin/report`, or `.venv/bin/python -m aeq_ros.report`), which took '
             f'{total_s:.1f} s of wall time on {args.jobs} '
             f'worker process(es) ({_cpu_name()}, {os.cpu_count()} CPUs, Python '
             f'{platform.python_version()}); code: {_code_version()}. Seeds 0..{n - 1} per '
             f'algorithm and scene; every run is seeded, so everything but the timings repeats '
             f'exactly.', '',
             "Settings: the defaults of `LearnerConfig` (the paper's constants, READING 6: "
             f'gamma {config.gamma}, {config.episodes} episodes, T1 = T2 = T3 = {config.T1}, '
             f'step1/2/3 {config.step1}/{config.step2}/{config.step3}, rate {config.rate}; '
             f'learning rate {config.alpha_start} -> {config.alpha_end}, docs/learning_rate.md;'
             f' convergence window K = {config.convergence_window}, READING 8), except where a '
             'row says otherwise:', '']
    for name in MAIN_VARIANTS + ('dyna_admissible_g99',):
        lines.append(f'- **{VARIANTS[name].label}** (`{VARIANTS[name].overrides["algorithm"]}`'
                     f'): {_settings_text(name)}.')
    lines += ['', "Scenes 1 and 2 are reconstructions from the paper's text (READING 10). A run "
              'is *optimal* when its greedy path after the last episode is a shortest path '
              '(BFS, READING 9). Episodes to convergence: the first episode of the stretch of K '
              'episodes with the same greedy path (READING 8); means and medians over the runs '
              'that converged, unless a column says otherwise. Times are of the compiled kernel '
              'on this machine; the time to convergence replays the same seed up to the '
              'convergence episode (`aeq_ros.core.runs.run_once`).', '',
              "## The paper's Table 1 beside ours", '',
              'The paper reports one "average computing time" per scene and algorithm, without '
              'defining convergence or giving a spread (READING 8, 11). Its seconds are of '
              'Python 3.6 on an i5-4200U; ours are milliseconds of a compiled kernel, so only '
              'the ratios to AEQ compare.', '']
    lines += table1_lines(rows)
    for scene in SCENES:
        lines += ['', f'## {scene}: every algorithm, {n} seeds (optimum '
                  f'{rows[scene]["aeq"].optimum} moves; paper: {PAPER_PATHS[scene]})', '']
        lines += main_table_lines(rows, scene)
    test_lines, tests = rank_test_lines(rows)
    lines += ['', '## Rank tests on episodes to convergence', '',
              'Two-sided Mann-Whitney U of AEQ against each other algorithm (scipy.stats.'
              f'mannwhitneyu); a run that did not converge counts as {config.episodes} episodes '
              "(the budget), so it ranks after every converged run. U is AEQ's statistic; "
              'U / (n1 n2) estimates the probability that an AEQ run needs more episodes than '
              "the other's (ties half).", '']
    lines += test_lines
    lines += ['', "## The paper's claims, here", '']
    lines += claims_lines(rows, tests)
    lines += ['', '## Beyond the paper: a learner that converges much faster', '',
              'The aim of issue 4: the optimal path in 100 of 100 seeds on both scenes, in at '
              "most a third of AEQ's median episodes to convergence. Dyna-AEQ is AEQ plus "
              'Dyna-Q planning: after each real step, `planning_steps` Q-learning updates on '
              '(state, action) pairs drawn from those the agent itself has tried, with the '
              "next state and reward it saw (the kernel's model stores only experienced "
              'transitions; test/test_report.py checks that a map differing only in cells the '
              'agent never tried gives bit-identical Q-tables). Optimistic initial values '
              '(`q_init`) make untried actions look good, so the greedy policy explores them '
              'on purpose instead of by chance, and short stages (T1 = T2 = T3 = T) let it act '
              "greedily (epsilon 1) from episode 3 T on. Medians here, AEQ's included, count a "
              f'run that did not converge as {config.episodes} episodes.', '']
    lines += aim_lines(rows)
    lines += ['', _aim_sentence(rows), '']
    if results['tune']:
        tune_lines, best = tuning_lines(results['tune'])
        fast = VARIANTS['dyna_fast'].overrides
        chosen = (fast['planning_steps'], fast['q_init'], fast['T1'])
        best = None if best is None else (best[0], float(best[1]), best[2])
        lines += ['### Tuning', '',
                  f'Dyna-AEQ fast was chosen on seeds {TUNING_SEEDS.start}..'
                  f'{TUNING_SEEDS.stop - 1}, never on the reported ones, by a sweep over '
                  f'planning_steps in {TUNING_PLANNING}, q_init in {TUNING_Q_INIT} and '
                  f'T1 = T2 = T3 in {TUNING_STAGES} (every other setting the default). Rule: '
                  'among the settings with planning (planning_steps at least 1), the most '
                  'optimal runs on the worse scene, then the smaller worse-scene median of '
                  'episodes to convergence (non-converged runs count as the budget), then fewer '
                  'planning steps. planning_steps 0 is plain AEQ with an optimistic start and '
                  'short stages: it is in the table to show what the planning adds. '
                  + (f'The rule picks planning_steps {best[0]}, q_init {best[1]:g}, '
                     f'T {best[2]}' + (', the setting the report uses.' if tuple(best) == chosen
                                       else f'; the report uses {chosen}.')),
                  '', '<details><summary>Every setting of the sweep, best first</summary>', '']
        lines += tune_lines
        lines += ['', '</details>', '']
    if scale_rows:
        lines += scaling_section(scale_rows, qstar, cpu_s)
    lines += ['## Warm against cold re-convergence after obstacles move', '',
              'Train to the end of the budget, move three obstacles (the shortest path still '
              'exists), then train again on the new map for the same budget with the same seed: '
              '*cold* from q_init; *warm* from the learned Q-table (`Trainer(new_grid, config, '
              'initial_q=old.q)`) with the exploration schedule starting again from episode 0; '
              '*warm, greedy* from the learned Q-table with a constant schedule, greedy with '
              "probability 0.9 (`schedule='constant', epsilon=0.9`), which is what the learner "
              'node does with warm_start after a map change. On scene1 the moves are fixed; on '
              f'{RECONVERGENCE_RANDOM} three random obstacles move onto random cells of its old '
              'shortest path (numpy seed 0). *Old path blocked*: seeds whose learned path '
              'crosses a moved obstacle. p: two-sided Mann-Whitney U against cold, on episodes '
              'to re-convergence (non-converged runs as the budget, also in the median).', '']
    lines += reconvergence_lines(results['reconverge'])
    lines += ['', reconvergence_sentence(results['reconverge'])]
    lines += ['', '## Figures', '']
    lines += [f'- [{name}]({name})' for name in figures]
    lines += ['', '## Cost', '',
              f'Compute {compute_s:.1f} s of wall time; worker CPU seconds per part: ' +
              ', '.join(f'{kind} {value:.1f}' for kind, value in cpu_s.items() if value) +
              '. The whole report took ' + f'{total_s:.1f} s.', '']
    return '\n'.join(lines)


def _aim_sentence(rows) -> str:
    parts = []
    for scene in SCENES:
        target = median(rows[scene]['aeq'].episodes_censored()) / 3
        row = rows[scene]['dyna_fast']
        parts.append(f'{scene}: {row.optimal}/{row.n} optimal, median '
                     f'{median(row.episodes_censored()):g} episodes against a target of at '
                     f'most {target:.1f}')
    met = all(rows[s]['dyna_fast'].optimal == rows[s]['dyna_fast'].n and
              median(rows[s]['dyna_fast'].episodes_censored()) <=
              median(rows[s]['aeq'].episodes_censored()) / 3 for s in SCENES)
    ablation = [f'{scene} {rows[scene]["aeq_optimistic"].optimal}/{rows[scene]["aeq"].n}, median '
                f'{median(rows[scene]["aeq_optimistic"].episodes_censored()):g}'
                for scene in SCENES]
    defaults = [f'{scene} {median(rows[scene]["dyna_aeq"].episodes_censored()):g} against '
                f'{median(rows[scene]["aeq"].episodes_censored()):g}' for scene in SCENES]
    return (f'**The aim is {"met" if met else "not met"}** by Dyna-AEQ fast '
            f'({"; ".join(parts)}). The ablation without planning (AEQ with the same q_init '
            f'and stages) gives {"; ".join(ablation)}: on these 12 x 12 scenes the optimistic '
            'start and the short stages do the work, and planning adds little. Dyna-AEQ with '
            "its defaults (q_init 0, the paper's stages) needs no fewer episodes than AEQ "
            f'(median {"; ".join(defaults)}): the three-stage schedule, not the learning, '
            'sets the pace there.')


def scaling_section(rows, qstar, cpu_s) -> List[str]:
    """Compose the scaling section of table.md."""
    sizes = '; '.join(f'{kind} ' + ', '.join(f'{size} x {size}: {count}' for size, count in
                                             zip(SCALING_SIZES, SCALING_SEEDS[kind]))
                      for kind in SCALING_SEEDS)
    lines = ['## Larger maps: how cost grows', '',
             f'One map per kind and size, map seed {SCALING_MAP_SEED}: `random:NxN:0.2:'
             f'{SCALING_MAP_SEED}` (20 % obstacles, start top-left, goal bottom-right) and '
             f'`maze:NxN:{SCALING_MAP_SEED}` (a perfect maze; see README.md for the syntax). '
             "Budget: **300 episodes per 144 cells** (the paper's 300 on 12 x 12, growing with "
             'the number of states a tabular learner must visit: 1302 on 25 x 25, 5208 on '
             "50 x 50, 20833 on 100 x 100); the variants with the paper's stages scale them "
             'with it (T1 = T2 = T3 = budget / 3, the linear baseline over the whole budget, '
             'the learning rate decays over the whole budget); the fast and admissible '
             f'variants keep their short stages (T1 = T2 = T3 = {FAST["T1"]} and '
             f'{SHORT_STAGES["T1"]}). The step cap of an episode stays rows x cols. '
             f'A run also stops after {ENV_STEPS_PER_CELL} x cells environment steps (the '
             'last column says how many did), to keep the report under a minute; such a run '
             'counts with the path it had then. Learner seeds per map size (fewer on large '
             f'maps, for the time budget): {sizes}.', '',
             '*Q\\* path*: the greedy path of the exact optimal Q-table of eq. 6 on the map '
             '(value iteration, reading the whole map as BFS does): its length at gamma 0.9 '
             'and 0.99, or "loops" when it never reaches the goal. Where it is longer than the '
             "shortest path or loops, the paper's reward itself prefers something else, and a "
             'learner whose Q-table converges to Q* cannot end on the shortest path.', '',
             'Summary: optimal seeds (median episodes to convergence of the converged runs):',
             '']
    lines += scaling_pivot_lines(rows)
    lines += ['', 'Which algorithm to pick, per map (the most seeds on a shortest path, then the '
              'fewest median episodes; non-converged runs count as the budget):', '']
    lines += pick_lines(rows)
    lines += ['', 'Where each algorithm stops converging (at least 90 % of seeds ending on a '
              'shortest path):', '']
    lines += stops_converging_lines(rows)
    lines += ['', '<details open><summary>The scaling table</summary>', '']
    lines += scaling_table_lines(rows, qstar)
    lines += ['', '</details>', '']
    return lines


def readme_text(args, rows, figures, total_s, scale_rows) -> str:
    """Compose README.md: the command, the pictures and the main table."""
    lines = ['# Results', '',
             'Everything in this folder is written by one command, from the repository root:',
             '', '```', '.venv/bin/report    # the same as: .venv/bin/python -m aeq_ros.report '
             '--seeds 100 --out docs/results', '```', '',
             'Options: `--seeds N` (default 100), `--out DIR` (default docs/results), '
             '`--jobs J` (worker processes, default one per CPU), `--no-scaling` and '
             '`--no-tuning` (skip the two slow parts).', '',
             f'It took {total_s:.1f} s here. [table.md](table.md) has every table, the '
             'rank tests, the verdict on each claim of the paper, the faster learner, the '
             'scaling table and warm restarts; [results.json](results.json) has every run.', '',
             '## Generated maps', '',
             'Any command that takes a scene (`experiment --scene ...`) also takes a generated '
             'map:', '',
             '- `random:WxH:DENSITY:SEED`, e.g. `random:50x50:0.2:7`: W columns, H rows, '
             "round(DENSITY x W x H) obstacles placed by numpy's default_rng(SEED) on cells "
             'other than the start (top-left cell, row 0 column 0) and the goal (bottom-right '
             'cell, row H-1 column W-1); drawn again (up to 100 times) until the goal can be '
             'reached, else repaired by moving the obstacles off a fewest-obstacle path, so the '
             'count stays exact.',
             '- `maze:WxH:SEED`, e.g. `maze:25x25:3`: a perfect maze carved by the recursive '
             'backtracker on an H x W grid; rooms are the cells with even row and column '
             '(ceil(H/2) x ceil(W/2) of them), walls between them are opened by the carving, '
             'the map border is the outer wall (an even W or H leaves a solid last column or '
             'row). Start: room (0, 0); goal: the bottom-right room.', '',
             '## Main results', '']
    for scene in SCENES:
        lines += [f'### {scene}', '']
        lines += main_table_lines(rows, scene)
        lines += ['']
    if scale_rows:
        lines += ['## Which algorithm for which map', '',
                  'From the scaling table in [table.md](table.md) (one map per kind and size, '
                  'few seeds on the large ones):', '']
        lines += pick_lines(scale_rows)
        lines += ['']
    for name in figures:
        lines += [f'![{name}]({name})', '']
    return '\n'.join(lines)


if __name__ == '__main__':
    sys.exit(main())
