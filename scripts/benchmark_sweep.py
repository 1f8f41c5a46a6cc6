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
Benchmark the sweep (experiment --scen): overhead, throughput, go_explore beside A*.

Its overhead per scenario, its throughput on 1 and 2 local Dask workers, and go_explore on maps
of every kind beside a compiled octile A*.

    python scripts/benchmark_sweep.py [--repeats 3] [--scenarios 20] [--big N]

- overhead: a serial sweep of small go_explore runs, results file written as the command writes
  it; per scenario, the wall time less the learner's own setup and run (the median of
  --repeats);
- throughput: the same go_explore tasks on a LocalCluster of 1 and one of 2 worker processes
  (127.0.0.1), taking turns, from the first task sent to the last result, workers warmed up
  before; the ratio of the two (median of --repeats);
- per kind (random, maze, office, aisles; one map each, --scenarios scenarios): go_explore's
  optimal count, its median setup + run time, and the median time of a compiled octile A*
  written here (numba, a binary heap), measured in the same run, and their ratio;
- ``--big N`` (instead of the above): N go_explore scenarios on 512 x 512 maps, one
  `experiment --scen` command in a child process with a results file in ``--folder`` (run it
  again: it resumes), and its throughput.
"""

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

from aeq_ros.core.learning.trainer import warm_up
from aeq_ros.core.maps.movingai import is_optimal, load_map, load_scen
from aeq_ros.research.benchmark_set import write_set
from aeq_ros.research.cluster import local_cluster, run_dask, run_serial
from aeq_ros.research.results import ResultsFile
from aeq_ros.research.tasks import make_tasks
from numba import njit
import numpy as np

KIND_SPECS = ('random:256x256:0.25:1', 'maze:255x255:1', 'office:420x300:1',
              'aisles:300x200:1')
SMALL_SPECS = ('random:24x24:0.2:1', 'random:24x24:0.2:2')
THROUGHPUT_SPECS = ('random:128x128:0.25:3', 'maze:127x127:3')
BIG_SPECS = (tuple(f'{kind}:512x512:{seed}' for kind in ('maze', 'office', 'aisles')
                   for seed in (1, 2))
             + tuple(f'random:512x512:0.25:{seed}' for seed in (1, 2, 3, 4)))


@njit(cache=True)
def octile_astar(blocked, start_row, start_col, goal_row, goal_col):
    """Return the least cost by A* on 8 moves, no corner cutting, octile heuristic (inf: none)."""
    rows, cols = blocked.shape
    cells = rows * cols
    cost = np.full(cells, np.inf)
    closed = np.zeros(cells, dtype=np.bool_)
    heap_key = np.empty(8 * cells + 1)
    heap_cell = np.empty(8 * cells + 1, dtype=np.int64)
    root2 = math.sqrt(2.0)
    start, goal = start_row * cols + start_col, goal_row * cols + goal_col
    cost[start] = 0.0
    heap_key[0], heap_cell[0], size = 0.0, start, 1
    while size > 0:
        cell = heap_cell[0]
        size -= 1
        key, moved = heap_key[size], heap_cell[size]
        at = 0
        while True:  # sift the last entry down from the root
            child = 2 * at + 1
            if child >= size:
                break
            if child + 1 < size and heap_key[child + 1] < heap_key[child]:
                child += 1
            if heap_key[child] >= key:
                break
            heap_key[at], heap_cell[at] = heap_key[child], heap_cell[child]
            at = child
        heap_key[at], heap_cell[at] = key, moved
        if closed[cell]:
            continue
        if cell == goal:
            return cost[goal]
        closed[cell] = True
        row, col = cell // cols, cell % cols
        for d_row in range(-1, 2):
            for d_col in range(-1, 2):
                next_row, next_col = row + d_row, col + d_col
                if (d_row == 0 and d_col == 0) or next_row < 0 or next_col < 0 or \
                        next_row >= rows or next_col >= cols or blocked[next_row, next_col]:
                    continue
                if d_row != 0 and d_col != 0 and (blocked[row, next_col] or
                                                  blocked[next_row, col]):
                    continue
                reached = next_row * cols + next_col
                step = root2 if d_row != 0 and d_col != 0 else 1.0
                if cost[cell] + step >= cost[reached]:
                    continue
                cost[reached] = cost[cell] + step
                low, high = abs(goal_row - next_row), abs(goal_col - next_col)
                if low > high:
                    low, high = high, low
                key = cost[reached] + high - low + root2 * low
                at = size
                size += 1
                while at > 0 and heap_key[(at - 1) // 2] > key:  # sift up
                    parent = (at - 1) // 2
                    heap_key[at], heap_cell[at] = heap_key[parent], heap_cell[parent]
                    at = parent
                heap_key[at], heap_cell[at] = key, reached
    return np.inf


def overhead(folder: str, repeats: int) -> float:
    """Return the median per-scenario cost (s) of a serial sweep, results file and all."""
    tasks = make_tasks(write_set(folder, SMALL_SPECS, 100, 1), ['go_explore'], [0], {})
    list(run_serial(tasks[:2]))  # warm: the kernels and the maps
    found = []
    for repeat in range(repeats):
        results = ResultsFile(os.path.join(folder, f'overhead{repeat}.jsonl'))
        began = time.perf_counter()
        for record in run_serial(tasks):
            results.add(record)
        wall = time.perf_counter() - began
        results.close()
        learner = sum(record['setup_s'] + record['run_time_s']
                      for record in results.records.values())
        found.append((wall - learner) / len(tasks))
    return statistics.median(found)


def throughput(folder: str, repeats: int) -> tuple:
    """
    Return the median runs per second of the same tasks on 1 and on 2 worker processes.

    Both clusters are up at once and take turns, so that a change of the machine's load
    between the two weighs on both.
    """
    from distributed import Client
    tasks = make_tasks(write_set(folder, THROUGHPUT_SPECS, 60, 3), ['go_explore'], range(2), {})
    rates = {1: [], 2: []}
    with local_cluster(1) as one, Client(one) as first, local_cluster(2) as two, \
            Client(two) as second:
        for client in (first, second):
            client.run(warm_up)
        for _ in range(repeats):
            for workers, client in ((1, first), (2, second)):
                began = time.perf_counter()
                done = sum(1 for _ in run_dask(tasks, client))
                rates[workers].append(done / (time.perf_counter() - began))
    return statistics.median(rates[1]), statistics.median(rates[2])


def kinds_table(folder: str, scenarios: int) -> list:
    """Per kind: go_explore's optimal count and median time, A*'s median time, the ratio."""
    rows = []
    for scen in write_set(folder, KIND_SPECS, scenarios, 7):
        tasks = make_tasks([scen], ['go_explore'], [0], {})
        records = list(run_serial(tasks))
        blocked = load_map(tasks[0].map_path).blocked
        astar_times, astar_right = [], 0
        for scenario in load_scen(scen):
            octile_astar(blocked, 0, 0, 0, 0)  # compiled before timing
            times = []
            for _ in range(3):
                began = time.perf_counter()
                length = octile_astar(blocked, *scenario.start, *scenario.goal)
                times.append(time.perf_counter() - began)
            astar_times.append(statistics.median(times))
            astar_right += is_optimal(length, scenario.optimal_length)
        learner = statistics.median(r['setup_s'] + r['run_time_s'] for r in records)
        astar = statistics.median(astar_times)
        rows.append((os.path.basename(scen)[:-5], blocked.shape, len(records),
                     sum(r['optimal'] for r in records), astar_right, learner, astar))
    return rows


def big_sweep(folder: str, count: int, workers: int) -> None:
    """Run ``count`` scenarios on 512 x 512 maps as one `experiment --scen` command."""
    big = os.path.join(folder, 'big')
    per_map = math.ceil(count / len(BIG_SPECS))
    scens = sorted(os.path.join(big, name) for name in os.listdir(big)
                   if name.endswith('.scen')) if os.path.isdir(big) else []
    if len(scens) != len(BIG_SPECS):  # a resumed sweep keeps the set it began with
        scens = write_set(big, BIG_SPECS, per_map, 11)
        print(f'wrote {len(scens)} maps with {per_map} scenarios each', flush=True)
    results = os.path.join(folder, 'big.jsonl')
    command = [sys.executable, '-m', 'aeq_ros.experiment', '--scen', *scens, '--results',
               results, '--workers', str(workers)]
    print('running:', ' '.join(command), flush=True)
    began = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    seconds = time.perf_counter() - began
    with open(results, encoding='utf-8') as stream:
        runs = sum(1 for _ in stream)
    print(f'big sweep: {runs} runs on 512 x 512 maps in {seconds:.1f} s with {workers} '
          f'workers: {runs / seconds:.1f} runs/s (results: {results})')


def main() -> int:
    """Run the benchmark and print its figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeats', type=int, default=3)
    parser.add_argument('--scenarios', type=int, default=20)
    parser.add_argument('--big', type=int, default=0, metavar='N')
    parser.add_argument('--folder', help='keep the maps and results here (default: a '
                        'temporary folder)')
    args = parser.parse_args()
    warm_up()
    with tempfile.TemporaryDirectory(prefix='aeq_ros_sweep_') as temporary:
        folder = args.folder or temporary
        os.makedirs(folder, exist_ok=True)
        if args.big:
            big_sweep(folder, args.big, 2)
            return 0
        print(f'overhead per scenario (serial, median of {args.repeats}): '
              f'{1e3 * overhead(os.path.join(folder, "small"), args.repeats):.3f} ms',
              flush=True)
        one, two = throughput(os.path.join(folder, 'rate'), args.repeats)
        print(f'throughput (go_explore, 128 x 128 maps, median of {args.repeats}): 1 worker '
              f'{one:.1f} runs/s, 2 workers {two:.1f} runs/s, ratio {two / one:.2f}', flush=True)
        print('\n| map | size (columns x rows) | runs | go_explore optimal | A* optimal | '
              'go_explore median setup + run | A* median | ratio |\n|' + '---|' * 8)
        for name, shape, runs, optimal, astar_right, learner, astar in kinds_table(
                os.path.join(folder, 'kinds'), args.scenarios):
            print(f'| {name} | {shape[1]} x {shape[0]} | {runs} | {optimal}/{runs} | '
                  f'{astar_right}/{runs} | {1e3 * learner:.2f} ms | {1e3 * astar:.3f} ms | '
                  f'{learner / astar:.1f} |', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
