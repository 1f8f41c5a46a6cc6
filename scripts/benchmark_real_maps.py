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
Benchmark the real-maps learners against breadth-first search, on real and drawn maps.

    python scripts/benchmark_real_maps.py [--seeds 10] [--repeats 5] [--no-node] [--quick]
                                          [--sweeping-large]

For each map it builds the planning grid (robot_radius 0.15 on nav2's maps and the drawn office
and warehouse maps, at the resolution they are drawn for), picks a start and a goal far apart
(two breadth-first sweeps; the learner never sees them), and for both directions trains
go_explore (learner_real_maps.yaml) once per seed, and prioritized sweeping (the preset before
it; three seeds, and not on maps of 500,000 cells or more unless --sweeping-large). It prints,
per map, direction and learner: the grid, free cells, the optimum, how many seeds ended on a
shortest path, the median seconds with the trainer's setup and the setup alone, the median time
of the compiled breadth-first search on the same grid (--repeats runs, its arrays made
beforehand) and the ratio of the two, all measured in this one invocation. Then how far a time
cap overshoots, the memory of a go_explore run on the largest map, and (unless --no-node) map
arrival to final plan in a real learner node (scripts/node_plan_time.py). nav2's maps come from
../shared/maps and are skipped when it is absent.
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time

from aeq_ros.core.config import derive_for_grid
from aeq_ros.core.learning.trainer import new_trainer, travel_costs, warm_up
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.map_problems import (bfs_seconds, drawn_map_problem, map_file_problem,
                                            MapProblem, NAV2_MAPS, obstacle_centres, preset_config,
                                            SHORTEST_CHANGES)
from aeq_ros.core.maps.plan_measures import plan_measures
from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import least_cost_path, shortest_path_length
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED_MAPS = os.path.join(REPO, os.pardir, 'shared', 'maps')
PRESET = os.path.join(REPO, 'msg_configs', 'learner_real_maps.yaml')
# Drawn maps (office rooms and doors at 0.05 m, warehouse aisles at 0.03 m) and generated ones.
DRAWN = ('office:420x300:1', 'office:1400x1000:2', 'aisles:1006x1674:1')
GENERATED = ('random:316x316:0.1:2', 'maze:101x101:3', 'random:1000x1000:0.1:4')
QUICK = ('office:420x300:1', 'maze:51x51:3')
SWEEPING_SEEDS = 3
LARGE_CELLS = 500_000
# learner: (changes to the preset, yardstick): BFS for the 4-connected shortest path, Dijkstra
# on the same moves and costs for the preset's 8-connected least-cost path.
LEARNERS = {
    'go_explore, 4 moves': (SHORTEST_CHANGES, 'BFS'),
    'go_explore (preset: 8 moves, costs)': ({}, 'Dijkstra'),
    'prioritized_sweeping': (dict(SHORTEST_CHANGES, algorithm='prioritized_sweeping',
                                  planning_steps=0), 'BFS'),
}
PRESET_LEARNER = 'go_explore (preset: 8 moves, costs)'
LEAST_COST_TOLERANCE = 1e-3  # a plan within 0.1 % of Dijkstra's cost counts as least-cost


def problems(quick: bool):
    """Yield (name, resolution, grid, obstacle centres) for every map of the benchmark."""
    if os.path.isdir(SHARED_MAPS) and not quick:
        for name, source, planning_resolution in NAV2_MAPS:
            problem = map_file_problem(os.path.join(SHARED_MAPS, source), planning_resolution,
                                       name=source)
            yield name, problem.geometry, problem.grid, obstacle_centres(problem)
    else:
        print(f'{SHARED_MAPS} is absent (or --quick): the nav2 maps are skipped')
    for spec in QUICK if quick else DRAWN + GENERATED:
        if spec.startswith(('office:', 'aisles:')):
            problem = drawn_map_problem(spec)
        else:
            grid = load_scene(spec)
            problem = MapProblem(grid, GridGeometry(1.0, 0.0, 0.0, 0.0, grid.rows, grid.cols))
        yield spec, problem.geometry, problem.grid, obstacle_centres(problem)


def config_for(learner: str, grid: Grid, seed: int, **changes):
    """Return one run's settings: the preset, changed for the learner, derived for the grid."""
    config = preset_config(PRESET, **dict({'seed': seed, 'max_training_s': 0.0},
                                          **LEARNERS[learner][0], **changes))
    return derive_for_grid(config, grid.rows, grid.cols)[0]


def yardstick(learner: str, grid: Grid, repeats: int):
    """Return (the optimum, its median seconds) by the learner's yardstick on this grid."""
    config = config_for(learner, grid, 0)
    if LEARNERS[learner][1] == 'BFS':
        return shortest_path_length(grid), bfs_seconds(grid, repeats)[0]
    travel = travel_costs(grid, config)
    times = []
    for _ in range(repeats + 1):  # the first loads the compiled search
        began = time.perf_counter()
        found = least_cost_path(grid, config.connectivity, travel)
        times.append(time.perf_counter() - began)
    return found[0], statistics.median(times[1:])


def measure(learner: str, grid: Grid, geometry: GridGeometry, occupied_xy: np.ndarray,
            seeds: int, optimum: float) -> dict:
    """Train one run per seed; return the counts, median times (setup included), measures."""
    seconds, setups, optimal, measures = [], [], 0, {}
    for seed in range(seeds):
        began = time.perf_counter()
        trainer = new_trainer(grid, config_for(learner, grid, seed))
        trainer.train()
        seconds.append(time.perf_counter() - began)
        setups.append(trainer.setup_s)
        path = trainer.final_path()
        measures = plan_measures(path, geometry, trainer.travel, occupied_xy)
        if LEARNERS[learner][1] == 'BFS':
            optimal += path is not None and len(path) - 1 == optimum
        else:
            cost = measures['path_cost'] and measures['path_cost'] / geometry.resolution
            optimal += cost is not None and cost <= optimum * (1 + LEAST_COST_TOLERANCE)
    return dict(measures, learner=learner, optimal=optimal, seeds=seeds,
                seconds=statistics.median(seconds), setup=statistics.median(setups))


def rows_of(name: str, geometry: GridGeometry, grid: Grid, occupied_xy: np.ndarray,
            seeds: int, repeats: int, sweeping_large: bool):
    """Measure both directions of one map with every learner."""
    for direction, oriented in (('forward', grid), ('reverse', Grid(
            grid.blocked, grid.goal, grid.start, name, grid.costs))):
        for learner in LEARNERS:
            large = grid.rows * grid.cols >= LARGE_CELLS
            if learner == 'prioritized_sweeping' and large and not sweeping_large:
                continue
            optimum, best_seconds = yardstick(learner, oriented, repeats)
            row = measure(learner, oriented, geometry, occupied_xy,
                          min(seeds, SWEEPING_SEEDS) if learner == 'prioritized_sweeping'
                          else seeds, optimum)
            yield dict(row, map=name, resolution=geometry.resolution, cols=grid.cols,
                       rows=grid.rows, free=int((~grid.blocked).sum()), optimum=optimum,
                       direction=direction, yardstick=LEARNERS[learner][1],
                       best_seconds=best_seconds, ratio=row['seconds'] / best_seconds)


def print_table(rows) -> None:
    """Print the rows as a Markdown table."""
    print('| map | resolution | grid (cols x rows) | free cells | direction | learner | '
          'optimum | optimal seeds | median s (setup incl.) | median setup s | yardstick | '
          'its median s | ratio | length m | mean clearance m | min clearance m |')
    print('|' + '---|' * 16)
    for row in rows:
        print(f"| {row['map']} | {row['resolution']:g} m | {row['cols']} x {row['rows']} | "
              f"{row['free']} | {row['direction']} | {row['learner']} | {row['optimum']:g} | "
              f"{row['optimal']}/{row['seeds']} | {row['seconds']:.4f} | {row['setup']:.4f} | "
              f"{row['yardstick']} | {row['best_seconds']:.5f} | {row['ratio']:.1f}x | "
              f"{row['path_length_m']:.2f} | {row['mean_clearance_m']:.3f} | "
              f"{row['min_clearance_m']:.3f} |", flush=True)


def direction_cost(rows) -> None:
    """Print, per map, how much more the costlier direction took (the preset)."""
    times = {}
    for row in rows:
        if row['learner'] == PRESET_LEARNER:
            times.setdefault(row['map'], []).append(row['seconds'])
    worst = max((max(pair) / min(pair), name) for name, pair in times.items() if len(pair) == 2)
    print(f'direction: the costlier direction of a map took at most {worst[0]:.2f}x the other '
          f'({worst[1]})')


def cap_overshoot(grid: Grid, caps=(0.005, 0.02, 0.1)) -> None:
    """Print how long go_explore trains under time caps shorter than its run."""
    whole = new_trainer(grid, config_for(PRESET_LEARNER, grid, 0))
    whole.train()
    parts = []
    for cap in caps:
        took = []
        for seed in range(5):
            trainer = new_trainer(grid, config_for(PRESET_LEARNER, grid, seed, max_training_s=cap))
            while not trainer.finished:
                trainer.train(max_seconds=0.02)  # as the node trains: chunks of chunk_seconds
            took.append(trainer.setup_s + trainer.elapsed_s)
        median = statistics.median(took)
        held = 'held' if max(took) <= 1.1 * cap + 0.05 else 'NOT held'
        parts.append(f'cap {cap:g} s: median {median:.4f} s, worst {max(took):.4f} s '
                     f'({held}: within 10 % + 50 ms)')
    print(f'time cap on {grid.name} ({grid.cols} x {grid.rows}; a whole run takes '
          f'{whole.setup_s + whole.elapsed_s:.3f} s): ' + '; '.join(parts))


def memory_report(grid: Grid) -> None:
    """Print what the arrays of a go_explore run on the largest map take, and the peak."""
    trainer = new_trainer(grid, config_for(PRESET_LEARNER, grid, 0))
    trainer.train()
    trainer.value_table()
    arrays = [value for value in vars(trainer).values() if isinstance(value, np.ndarray)]
    arrays += list(trainer.history.values())
    total = sum(array.nbytes for array in arrays) + grid.blocked.nbytes
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f'memory: a go_explore run on {grid.name} ({grid.rows * grid.cols} cells) holds '
          f'{total / 2**20:.0f} MiB of arrays, its views included; this process peaked at '
          f'{peak:.0f} MiB')


def node_timing(cases, repeats: int) -> None:
    """Time a learner node: map to plan, or a get_plan request (scripts/node_plan_time.py)."""
    script = os.path.join(REPO, 'scripts', 'node_plan_time.py')
    for spec, *options in cases:
        if not spec.startswith(('random:', 'maze:', 'scene', 'office:', 'aisles:')) and \
                not os.path.isdir(SHARED_MAPS):
            continue
        result = subprocess.run([sys.executable, '-m', 'aeq_ros.rosenv', sys.executable, script,
                                 spec, str(repeats)] + options, capture_output=True, text=True,
                                cwd=REPO)
        print(result.stdout.strip() or f'{spec}: failed: {result.stderr.strip()[-300:]}',
              flush=True)


def main() -> None:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', type=int, default=10)
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--no-node', action='store_true', help='skip the node timing')
    parser.add_argument('--quick', action='store_true', help='two small maps, 3 seeds')
    parser.add_argument('--sweeping-large', action='store_true',
                        help='run prioritized sweeping on the largest maps too (minutes)')
    args = parser.parse_args()
    warm_up()
    seeds = 3 if args.quick else args.seeds
    rows, largest = [], None  # the largest grid, for the memory line
    for name, geometry, grid, occupied_xy in problems(args.quick):
        rows += list(rows_of(name, geometry, grid, occupied_xy, seeds, args.repeats,
                             args.sweeping_large))
        if largest is None or grid.rows * grid.cols > largest.rows * largest.cols:
            largest = grid
    print_table(rows)
    direction_cost(rows)
    cap_overshoot(load_scene('maze:301x301:5' if args.quick else 'maze:1001x1001:5'))
    if not args.quick:
        memory_report(largest)
    if not args.no_node:
        node_timing((('scene1', '--get-plan'),) if args.quick else
                    (('tb3_sandbox',), ('office:420x300:1',), ('office:1400x1000:2',),
                     ('aisles:1006x1674:1',), ('office:420x300:1', '--get-plan'),
                     ('aisles:1006x1674:1', '--get-plan'), ('depot', '--get-plan')),
                    3 if args.quick else args.repeats)


if __name__ == '__main__':
    main()
