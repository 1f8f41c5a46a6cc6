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
The report's benchmark section: a small sweep in the Moving AI format on the project's maps.

A few maps of each kind the project generates (random, maze, office, aisles) are written as
``.map`` + ``.scen`` (research.benchmark_set) and swept as ``experiment --scen`` sweeps them,
in this process; the section gives suboptimality and time per bucket, learner by learner, and a
picture of both. Its runs are ``benchmark.jsonl``, the sweep's own format.
"""

import math
import os
import statistics
import tempfile
from typing import Any, Dict, List, Sequence, Tuple

from aeq_ros.research.benchmark_set import BUCKET_WIDTH, write_set
from aeq_ros.research.cluster import run_serial
from aeq_ros.research.results import ResultsFile
from aeq_ros.research.tasks import make_tasks
from matplotlib.figure import Figure

SPECS = ('random:40x40:0.2:1', 'random:40x40:0.3:2', 'maze:41x41:1', 'maze:41x41:2',
         'office:260x160:1', 'office:260x160:2', 'aisles:120x80:1', 'aisles:120x80:2')
SCENARIOS = 10
SET_SEED = 24
# go_explore on the benchmark's 8 moves; dyna_aeq, the fastest of the paper's kind, on its 4
# (its plans can be octile-optimal only where a 4-move path is as short).
ALGORITHMS = ('go_explore', 'dyna_aeq')
SEEDS = range(2)
RESULTS = 'benchmark.jsonl'
FIGURE = 'benchmark.png'
# Buckets shown together in the table and the picture: 5 buckets, 20 units of optimal length.
BUCKET_GROUP = 5
COLOURS = {'go_explore': '#e6007e', 'dyna_aeq': '#9467bd'}
DPI = 90


def run(out: str, specs: Sequence[str] = SPECS, scenarios: int = SCENARIOS,
        seeds: Sequence[int] = SEEDS) -> List[Dict[str, Any]]:
    """Write the benchmark set (in a temporary folder), sweep it; the records, in order."""
    path = os.path.join(out, RESULTS)
    if os.path.exists(path):
        os.remove(path)  # the report is written afresh
    results = ResultsFile(path)
    with tempfile.TemporaryDirectory(prefix='aeq_ros_benchmark_') as folder:
        tasks = make_tasks(write_set(folder, specs, scenarios, SET_SEED), ALGORITHMS, seeds,
                           {})
        for record in run_serial(tasks):
            results.add(record)
    results.close()
    return [results.records[task.key] for task in tasks]


def _kind(map_name: str) -> str:
    return map_name.split('_', 1)[0]


def by_bucket(records: List[Dict[str, Any]]) -> Dict[Tuple[str, int], Dict[str, Any]]:
    """
    Summarise the runs per learner and group of BUCKET_GROUP buckets (keyed by its first).

    Each row: runs, those that reached the goal, optimal runs, mean suboptimality, median time.
    """
    groups: Dict[Tuple[str, int], List[Dict[str, Any]]] = {}
    for record in records:
        first = record['bucket'] // BUCKET_GROUP * BUCKET_GROUP
        groups.setdefault((record['algorithm'], first), []).append(record)
    rows = {}
    for key, runs in sorted(groups.items()):
        reached = [run for run in runs if run['success']]
        rows[key] = {
            'runs': len(runs), 'reached': len(reached),
            'optimal': sum(1 for run in runs if run['optimal']),
            # At least 0: the file's lengths are rounded (8 decimals).
            'suboptimality': max(0.0, statistics.fmean(
                run['path_length'] / run['optimal_length'] - 1 for run in reached))
            if reached else None,
            'time_s': statistics.median(run['setup_s'] + run['run_time_s'] for run in runs)}
    return rows


def figure(records: List[Dict[str, Any]], out: str) -> str:
    """Suboptimality and time per bucket, one line per learner; return the file name."""
    rows = by_bucket(records)
    drawing = Figure(figsize=(10, 3.8))
    left, right = drawing.add_subplot(1, 2, 1), drawing.add_subplot(1, 2, 2)
    for algorithm in ALGORITHMS:
        buckets = sorted(bucket for name, bucket in rows if name == algorithm)
        chosen = [rows[(algorithm, bucket)] for bucket in buckets]
        # A group where no run reached the goal has no suboptimality: a gap, not a 0.
        left.plot(buckets, [math.nan if row['suboptimality'] is None else
                            100 * row['suboptimality'] for row in chosen], marker='o',
                  color=COLOURS[algorithm], label=algorithm)
        right.semilogy(buckets, [1e3 * row['time_s'] for row in chosen], marker='o',
                       color=COLOURS[algorithm], label=algorithm)
    left.set_xlabel(f'first bucket of {BUCKET_GROUP} (octile optimal length // 4)')
    left.set_ylabel('mean suboptimality of the plans, %')
    right.set_xlabel(f'first bucket of {BUCKET_GROUP} (octile optimal length // 4)')
    right.set_ylabel('median setup + run time, ms')
    left.legend(fontsize=8)
    right.legend(fontsize=8)
    drawing.suptitle(f'The benchmark sweep: {len(SPECS)} generated maps in the Moving AI '
                     f'format, {SCENARIOS} scenarios each, {len(SEEDS)} seeds', fontsize=10)
    drawing.tight_layout()
    drawing.savefig(os.path.join(out, FIGURE), dpi=DPI)
    return FIGURE


def section_lines(records: List[Dict[str, Any]], figure_name: str, seconds: float) -> List[str]:
    """Return the section's text: what was swept, the table per bucket, the picture."""
    kinds = sorted({_kind(record['map']) for record in records})
    lines = ['## Benchmark sweep: the Moving AI format on generated maps', '',
             f'{len(SPECS)} maps the project generates ({", ".join(kinds)}: '
             f'{", ".join(f"`{spec}`" for spec in SPECS)}), written as `.map` + `.scen` '
             f'({SCENARIOS} start/goal pairs each, drawn with seed {SET_SEED}, bucket = octile '
             'optimal length // 4) and swept as `experiment --scen` does: '
             f'{len(records)} runs ({", ".join(ALGORITHMS)} x seeds '
             f'{SEEDS.start}..{SEEDS.stop - 1}) in {seconds:.1f} s, every run in '
             f"[{RESULTS}]({RESULTS}). go_explore plans on the benchmark's 8 moves; dyna_aeq "
             "keeps the paper's 4, so its plans are octile-optimal only where a 4-move path "
             "is as short. Optimal: within 1e-4 of the file's length (relative). "
             'Suboptimality: path length / optimal length - 1, over the runs that reached the '
             'goal; time: setup + run of the learner alone.', '',
             '| learner | buckets | optimal length | runs | reached the goal | optimal | '
             'mean suboptimality | median time |', '|---|---|---|---|---|---|---|---|']
    for (algorithm, bucket), row in by_bucket(records).items():
        last = bucket + BUCKET_GROUP - 1
        suboptimality = '-' if row['suboptimality'] is None else \
            f"{100 * row['suboptimality']:.2f} %"
        lines.append(f'| {algorithm} | {bucket}-{last} | '
                     f'{BUCKET_WIDTH * bucket}-{BUCKET_WIDTH * (last + 1)} | '
                     f"{row['runs']} | {row['reached']} | "
                     f"{row['optimal']} | {suboptimality} | {1e3 * row['time_s']:.2f} ms |")
    lines += ['', f'![Suboptimality and time per bucket]({figure_name})', '']
    return lines
