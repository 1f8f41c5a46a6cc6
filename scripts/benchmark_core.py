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
Benchmark the training kernel: steps per second, run times, and the ratio to plain Python.

    python scripts/benchmark_core.py [--repeats 7] [--seeds 20]

For each algorithm and scene it times whole 300-episode runs (one kernel call each, compiled),
then the same code with NUMBA_DISABLE_JIT=1 in a child process: the plain-Python loop of the
same algorithm, measured in the same invocation. Every figure is the median of --repeats
repetitions. A last case measures raw stepping on a 100 x 100 open grid with long episodes,
where per-episode work (schedule, greedy-path extraction) does not dominate.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer, warm_up
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.scenes import load_scene
import numpy as np

ALGORITHMS = ('aeq', 'qlearning', 'sarsa', 'dyna_aeq')
SCENES = ('scene1', 'scene2')


def open_grid() -> Grid:
    """Return a 100 x 100 grid without obstacles, start and goal in opposite corners."""
    return Grid(np.zeros((100, 100), dtype=bool), (0, 0), (99, 99), 'open100')


def measure(case: str, algorithm: str, seeds: int) -> dict:
    """Train ``seeds`` runs of one case; return total steps and seconds, and per-run times."""
    if case == 'open100':
        grid = open_grid()
        settings = {'episodes': 30, 'schedule': 'constant', 'epsilon': 0.0,
                    'max_steps': 100_000}
    else:
        grid = load_scene(case)
        settings = {}
    steps, seconds, run_times = 0, 0.0, []
    for seed in range(seeds):
        trainer = new_trainer(grid, LearnerConfig(algorithm=algorithm, seed=seed, **settings))
        began = time.perf_counter()
        trainer.train()
        elapsed = time.perf_counter() - began
        steps += trainer.env_steps
        seconds += elapsed
        run_times.append(elapsed)
    return {'steps': steps, 'seconds': seconds, 'run_time_s': statistics.median(run_times)}


def child_main(request: str) -> None:
    """Measure one request in this (possibly uncompiled) process and print JSON."""
    case, algorithm, seeds = json.loads(request)
    warm_up()
    print(json.dumps(measure(case, algorithm, seeds)))


def plain_python(case: str, algorithm: str, seeds: int) -> dict:
    """Measure the same code with numba's JIT disabled, in a child process."""
    env = dict(os.environ, NUMBA_DISABLE_JIT='1')
    request = json.dumps([case, algorithm, seeds])
    done = subprocess.run([sys.executable, __file__, '--child', request],
                          env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def main() -> None:
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--repeats', type=int, default=7)
    parser.add_argument('--seeds', type=int, default=20, help='runs per repetition')
    parser.add_argument('--child', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        return child_main(args.child)
    warm_up()
    print(f'median of {args.repeats} repetitions; compiled: {args.seeds} runs per repetition; '
          f'plain Python: {max(1, args.seeds // 10)} runs per repetition')
    print('| case | algorithm | compiled steps/s | plain Python steps/s | ratio | '
          'compiled run time | plain Python run time |')
    print('|---|---|---|---|---|---|---|')
    for case in SCENES + ('open100',):
        for algorithm in ALGORITHMS if case != 'open100' else ('qlearning',):
            compiled = [measure(case, algorithm, args.seeds) for _ in range(args.repeats)]
            plain = [plain_python(case, algorithm, max(1, args.seeds // 10))
                     for _ in range(min(args.repeats, 3))]
            fast = statistics.median(m['steps'] / m['seconds'] for m in compiled)
            slow = statistics.median(m['steps'] / m['seconds'] for m in plain)
            fast_run = statistics.median(m['run_time_s'] for m in compiled)
            slow_run = statistics.median(m['run_time_s'] for m in plain)
            print(f'| {case} | {algorithm} | {fast / 1e6:.1f} M | {slow / 1e6:.3f} M | '
                  f'{fast / slow:.0f}x | {fast_run * 1e3:.2f} ms | {slow_run * 1e3:.0f} ms |',
                  flush=True)


if __name__ == '__main__':
    main()
