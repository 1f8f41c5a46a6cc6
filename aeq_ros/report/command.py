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
The report command: build the blocks of work, run them, and write docs/results/.

    report [--seeds N] [--out DIR] [--jobs J] [--no-scaling] [--no-tuning] [--no-real-maps]
           [--no-benchmark]

Results are put in a fixed order (scenes, variants, maps, settings) before anything is written,
so the files do not depend on which worker finished first.
"""

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
import json
import os
import platform
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional, Tuple

from aeq_ros.core.files import claim_folder, seal_folder
from aeq_ros.core.learning.trainer import warm_up
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.report import benchmark
from aeq_ros.report import figures as draw
from aeq_ros.report import real_map_plans, real_maps
from aeq_ros.report.map_editing import moved_grid
from aeq_ros.report.real_maps_figures import figure_plans, figure_real_map
from aeq_ros.report.runs import merge_scaling, run_task
from aeq_ros.report.tables import main_rows, qstar_text, scaling_rows
from aeq_ros.report.text import readme_text, report_text
from aeq_ros.report.variants import (MAIN_VARIANTS, RECONVERGENCE_MAPS, RECONVERGENCE_VARIANTS,
                                     scaling_seed_count, scaling_specs, SCALING_VARIANTS, SCENES,
                                     spec_cells, STARTS, TUNING_PLANNING, TUNING_Q_INIT,
                                     TUNING_SEEDS, TUNING_STAGES, VARIANTS, WARM_GREEDY)

DEFAULT_OUT = os.path.join('docs', 'results')
KINDS = ('main', 'tune', 'scale', 'qstar', 'reconverge', 'real', 'plans')
# Scaling blocks by cost, so that the pool ends together: cells times this weight.
SCALING_WEIGHT = {'dyna_admissible': 4, 'dyna_admissible_g99': 4, 'dyna_fast': 2}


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
                        help=f'skip the tuning sweep of Dyna-AEQ (seeds {TUNING_SEEDS.start}..'
                        f'{TUNING_SEEDS.stop - 1})')
    parser.add_argument('--no-real-maps', action='store_true',
                        help='skip the real-maps sections (nav2 maps and maps of up to 10^6 '
                        'cells; both plans on nav2 and drawn maps)')
    parser.add_argument('--no-benchmark', action='store_true',
                        help='skip the benchmark sweep (generated maps in the Moving AI '
                        'format)')
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.jobs < 1:
        parser.error('--seeds and --jobs must be at least 1')
    return args


def build_tasks(args: argparse.Namespace) -> List[Tuple]:
    """Every block of work; the scaling blocks most expensive first."""
    seeds = range(args.seeds)
    tasks = [('main', scene, name, seeds) for scene in SCENES for name in MAIN_VARIANTS]
    if not args.no_scaling:
        weighted = []
        for spec in scaling_specs():
            weighted.append((spec_cells(spec), ('qstar', spec)))
            for name in SCALING_VARIANTS:
                # Split the large blocks by seed, so that the workers share them.
                for seed in range(scaling_seed_count(spec)):
                    weighted.append((spec_cells(spec) * SCALING_WEIGHT.get(name, 1),
                                     ('scale', spec, name, [seed])))
        tasks += [task for _, task in sorted(weighted, key=lambda item: -item[0])]
    if not args.no_tuning:
        tasks += [('tune', scene, (planning, q_init, stage), TUNING_SEEDS)
                  for planning in TUNING_PLANNING for q_init in TUNING_Q_INIT
                  for stage in TUNING_STAGES for scene in SCENES]
    tasks += [('reconverge', key, name, seeds) for key in RECONVERGENCE_MAPS
              for name in RECONVERGENCE_VARIANTS]
    if not args.no_real_maps:
        # First among the pooled blocks: the 10^6-cell runs are the longest of the report.
        real = sorted(real_maps.build_tasks(), key=lambda item: -item[0])
        plans = [('plans', name) for name in real_map_plans.map_names()]
        tasks[len(SCENES) * len(MAIN_VARIANTS):0] = [task for _, task in real] + plans
    return tasks


def in_fixed_order(results: Dict[str, List[Dict[str, Any]]]) -> None:
    """Sort every kind of result into the order of the variants, maps and settings."""
    specs = scaling_specs()
    results['main'].sort(key=lambda r: (SCENES.index(r['scene']),
                                        MAIN_VARIANTS.index(r['variant'])))
    results['scale'] = merge_scaling(results['scale'])
    results['scale'].sort(key=lambda r: (specs.index(r['scene']),
                                         SCALING_VARIANTS.index(r['variant'])))
    results['qstar'].sort(key=lambda r: specs.index(r['scene']))
    results['tune'].sort(key=lambda r: (tuple(r['setting']), SCENES.index(r['scene'])))
    results['reconverge'].sort(key=lambda r: (RECONVERGENCE_MAPS.index(r['scene']),
                                              RECONVERGENCE_VARIANTS.index(r['variant'])))
    results['real'] = real_maps.merge(results['real'], real_maps.map_names())
    names = real_map_plans.map_names()
    results['plans'].sort(key=lambda r: names.index(r['scene']))


def describe(result: Dict[str, Any]) -> str:
    """One progress line for a finished block."""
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
    if kind == 'real':
        runs = result['runs']
        return (f'real map {result["scene"]} {result["variant"]} seeds '
                f'{",".join(str(run["seed"]) for run in runs)}: '
                f'{sum(1 for run in runs if run["path_length"] == result["optimal_length"])} '
                'optimal')
    if kind == 'plans':
        return f'plans {result["scene"]}: ' + ', '.join(
            f'{row["plan"]} {row["path_length_m"]} m, mean clearance {row["mean_clearance_m"]} m'
            for row in real_map_plans.rows([result]))
    if kind == 'qstar':
        return f'Q* {result["scene"]}: {qstar_text(result["lengths"])}'
    return f'warm/cold {result["scene"]} {result["variant"]}: {len(result["warm"])} seeds'


def code_version() -> str:
    """Return the git commit of the code, and whether aeq_ros/ has uncommitted changes."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        commit = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=here,
                                capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(['git', 'status', '--porcelain', '--', '.'],
                               cwd=os.path.dirname(here), capture_output=True, text=True,
                               check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return 'unknown (not a git checkout)'
    return f'commit {commit}' + (' with uncommitted changes under aeq_ros/' if dirty else '')


def machine_text() -> str:
    """Name the CPU and count the CPUs."""
    name = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as info:
            name = next((line.split(':', 1)[1].strip() for line in info
                         if line.startswith('model name')), name)
    except OSError:
        pass
    return f'{name}, {os.cpu_count()} CPUs'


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
        for start in STARTS:
            settings = dict(VARIANTS[result['variant']].overrides)
            if start == 'warm_greedy':
                settings.update(WARM_GREEDY)
            documents.append({'section': 'reconvergence', 'variant': result['variant'],
                              'start': start, 'moves': result['moves'], 'settings': settings,
                              'scene': after.name, 'optimal_length': shortest_path_length(after),
                              'runs': result[start]})
    for result in results['real']:
        documents.append({'section': 'real_maps', 'variant': result['variant'],
                          'settings': dict(asdict(real_maps.config(result['variant'], 0)),
                                           seed=None),
                          'max_env_steps': result['max_env_steps'], 'scene': result['scene'],
                          'optimal_length': result['optimal_length'], 'runs': result['runs']})
    for result in results['plans']:
        for plan, runs in result['plans'].items():
            documents.append({
                'section': 'real_map_plans', 'variant': plan,
                'settings': dict(asdict(real_map_plans.plan_config(plan)), seed=None),
                # As experiment's: a least-cost path's moves where the plan has costs.
                'scene': result['scene'], 'optimal_length': result[
                    'shortest_moves' if plan == 'shortest' else 'least_cost_moves'],
                'least_cost_m': result['least_cost_m'],
                'path_cost_on': "the preset's costs (learner_real_maps.yaml), for both plans",
                'runs': runs})
    with open(path, 'x', encoding='utf-8') as out:
        json.dump({'format': "a list of documents in the experiment command's format "
                   '({"scene", "optimal_length", "runs"}), one per section, scene and '
                   'variant, with the keys section, variant and settings added',
                   'documents': documents}, out, separators=(',', ':'))


def run_all(tasks: List[Tuple], jobs: int, began: float) -> Dict[str, List[Dict[str, Any]]]:
    """Run every block, the timed main blocks alone in this process, the rest on workers."""
    results: Dict[str, List[Dict[str, Any]]] = {kind: [] for kind in KINDS}

    def collect(result: Dict[str, Any]) -> None:
        results[result['kind']].append(result)
        print(f'[{time.perf_counter() - began:6.1f} s] {describe(result)}', flush=True)

    # No other work of the report shares the CPU with the timed main blocks.
    for task in [task for task in tasks if task[0] == 'main']:
        collect(run_task(task))
    rest = [task for task in tasks if task[0] != 'main']
    if jobs == 1:
        for task in rest:
            collect(run_task(task))
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            for result in pool.map(run_task, rest):
                collect(result)
    return results


def main(argv: Optional[List[str]] = None) -> int:
    """Run the report command."""
    args = parse_args(argv)
    began = time.perf_counter()
    try:  # only into a folder the report made: nothing of the user's is replaced
        claim_folder(args.out, 'report')
    except OSError as error:
        print(f'report: --out: {error.strerror or error}', file=sys.stderr)
        return 2
    warm_up()
    optimum = {scene: shortest_path_length(load_scene(scene)) for scene in SCENES}
    tasks = build_tasks(args)
    print(f'report: {len(tasks)} blocks of work on {args.jobs} worker(s), {args.seeds} seeds '
          f'per algorithm and scene', flush=True)
    results = run_all(tasks, args.jobs, began)
    compute_s = time.perf_counter() - began
    cpu_s = {kind: sum(result['cpu_s'] for result in results[kind]) for kind in KINDS}
    in_fixed_order(results)
    rows = main_rows(results['main'], optimum)
    scale_rows = scaling_rows(results['scale'])
    qstar = {result['scene']: result['lengths'] for result in results['qstar']}

    figures = [draw.figure_paths(rows, scene, args.out) for scene in SCENES]
    figures += [draw.figure_curves(rows, scene, args.out) for scene in SCENES]
    figures.append(draw.figure_schedules(rows, args.out))
    if scale_rows:
        figures.append(draw.figure_scaling(scale_rows, args.out))
        figures.append(draw.figure_generated(scale_rows, args.out))
    # A map drawn with both plans is not drawn again with the shortest alone.
    planned = {result['scene'] for result in results['plans']}
    real_figures = [figure_real_map(result, args.out) for result in results['real']
                    if real_maps.ALGORITHMS[result['variant']].drawn and
                    result['scene'] not in planned]
    plan_figures = [figure_plans(result, args.out) for result in results['plans']]
    figures += real_figures + plan_figures
    nav2 = real_maps.nav2_present()
    real_lines = real_maps.section_lines(results['real'], real_figures, nav2) \
        if results['real'] else []
    if results['plans']:
        real_lines += real_map_plans.section_lines(results['plans'], plan_figures, nav2)
    if not args.no_benchmark:
        swept = time.perf_counter()
        records = benchmark.run(args.out)
        figures.append(benchmark.figure(records, args.out))
        real_lines += benchmark.section_lines(records, figures[-1],
                                              time.perf_counter() - swept)
        print(f'[{time.perf_counter() - began:6.1f} s] benchmark sweep: {len(records)} runs',
              flush=True)
    print(f'[{time.perf_counter() - began:6.1f} s] figures: {", ".join(figures)}', flush=True)
    write_json(os.path.join(args.out, 'results.json'), results, optimum)
    total_s = time.perf_counter() - began
    text = report_text(args.seeds, args.jobs, rows, results, scale_rows, qstar, figures,
                       (compute_s, total_s, cpu_s), machine_text(), code_version(), real_lines)
    with open(os.path.join(args.out, 'table.md'), 'x', encoding='utf-8') as out:
        out.write(text)
    with open(os.path.join(args.out, 'README.md'), 'x', encoding='utf-8') as out:
        out.write(readme_text(rows, figures, total_s, scale_rows))
    seal_folder(args.out, 'report')
    print(f'[{time.perf_counter() - began:6.1f} s] wrote {args.out}/table.md, README.md, '
          f'results.json and {len(figures)} figures', flush=True)
    return 0
