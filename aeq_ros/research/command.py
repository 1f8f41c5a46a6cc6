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
``experiment --scen``: a sweep of Moving AI scenarios, resumable, serial or on Dask.

    experiment --scen FILE.scen [MORE.scen | FOLDER ...] [--map FILE.map] [--buckets A-B]
               [--scenarios N] [--algorithms A,B,...] [--seeds K] [--first-seed S]
               [--episodes N] [--params-file PATH] [--set NAME=VALUE ...]
               [--results FILE.jsonl] [--workers N] [--scheduler tcp://HOST:8786]
               [--check-optimum] [--time-convergence]

Every chosen scenario x algorithm x seed is one task; each finished run is one JSON line of
``--results`` at once, and the same command again runs only the runs not in it. At the end, a
summary per map and bucket (of every chosen run, those of earlier runs of the command too).
Without ``--algorithms`` the sweep runs the learner of the real-maps preset
(``msg_configs/learner_real_maps.yaml``): the one the project plans real maps with.
"""

import argparse
import sys
from typing import Any, Dict, List, Optional

from aeq_ros.core.config import ALGORITHMS, LearnerConfig
from aeq_ros.core.files import path_problem
from aeq_ros.core.maps.movingai import BenchmarkFileError
from aeq_ros.research.cluster import default_workers, run_tasks
from aeq_ros.research.results import format_summary, ResultsFile, summarize
from aeq_ros.research.tasks import make_tasks, parse_buckets, run_settings, Task


def default_algorithm() -> str:
    """Return the sweep's default learner: the real-maps preset's ``algorithm``."""
    from aeq_ros.core.maps.map_problems import preset_config
    from aeq_ros.core.serving.goals import REAL_MAPS_PRESET
    return preset_config(REAL_MAPS_PRESET).algorithm


def parse_args(argv: List[str]) -> argparse.Namespace:
    """Read the sweep's command line."""
    from aeq_ros.experiment import training_settings
    parser = argparse.ArgumentParser(
        prog='experiment --scen', description='Run learners on Moving AI benchmark scenarios '
        '(.scen + .map), every scenario x algorithm x seed, resumable, on Dask.')
    parser.add_argument('--scen', nargs='+', required=True, metavar='FILE_OR_FOLDER',
                        help='.scen files, or folders of them')
    parser.add_argument('--map', metavar='FILE.map',
                        help='the .map of every .scen (default: the one the .scen names, '
                        'beside it)')
    parser.add_argument('--buckets', metavar='A-B', help='only buckets A to B (inclusive)')
    parser.add_argument('--scenarios', type=int, metavar='N',
                        help='the first N scenarios of each chosen bucket')
    parser.add_argument('--algorithms', default=default_algorithm(),
                        help=f'comma-separated, from {",".join(ALGORITHMS)} (default '
                        "%(default)s, the real-maps preset's)")
    parser.add_argument('--seeds', type=int, default=1, help='seeds per scenario (default 1)')
    parser.add_argument('--first-seed', type=int, default=0, help='first seed (default 0)')
    parser.add_argument('--episodes', type=int, help='episodes per run (default: the '
                        f"settings' episodes, else {LearnerConfig.episodes})")
    parser.add_argument('--params-file', metavar='PATH', help='a learner parameters file')
    parser.add_argument('--set', metavar='NAME=VALUE', action='append', default=[],
                        help='a training setting for every run (repeatable)')
    parser.add_argument('--results', metavar='FILE.jsonl',
                        help='append each run to this JSON-lines file; runs already in it '
                        'are not run again')
    parser.add_argument('--workers', type=int, default=default_workers(),
                        help='local Dask worker processes (default: the cores, '
                        f'{default_workers()}); 0 or 1: serial, in this process')
    parser.add_argument('--scheduler', metavar='tcp://HOST:8786',
                        help='run on this running Dask cluster instead')
    parser.add_argument('--check-optimum', action='store_true',
                        help="also search each scenario's least-cost octile path and say "
                        "whether it agrees with the file's optimal length")
    parser.add_argument('--time-convergence', action='store_true',
                        help='also time training up to convergence (a second, timed replay)')
    if '-h' in argv or '--help' in argv:
        parser.parse_args(['--help'])  # also after a bare --scen, which would want a file
    args = parser.parse_args(argv)
    try:
        args.settings, _ = training_settings(args.params_file, args.set)
        args.buckets = parse_buckets(args.buckets)
    except ValueError as error:
        parser.error(str(error))
    args.settings.pop('algorithm', None)
    args.settings.pop('seed', None)
    if args.episodes is not None:
        args.settings['episodes'] = args.episodes
    args.algorithms = [name.strip() for name in args.algorithms.split(',') if name.strip()]
    unknown = [name for name in args.algorithms if name not in ALGORITHMS]
    if unknown or not args.algorithms:
        parser.error(f'unknown algorithm {", ".join(unknown) or "(none given)"}; '
                     f'choose from {", ".join(ALGORITHMS)}')
    for option, value, least in (('--seeds', args.seeds, 1), ('--scenarios', args.scenarios, 1),
                                 ('--workers', args.workers, 0),
                                 ('--first-seed', args.first_seed, 0)):
        if value is not None and value < least:
            parser.error(f'{option} must be at least {least}, got {value}')
    if args.results and path_problem(args.results):
        parser.error(f'--results: {path_problem(args.results)}')
    return args


def _progress(total: int) -> Any:
    """Return a progress bar on a terminal (stderr), a silent one in a pipe."""
    from tqdm import tqdm
    return tqdm(total=total, unit='run', file=sys.stderr, disable=not sys.stderr.isatty())


def sweep(tasks: List[Task], results: ResultsFile, workers: int,
          scheduler: Optional[str] = None, on_client: Any = None,
          on_record: Any = None) -> List[Dict[str, Any]]:
    """
    Run the tasks not yet in ``results`` and keep each record there as it comes.

    Return the records of all ``tasks`` (earlier ones too), in the tasks' order. ``on_record``
    is called with each new record after it is written (the tests use it).
    """
    missing = [task for task in tasks if task.key not in results]
    with _progress(len(missing)) as bar:
        for record in run_tasks(missing, workers, scheduler, on_client):
            results.add(record)
            bar.update(1)
            if on_record is not None:
                on_record(record)
    return [results.records[task.key] for task in tasks]


def main(argv: List[str]) -> int:
    """Run a sweep from the command line; return the exit code."""
    args = parse_args(argv)
    problems = [f'{algorithm}: {problem}' for algorithm in args.algorithms
                for problem in LearnerConfig(algorithm=algorithm, **run_settings(
                    algorithm, args.settings)).problems()]
    if problems:
        print(f'experiment: {"; ".join(problems)}', file=sys.stderr)
        return 2
    try:
        tasks = make_tasks(args.scen, args.algorithms,
                           range(args.first_seed, args.first_seed + args.seeds), args.settings,
                           args.map, args.buckets, args.scenarios, args.check_optimum,
                           args.time_convergence)
        results = ResultsFile(args.results)
    except BenchmarkFileError as error:
        print(f'experiment: {error}', file=sys.stderr)
        return 2
    except OSError as error:
        print(f'experiment: cannot write {args.results}: {error.strerror}', file=sys.stderr)
        return 2
    done = sum(1 for task in tasks if task.key in results)
    where = (f'the Dask cluster at {args.scheduler}' if args.scheduler else
             'this process' if args.workers <= 1 else
             f'a local Dask cluster of {args.workers} processes')
    scenarios = len({(task.scen_path, task.scenario.index) for task in tasks})
    print(f'{len(tasks)} runs ({scenarios} scenarios x '
          f'{len(args.algorithms)} algorithms x {args.seeds} seeds); {done} already in '
          f'{args.results}, {len(tasks) - done} to run in {where}' if args.results else
          f'{len(tasks)} runs in {where}', flush=True)
    try:
        records = sweep(tasks, results, args.workers, args.scheduler)
    except BenchmarkFileError as error:
        print(f'experiment: {error}', file=sys.stderr)
        return 2
    finally:
        results.close()
    print(format_summary(summarize(records)))
    if args.results:
        print(f'runs in {args.results}')
    return 0
