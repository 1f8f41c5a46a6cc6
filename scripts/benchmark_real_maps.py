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
Benchmark prioritized_sweeping (learner_real_maps.yaml) on real and generated maps.

    python scripts/benchmark_real_maps.py [--seeds 10] [--repeats 5] [--no-node] [--quick]

For each map it builds the planning grid (robot_radius 0.15 on the nav2 maps), picks a start
and a goal far apart (two breadth-first sweeps; the learner never sees them), and trains one
run per seed with the preset's settings. It prints, per map: the grid, the optimum, how many
seeds ended on a shortest path, the median episodes and seconds, the median time of the
project's breadth-first search on the same planning grid (--repeats runs) and the ratio of the
two, measured in this same invocation. Then the memory of a 1000 x 1000 run's arrays and this
process's peak, and (unless --no-node) map arrival to final plan in a real learner node.
The nav2 maps come from ../shared/maps and are skipped when it is absent.
"""

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time

from aeq_ros.core.config import derive_for_grid
from aeq_ros.core.grid import Grid
from aeq_ros.core.learners import Trainer, warm_up
from aeq_ros.core.map_problems import bfs_seconds, map_file_problem, NAV2_MAPS, preset_config
from aeq_ros.core.scenes import load_scene
from aeq_ros.core.search import shortest_path_length
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED_MAPS = os.path.join(REPO, os.pardir, 'shared', 'maps')
PRESET = os.path.join(REPO, 'msg_configs', 'learner_real_maps.yaml')
GENERATED = ('random:100x100:0.1:1', 'random:316x316:0.1:2', 'maze:101x101:3',
             'random:1000x1000:0.1:4')
QUICK = ('random:100x100:0.1:1', 'maze:51x51:3')


def measure(name: str, grid: Grid, resolution: float, seeds: int, repeats: int) -> dict:
    """Train one run per seed; return the row of the table."""
    optimum = shortest_path_length(grid)
    episodes, seconds, optimal = [], [], 0
    for seed in range(seeds):
        config = derive_for_grid(preset_config(PRESET, seed=seed, max_training_s=0.0), grid.rows,
                                 grid.cols)[0]
        trainer = Trainer(grid, config)
        began = time.perf_counter()
        trainer.train()
        seconds.append(time.perf_counter() - began)
        episodes.append(trainer.episode)
        path = trainer.final_path()
        optimal += path is not None and len(path) - 1 == optimum
    bfs = bfs_seconds(grid, repeats)[0]
    return {'map': name, 'resolution': resolution, 'cols': grid.cols, 'rows': grid.rows,
            'free': int((~grid.blocked).sum()), 'optimum': optimum, 'optimal': optimal,
            'seeds': seeds, 'episodes': statistics.median(episodes),
            'seconds': statistics.median(seconds), 'bfs_seconds': bfs,
            'ratio': statistics.median(seconds) / bfs}


def print_table(rows) -> None:
    """Print the rows as a Markdown table."""
    print('| map | resolution | grid (cols x rows) | free cells | optimum (moves) | optimal '
          'seeds | median episodes | median learner time | median BFS time | ratio |')
    print('|' + '---|' * 10)
    for row in rows:
        print(f"| {row['map']} | {row['resolution']:g} m | {row['cols']} x {row['rows']} | "
              f"{row['free']} | {row['optimum']} | {row['optimal']}/{row['seeds']} | "
              f"{row['episodes']:g} | {row['seconds'] * 1e3:.1f} ms | "
              f"{row['bfs_seconds'] * 1e3:.3f} ms | {row['ratio']:.0f}x |")


def memory_report() -> None:
    """Print what the arrays of a run on a 10^6-cell grid take, and this process's peak."""
    grid = load_scene('random:1000x1000:0.1:4')
    trainer = Trainer(grid, derive_for_grid(preset_config(PRESET), grid.rows, grid.cols)[0])
    arrays = [value for value in vars(trainer).values() if isinstance(value, np.ndarray)]
    arrays += list(trainer.history.values())
    total = sum(array.nbytes for array in arrays) + grid.blocked.nbytes
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f'memory: a 1000 x 1000 run holds {total / 2**20:.0f} MiB of arrays (Q-table, model, '
          f'heap, paths, the per-episode history of its {trainer.config.episodes}-episode '
          f'budget); this process peaked at {peak:.0f} MiB')


def node_timing(cases, repeats: int) -> None:
    """Time a learner node: map to plan, or a get_plan request (scripts/node_plan_time.py)."""
    script = os.path.join(REPO, 'scripts', 'node_plan_time.py')
    for spec, *options in cases:
        if not spec.startswith(('random:', 'maze:', 'scene')) and not os.path.isdir(SHARED_MAPS):
            continue
        result = subprocess.run([sys.executable, '-m', 'aeq_ros.rosenv', sys.executable, script,
                                 spec, str(repeats)] + options, capture_output=True, text=True,
                                cwd=REPO)
        print(result.stdout.strip() or f'{spec}: failed: {result.stderr.strip()[-300:]}')


def main() -> None:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seeds', type=int, default=10)
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--no-node', action='store_true', help='skip the node timing')
    parser.add_argument('--quick', action='store_true', help='two small maps, 3 seeds')
    args = parser.parse_args()
    warm_up()
    seeds = 3 if args.quick else args.seeds
    rows = []
    if os.path.isdir(SHARED_MAPS) and not args.quick:
        for name, source, planning_resolution in NAV2_MAPS:
            problem = map_file_problem(os.path.join(SHARED_MAPS, source), planning_resolution,
                                       name=source)
            rows.append(measure(name, problem.grid, problem.geometry.resolution, seeds,
                                args.repeats))
    else:
        print(f'{SHARED_MAPS} is absent (or --quick): the nav2 maps are skipped')
    for spec in QUICK if args.quick else GENERATED:
        rows.append(measure(spec, load_scene(spec), 1.0, seeds, args.repeats))
    print_table(rows)
    if not args.quick:
        memory_report()
    if not args.no_node:
        node_timing((('scene1', '--get-plan'),) if args.quick else
                    (('tb3_sandbox',), ('random:316x316:0.1:2',), ('random:1000x1000:0.1:4',),
                     ('scene1', '--get-plan'), ('tb3_sandbox', '--get-plan'),
                     ('depot', '--get-plan')), 3 if args.quick else args.repeats)


if __name__ == '__main__':
    main()
