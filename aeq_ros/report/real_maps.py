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
The real-maps section's runs: which maps and algorithms, their blocks of work, their rows.

The maps are nav2's (from ../shared/maps when it is there; robot radius 0.15 m) and generated
ones of 10^4 to 10^6 cells, with start and goal far apart (:mod:`aeq_ros.core.maps.map_problems`,
the same choices as scripts/benchmark_real_maps.py). Every run is seeded and none has a time
budget, so everything but the times repeats exactly: go_explore (on the preset's settings) and
prioritized sweeping run to their own stop (the preset's ``max_training_s`` is set to 0), the
other learners to a cap of environment steps.
"""

import os
import statistics
from typing import Any, Dict, List, NamedTuple, Optional, Sequence, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.runs import run_once
from aeq_ros.core.learning.trainer import warm_up
from aeq_ros.core.maps.generators import AISLES_PREFIX, OFFICE_PREFIX
from aeq_ros.core.maps.map_problems import (bfs_seconds, drawn_map_problem, map_file_problem,
                                            MapProblem, NAV2_MAPS, preset_config, SHORTEST_CHANGES)
from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.maps.scenes import load_scene, scenes_dir
from aeq_ros.core.maps.search import shortest_path_length

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHARED_MAPS = os.path.join(REPO, os.pardir, 'shared', 'maps')
GENERATED_MAPS = ('random:100x100:0.1:1', 'random:316x316:0.1:2', 'random:1000x1000:0.1:4')
# Maps of at least this many planning cells (the 10^6 one) get only the certain learners, and
# prioritized sweeping one seed: a run of it there takes half a minute with the cores shared,
# and three pushed the report past five minutes.
LARGE_CELLS = 500_000
SWEEPING_SEEDS = 10
LARGE_SWEEPING_SEEDS = 1
OTHER_SEEDS = 3
# The other learners stop after this many environment steps a planning cell (a cap that repeats
# exactly, where a time budget would not): 300 episodes take far fewer on these maps, except
# where an optimistic learner wanders for whole episodes (Dyna-AEQ fast on depot).
ENV_STEPS_PER_CELL = 20
BFS_REPEATS = 5


class Learner(NamedTuple):
    """A row of the comparison: its label, settings, seeds, cost and what the report does."""

    label: str
    preset: Optional[str]  # a preset file in msg_configs/, or None: the defaults
    settings: Dict[str, Any]
    seeds: int = OTHER_SEEDS  # seeds a map below LARGE_CELLS
    large_seeds: int = 0  # seeds a map of LARGE_CELLS or more (0: not run there)
    weight: int = 1  # its cost a cell beside the others', so that the longest blocks go first
    certain: bool = False  # stops once its path is certain to be shortest: no step cap
    drawn: bool = False  # its plan is drawn on each map (a figure a map)


# go_explore plans here as the others do, on 4 moves without costs, so that every row looks for
# the same shortest path; the preset's own plans are those of real_map_plans.
ALGORITHMS = {
    'go_explore': Learner('go_explore on 4 moves (learner_real_maps.yaml)',
                          'learner_real_maps.yaml',
                          dict(SHORTEST_CHANGES, algorithm='go_explore', max_training_s=0.0),
                          seeds=SWEEPING_SEEDS, large_seeds=SWEEPING_SEEDS, certain=True,
                          drawn=True),
    'prioritized_sweeping': Learner('prioritized sweeping', None, {
        'algorithm': 'prioritized_sweeping', 'derive_from_map': True, 'planning_steps': 0},
        seeds=SWEEPING_SEEDS, large_seeds=LARGE_SWEEPING_SEEDS, weight=10, certain=True),
    'aeq': Learner('AEQ', None, {'algorithm': 'aeq'}),
    'qlearning': Learner('Q-learning', None, {'algorithm': 'qlearning'}),
    'sarsa': Learner('SARSA', None, {'algorithm': 'sarsa'}),
    'dyna_fast': Learner('Dyna-AEQ fast (learner_dyna_fast.yaml)', 'learner_dyna_fast.yaml', {}),
    'dyna_large': Learner('Dyna-AEQ large (learner_dyna_large.yaml)', 'learner_dyna_large.yaml',
                          {}),
}
# The learners that stop once their path is certain to be shortest: no step cap for them.
CERTAIN = tuple(name for name, learner in ALGORITHMS.items() if learner.certain)
OTHERS = tuple(name for name in ALGORITHMS if name not in CERTAIN)


def nav2_present(maps_dir: str = SHARED_MAPS) -> bool:
    """Whether the nav2 maps are here (they are not shipped: ../shared/maps)."""
    return os.path.isfile(os.path.join(maps_dir, NAV2_MAPS[0][1]))


def map_names(maps_dir: str = SHARED_MAPS) -> List[str]:
    """Return the section's maps in their fixed order: nav2's when present, then generated."""
    nav2 = [name for name, _, _ in NAV2_MAPS] if nav2_present(maps_dir) else []
    return nav2 + list(GENERATED_MAPS)


def load_problem(name: str, maps_dir: str = SHARED_MAPS) -> MapProblem:
    """Build a map's planning problem: a nav2 map by its name, a drawn or generated map's spec."""
    for nav2_name, source, planning_resolution in NAV2_MAPS:
        if name == nav2_name:
            return map_file_problem(os.path.join(maps_dir, source), planning_resolution,
                                    name=name)
    if name.startswith((OFFICE_PREFIX, AISLES_PREFIX)):
        return drawn_map_problem(name)  # read as a map file, robot radius and costs included
    grid = load_scene(name)  # start top-left, goal bottom-right: as far apart as they get
    return MapProblem(grid, GridGeometry(1.0, 0.0, 0.0, 0.0, grid.rows, grid.cols))


def config(algorithm: str, seed: int) -> LearnerConfig:
    """Return one run's settings: the algorithm's preset or the defaults, with the seed."""
    preset, settings = ALGORITHMS[algorithm].preset, ALGORITHMS[algorithm].settings
    if preset is None:
        return LearnerConfig(seed=seed, **settings)
    return preset_config(os.path.join(os.path.dirname(scenes_dir()), preset), seed=seed,
                         **settings)


def seed_count(algorithm: str, cells: int) -> int:
    """Seeds of an algorithm on a map of this many cells (0: not run there)."""
    learner = ALGORITHMS[algorithm]
    return learner.seeds if cells < LARGE_CELLS else learner.large_seeds


def build_tasks(maps_dir: str = SHARED_MAPS) -> List[Tuple[int, Tuple]]:
    """Return every block of work with its weight: one per map and algorithm (large: by seed)."""
    weighted = []
    for name in map_names(maps_dir):
        spec_rows, spec_cols = _size(name, maps_dir)
        cells = spec_rows * spec_cols
        for algorithm in ALGORITHMS:
            seeds = list(range(seed_count(algorithm, cells)))
            blocks = [[seed] for seed in seeds] if cells >= LARGE_CELLS else [seeds]
            weight = cells * ALGORITHMS[algorithm].weight
            weighted += [(weight, ('real', name, algorithm, block, maps_dir))
                         for block in blocks if block]
    return weighted


def _size(name: str, maps_dir: str) -> Tuple[int, int]:
    if name in GENERATED_MAPS:
        width, height = name.split(':')[1].split('x')
        return int(height), int(width)
    grid = load_problem(name, maps_dir).grid
    return grid.rows, grid.cols


def task_real_map(name: str, algorithm: str, seeds: Sequence[int],
                  maps_dir: str = SHARED_MAPS) -> Dict[str, Any]:
    """Run one algorithm on one map for the seeds, and time BFS on the same planning grid."""
    warm_up()
    problem = load_problem(name, maps_dir)
    grid = problem.grid
    cap = None if algorithm in CERTAIN else ENV_STEPS_PER_CELL * grid.rows * grid.cols
    runs = [run_once(grid, config(algorithm, seed), max_env_steps=cap, time_convergence=False)
            for seed in seeds]
    bfs, _ = bfs_seconds(grid, BFS_REPEATS)
    return {'kind': 'real', 'scene': name, 'variant': algorithm, 'runs': runs,
            'bfs_seconds': bfs, 'rows': grid.rows, 'cols': grid.cols,
            'resolution': problem.geometry.resolution,
            'optimal_length': shortest_path_length(grid), 'max_env_steps': cap}


def merge(results: List[Dict[str, Any]], names: Sequence[str]) -> List[Dict[str, Any]]:
    """Join the blocks of one map and algorithm (split by seed) in the fixed order."""
    merged: Dict[Tuple[str, str], Dict[str, Any]] = {}
    for result in results:
        key = (result['scene'], result['variant'])
        if key in merged:
            merged[key]['runs'] += result['runs']
            merged[key]['bfs_all'].append(result['bfs_seconds'])
            merged[key]['cpu_s'] += result.get('cpu_s', 0.0)
        else:
            merged[key] = dict(result, runs=list(result['runs']),
                               bfs_all=[result['bfs_seconds']], cpu_s=result.get('cpu_s', 0.0))
    for value in merged.values():
        value['runs'].sort(key=lambda run: run['seed'])
        value['bfs_seconds'] = statistics.median(value.pop('bfs_all'))
    order = list(ALGORITHMS)
    return sorted(merged.values(), key=lambda r: (list(names).index(r['scene']),
                                                  order.index(r['variant'])))


def row_numbers(result: Dict[str, Any]) -> Dict[str, Any]:
    """Return what a table row and the conclusions read: counts, medians, the ratio to BFS."""
    runs, optimum = result['runs'], result['optimal_length']
    seconds = statistics.median(run['run_time_s'] + run.get('setup_s', 0.0) for run in runs)
    return {'n': len(runs), 'optimal': sum(1 for run in runs if run['path_length'] == optimum),
            'reached': sum(1 for run in runs if run['path_length'] is not None),
            'episodes': statistics.median(run['episodes'] for run in runs),
            'env_steps': statistics.median(run['env_steps'] for run in runs),
            'capped': sum(1 for run in runs if run.get('stopped_early')),
            'seconds': seconds, 'ratio': seconds / result['bfs_seconds']}


def _number(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else f'{value:g}'


def table_lines(results: List[Dict[str, Any]]) -> List[str]:
    """Tabulate every map and algorithm."""
    lines = ['| map | resolution | grid (cols x rows) | optimum (moves) | algorithm | optimal '
             'seeds | median episodes | median seconds | BFS median seconds | ratio |',
             '|---|---|---|---|---|---|---|---|---|---|']
    for result in results:
        numbers = row_numbers(result)
        # A ratio only where a seed ended on a shortest path: failing fast is not fast.
        ratio = f'{numbers["ratio"]:.0f}x' if numbers['optimal'] else '-'
        lines.append(
            f'| {result["scene"]} | {result["resolution"]:g} m | {result["cols"]} x '
            f'{result["rows"]} | {result["optimal_length"]} | '
            f'{ALGORITHMS[result["variant"]].label} | {numbers["optimal"]}/{numbers["n"]} | '
            f'{_number(numbers["episodes"])} | {numbers["seconds"]:.4f} | '
            f'{result["bfs_seconds"]:.6f} | {ratio} |')
    return lines


def certain_sentence(results: List[Dict[str, Any]], algorithm: str) -> str:
    """Say, from the numbers, where a certain learner ends on a shortest path, and its cost."""
    label = ALGORITHMS[algorithm].label
    mine = [result for result in results if result['variant'] == algorithm]
    if not mine:
        return f'{label} was not run.'
    numbers = [row_numbers(result) for result in mine]
    missed = [f'{result["scene"]} ({n["optimal"]}/{n["n"]})'
              for result, n in zip(mine, numbers) if n['optimal'] < n['n']]
    where = ('in every seed on every map' if not missed else
             'in every seed except on ' + ', '.join(missed))
    ratios = [n['ratio'] for n in numbers]
    return (f'**{label}** ends on a shortest path of the planning grid '
            f'{where} ({sum(n["optimal"] for n in numbers)} of {sum(n["n"] for n in numbers)} '
            f'runs on {len(mine)} maps). Its median time is {min(ratios):.0f} to '
            f'{max(ratios):.0f} times that of the breadth-first search on the same grid, its '
            'setup included (measured times: they vary with the load of the machine, the counts '
            'do not).')


def others_sentence(results: List[Dict[str, Any]]) -> str:
    """Say, from the numbers, how far the paper's learners and the Dyna presets get."""
    parts, optimal_maps, maps = [], 0, set()
    for algorithm in OTHERS:
        mine = [result for result in results if result['variant'] == algorithm]
        if not mine:
            continue
        numbers = [row_numbers(result) for result in mine]
        maps.update(result['scene'] for result in mine)
        optimal_maps += sum(1 for n in numbers if n['optimal'] == n['n'])
        runs = sum(n['n'] for n in numbers)
        capped = sum(n['capped'] for n in numbers)
        parts.append(f'{ALGORITHMS[algorithm].label}: a plan to the goal in '
                     f'{sum(n["reached"] for n in numbers)} of {runs} runs, a shortest one in '
                     f'{sum(n["optimal"] for n in numbers)}' +
                     (f', {capped} stopped by the step cap' if capped else ''))
    if not parts:
        return 'The other learners were not run.'
    verdict = ('none of them ends on a shortest path in every seed of any map: these maps '
               'are beyond what they learn in their budgets' if optimal_maps == 0 else
               f'{optimal_maps} (map, algorithm) pairs end on a shortest path in every seed')
    return (f"**The paper's three and the Dyna presets**, on the {len(maps)} maps below "
            f'{LARGE_CELLS:,} cells: ' + '; '.join(parts) + f'. So {verdict}.')


def section_lines(results: List[Dict[str, Any]], figures: List[str], nav2: bool) -> List[str]:
    """Compose the real-maps section of table.md."""
    lines = ['## Real robot maps', '',
             'go_explore with the settings of `msg_configs/learner_real_maps.yaml` '
             '(docs/real_maps.md; its time budget set to 0, so that runs repeat exactly) but on '
             '4 moves without costs (`connectivity` 4, `inflation_radius` 0), so that every row '
             "looks for the same shortest path (the preset's own cost-aware 8-connected plans "
             'are in the next section), and '
             'prioritized sweeping (the preset before it, gamma and the episode budget derived '
             "from the size of the planning grid), against the paper's three (their defaults, "
             '300 episodes) and the Dyna presets (`learner_dyna_fast.yaml`, '
             '`learner_dyna_large.yaml`). Maps: '
             + ("nav2's `tb3_sandbox` and `depot` from ../shared/maps at their own 0.05 m and "
                'depot coarsened to 0.1 m (robot radius 0.15 m: obstacles inflated, then '
                'coarsened, as the learner node does), and ' if nav2 else
                'the nav2 maps of ../shared/maps are absent here, so their rows are skipped; ')
             + f'generated maps of 10^4 to 10^6 cells ({", ".join(GENERATED_MAPS)}; 1 m '
             'cells). Start and goal far apart: two breadth-first sweeps from the centre on '
             'the nav2 maps, opposite corners on the generated ones (as scripts/'
             f'benchmark_real_maps.py). Seeds: go_explore {SWEEPING_SEEDS} a map (it is '
             'deterministic: they repeat the run for its time); prioritized sweeping '
             f'{SWEEPING_SEEDS} a map, {LARGE_SWEEPING_SEEDS} on the maps of {LARGE_CELLS:,} '
             'cells or more (the 10^6 one: a run there takes about half a minute with the '
             'cores shared, and more seeds would keep the report from finishing within five '
             f'minutes); the others {OTHER_SEEDS}, and only '
             f'below {LARGE_CELLS:,} cells, each stopped after {ENV_STEPS_PER_CELL} x cells '
             'environment steps. A run is *optimal* when its final plan (the greedy path, or '
             'the best earlier one when that misses the goal, as the learner node publishes) is '
             'a shortest path of the planning grid. *Median episodes*: episodes trained. '
             f'*BFS*: the compiled breadth-first search on the same grid, median of '
             f'{BFS_REPEATS}, timed in the same process; the ratio is median seconds (training '
             'and setup) over it, given only where a seed ended on a shortest path.',
             '']
    lines += table_lines(results)
    for algorithm in CERTAIN:
        lines += ['', certain_sentence(results, algorithm)]
    lines += ['', others_sentence(results), '']
    lines += [f'![{name}]({name})' for name in figures]
    return lines + ['']
