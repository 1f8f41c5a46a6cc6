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
Plans a robot would drive: the preset's cost-aware 8-connected plan beside the shortest one.

On nav2's maps (when ../shared/maps is there) and on a drawn office and warehouse, the preset's
learner (its ``algorithm``: goal_tree today) plans twice on the same planning grid (robot radius
0.15 m): on 4 moves without costs (the shortest path, as the paper's moves give it) and with
``msg_configs/learner_real_maps.yaml`` as it is (8 moves, nav2's inflation costs). Both are
measured on the preset's costs (:mod:`aeq_ros.core.maps.plan_measures`: length, cost, clearance
from the map's obstacles), the first against the breadth-first search's shortest path, the second
against the compiled Dijkstra on the same moves and costs
(:func:`aeq_ros.core.maps.search.least_cost_path`).
"""

import math
import os
import statistics
from typing import Any, Dict, List, Sequence

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.runs import run_once
from aeq_ros.core.learning.trainer import travel_costs, warm_up
from aeq_ros.core.maps.map_problems import (NAV2_MAPS, obstacle_centres, preset_config,
                                            ROBOT_RADIUS, SHORTEST_CHANGES)
from aeq_ros.core.maps.plan_measures import plan_measures
from aeq_ros.core.maps.scenes import scenes_dir
from aeq_ros.core.maps.search import least_cost_path, shortest_path_length
from aeq_ros.report.real_maps import load_problem, nav2_present, SHARED_MAPS

# A drawn office (rooms, doors, desks; 21 x 15 m at 0.05 m) and warehouse (racks and aisles;
# 30 x 50 m at 0.03 m): the benchmark's smaller office and its warehouse, a second or so each.
DRAWN_MAPS = ('office:420x300:1', 'aisles:1006x1674:1')
PRESET = 'learner_real_maps.yaml'
# plan: (label, changes to the preset)
PLANS = {'shortest': ('4-connected shortest', SHORTEST_CHANGES),
         'cost_aware': ('cost-aware 8-connected (the preset)', {})}
# The preset's learner draws no random number: the seeds repeat one run, for the median of its
# time.
SEEDS = 3
# The plan's cost against Dijkstra's: plan_measures rounds to 10^-6 m.
COST_TOLERANCE_M = 1e-6


def map_names(maps_dir: str = SHARED_MAPS) -> List[str]:
    """Return the maps of the comparison in their fixed order: nav2's when present, drawn."""
    nav2 = [name for name, _, _ in NAV2_MAPS] if nav2_present(maps_dir) else []
    return nav2 + list(DRAWN_MAPS)


def plan_config(plan: str, seed: int = 0) -> LearnerConfig:
    """Return a plan's settings: the preset, the plan's changes, untimed, the robot's radius."""
    return preset_config(os.path.join(os.path.dirname(scenes_dir()), PRESET),
                         **dict(PLANS[plan][1], seed=seed, max_training_s=0.0,
                                robot_radius=ROBOT_RADIUS))


def task_plans(name: str, seeds: Sequence[int] = range(SEEDS),
               maps_dir: str = SHARED_MAPS) -> Dict[str, Any]:
    """
    Plan both ways on one map for the seeds; measure every run on the preset's costs.

    Returns the block: the grid, the shortest path's moves (breadth-first search), the least
    cost in metres and a least-cost path's moves (Dijkstra on the preset's moves and costs)
    and, per plan, its runs in the
    experiment command's format with ``path_length_m``, ``path_cost`` (on the preset's costs,
    for both plans), ``min_clearance_m``, ``mean_clearance_m`` and
    ``min_clearance_between_ends_m`` (start and goal left out) added.
    """
    warm_up()
    problem = load_problem(name, maps_dir)
    grid, geometry = problem.grid, problem.geometry
    obstacles = obstacle_centres(problem)
    preset = plan_config('cost_aware')
    travel = travel_costs(grid, preset)
    plans = {}
    for plan in PLANS:
        runs = []
        for seed in seeds:
            run = run_once(grid, plan_config(plan, seed), time_convergence=False)
            run.update(plan_measures(run['path'], geometry, travel, obstacles))
            # Start and goal lie beside walls (chosen far apart): the least clearance between.
            inner = plan_measures(run['path'] and run['path'][1:-1], geometry, travel, obstacles)
            run['min_clearance_between_ends_m'] = inner['min_clearance_m']
            runs.append(run)
        plans[plan] = runs
    least = least_cost_path(grid, preset.connectivity, travel)
    return {'kind': 'plans', 'scene': name, 'rows': grid.rows, 'cols': grid.cols,
            'resolution': geometry.resolution, 'shortest_moves': shortest_path_length(grid),
            'least_cost_m': None if least is None else round(least[0] * geometry.resolution, 6),
            'least_cost_moves': None if least is None else len(least[1]) - 1, 'plans': plans}


def plan_row(result: Dict[str, Any], plan: str) -> Dict[str, Any]:
    """Return what a table row reads of one plan: seed 0's measures, the median time, optimal."""
    runs = result['plans'][plan]
    first = runs[0]
    if plan == 'shortest':
        optimal = first['path_length'] is not None and \
            first['path_length'] == result['shortest_moves']
    else:
        optimal = first['path_cost'] is not None and result['least_cost_m'] is not None and \
            math.isclose(first['path_cost'], result['least_cost_m'], rel_tol=0.0,
                         abs_tol=COST_TOLERANCE_M)
    return {'map': result['scene'], 'plan': plan, 'moves': first['path_length'],
            'path_length_m': first['path_length_m'], 'path_cost': first['path_cost'],
            'min_clearance_m': first['min_clearance_m'],
            'min_clearance_between_ends_m': first['min_clearance_between_ends_m'],
            'mean_clearance_m': first['mean_clearance_m'],
            'seconds': statistics.median(run['run_time_s'] + run['setup_s'] for run in runs),
            'optimal': optimal,
            'repeats': all(run['path'] == first['path'] for run in runs)}


def rows(results: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """Return every map's two rows, shortest first."""
    return [plan_row(result, plan) for result in results for plan in PLANS]


def _metres(value, digits: int) -> str:
    return '-' if value is None else f'{value:.{digits}f}'


def table_lines(results: List[Dict[str, Any]]) -> List[str]:
    """Tabulate both plans of every map."""
    lines = ['| map | grid (cols x rows) | plan | moves | length (m) | cost (m) | min clearance '
             '(m) | min clearance between the ends (m) | mean clearance (m) | learner seconds '
             '| optimal by its yardstick |', '|---|---|---|---|---|---|---|---|---|---|---|']
    by_map = {result['scene']: result for result in results}
    for row in rows(results):
        result = by_map[row['map']]
        if row['plan'] == 'shortest':
            best = result['shortest_moves']
            yardstick = 'shortest: BFS ' + ('no path' if best is None else f'{best} moves')
        else:
            best = result['least_cost_m']
            yardstick = 'least cost: Dijkstra ' + ('no path' if best is None else f'{best:.3f} m')
        lines.append(
            f'| {row["map"]} | {result["cols"]} x {result["rows"]} at '
            f'{result["resolution"]:g} m | {PLANS[row["plan"]][0]} | {row["moves"]} | '
            f'{_metres(row["path_length_m"], 2)} | {_metres(row["path_cost"], 2)} | '
            f'{_metres(row["min_clearance_m"], 3)} | '
            f'{_metres(row["min_clearance_between_ends_m"], 3)} | '
            f'{_metres(row["mean_clearance_m"], 3)} | '
            f'{row["seconds"]:.4f} | {"yes" if row["optimal"] else "no"} ({yardstick}) |')
    return lines


def _span(values: List[float], unit: str) -> str:
    low, high = min(values), max(values)
    return f'{low:+.3g}{unit}' if f'{low:+.3g}' == f'{high:+.3g}' else \
        f'{low:+.3g}{unit} to {high:+.3g}{unit}'


def summary_sentence(results: List[Dict[str, Any]]) -> str:
    """Say, from the numbers, what the cost-aware plan gives and costs against the shortest."""
    pairs = [(plan_row(result, 'shortest'), plan_row(result, 'cost_aware'))
             for result in results]
    pairs = [(short, aware) for short, aware in pairs
             if short['path_length_m'] is not None and aware['path_length_m'] is not None]
    if not pairs:
        return 'No map had both plans.'
    least = sum(1 for _, aware in pairs if aware['optimal'])
    clearer = [aware['map'] for short, aware in pairs
               if aware['mean_clearance_m'] > short['mean_clearance_m']]
    lengths = [100.0 * (aware['path_length_m'] / short['path_length_m'] - 1.0)
               for short, aware in pairs]
    gains = [aware['mean_clearance_m'] - short['mean_clearance_m'] for short, aware in pairs]
    costs = [100.0 * (aware['path_cost'] / short['path_cost'] - 1.0) for short, aware in pairs]
    key = 'min_clearance_between_ends_m'
    wider = sum(1 for short, aware in pairs if None not in (short[key], aware[key]) and
                aware[key] > short[key])
    repeated = all(short['repeats'] and aware['repeats'] for short, aware in pairs)
    return (f'The cost-aware plan costs what Dijkstra finds on {least} of {len(pairs)} maps. '
            f"Its mean clearance is above the shortest plan's on {len(clearer)} of "
            f'{len(pairs)} maps (by {_span(gains, " m")}), its length {_span(lengths, " %")} '
            'against it (diagonals shorten, '
            f'keeping off the walls lengthens) and its cost {_span(costs, " %")}. Its least '
            f"clearance between start and goal is above the shortest plan's on {wider} of "
            f'{len(pairs)} maps. '
            + ('Every seed gave the same plans.' if repeated else
               'Some seeds gave other plans than seed 0 (the table reads seed 0).'))


def section_lines(results: List[Dict[str, Any]], figures: List[str], nav2: bool) -> List[str]:
    """Compose the plans section of table.md."""
    lines = ['## Plans a robot would drive: cost-aware 8-connected beside 4-connected shortest',
             '',
             "The preset's learner plans twice on each planning grid (robot radius "
             f'{ROBOT_RADIUS:g} m): with `msg_configs/{PRESET}` changed to 4 moves without '
             'costs (`connectivity` 4, `inflation_radius` 0: the shortest path), and with the '
             "preset as it is (8 moves without corner cutting, nav2's inflation costs: "
             '`inflation_radius` 0.55 m, `cost_scaling_factor` 3, `cost_travel_multiplier` 2; '
             'docs/real_maps.md). Maps: '
             + ("nav2's (`tb3_sandbox`, `depot`, depot at 0.1 m) and " if nav2 else
                'the nav2 maps of ../shared/maps are absent here, so only ')
             + f'drawn ones read as map files ({", ".join(DRAWN_MAPS)}: an office of rooms, '
             'doors and desks at 0.05 m, a warehouse of racks and aisles at 0.03 m), start and '
             "goal as in the section above. Both plans are measured on the preset's costs "
             '(`aeq_ros/core/maps/plan_measures.py`, as `experiment` reports them): *length* in '
             "metres; *cost*: each move's length times 1 + 2 x cost(entered cell) / 252; "
             "*clearance*: from each pose to the nearest centre of the map's obstacle cells "
             '(occupied or unknown), least, least between the ends (start and goal, chosen far '
             'apart, lie beside walls, so the least of a whole plan is often at one of them) and '
             f'mean. *Learner seconds*: setup and training, median of {SEEDS} seeds (the '
             "preset's learner draws no random number: every seed gives the same plan), "
             'measured while the '
             'report runs its other blocks on the same cores: they vary with the load (`make '
             'bench` times the learners alone). The yardstick of the shortest plan is the '
             'breadth-first search, that of the cost-aware plan the compiled Dijkstra on the '
             'same moves and costs (`search.least_cost_path`), to within '
             f'{COST_TOLERANCE_M:g} m. In the pictures the costs are the faint background, the '
             'blocked planning cells orange.', '']
    lines += table_lines(results)
    lines += ['', summary_sentence(results), '']
    lines += [f'![{name}]({name})' for name in figures]
    return lines + ['']
