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
The experiment command: every algorithm on one scene for many seeds, no ROS graph needed.

    experiment --scene {scene1|scene2|PATH} [--algorithms aeq,qlearning,sarsa] [--seeds N]
               [--first-seed S] [--episodes N] [--json PATH] [--params-file PATH]
               [--set NAME=VALUE ...]
"""

import argparse
import json
import sys
from typing import Any, Dict, List, Optional

from aeq_ros.core.config import ALGORITHMS, LearnerConfig, LearnerNodeConfig, settings
from aeq_ros.core.grid import Grid, SceneError
from aeq_ros.core.learners import warm_up
from aeq_ros.core.runs import run_once, summarize
from aeq_ros.core.scenes import load_scene
from aeq_ros.core.search import shortest_path_length
import yaml

# Settings of the learner node that are not about training: a parameters file may hold them.
NODE_ONLY = {name for name, _, _ in settings(LearnerNodeConfig)}


def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    """Read the command line."""
    parser = argparse.ArgumentParser(
        prog='experiment', description='Train AEQ, Q-learning and SARSA on a scene for many '
        'seeds and print how often each finds the shortest path and how fast it converges.')
    parser.add_argument('--scene', default='scene1',
                        help='a built-in scene (scene1, scene2) or a scene file (default scene1)')
    parser.add_argument('--algorithms', default='aeq,qlearning,sarsa',
                        help=f'comma-separated, from {",".join(ALGORITHMS)}')
    parser.add_argument('--seeds', type=int, default=100, help='number of seeds (default 100)')
    parser.add_argument('--first-seed', type=int, default=0, help='first seed (default 0)')
    parser.add_argument('--episodes', type=int, default=LearnerConfig.episodes,
                        help=f'episodes per run (default {LearnerConfig.episodes})')
    parser.add_argument('--json', metavar='PATH', help='write every run to this JSON file')
    parser.add_argument('--params-file', metavar='PATH',
                        help="a learner parameters file (the node's 'learner: ros__parameters:' "
                        'layout, e.g. msg_configs/learner_dyna_fast.yaml); its training '
                        'settings apply to every algorithm run')
    parser.add_argument('--set', metavar='NAME=VALUE', action='append', default=[],
                        help='a training setting for every run, e.g. --set gamma=0.99 '
                        '(repeatable; after --params-file)')
    args = parser.parse_args(argv)
    try:
        args.settings = training_settings(args.params_file, args.set)
    except ValueError as error:
        parser.error(str(error))
    args.algorithms = [name.strip() for name in args.algorithms.split(',') if name.strip()]
    unknown = [name for name in args.algorithms if name not in ALGORITHMS]
    if unknown or not args.algorithms:
        parser.error(f'unknown algorithm {", ".join(unknown) or "(none given)"}; '
                     f'choose from {", ".join(ALGORITHMS)}')
    if args.seeds < 1 or args.first_seed < 0 or args.episodes < 1:
        parser.error('--seeds and --episodes must be at least 1, --first-seed at least 0')
    return args


def training_settings(params_file: Optional[str], assignments: List[str]) -> Dict[str, Any]:
    """Read training settings from a learner parameters file and NAME=VALUE assignments."""
    known = {name: default for name, default, _ in settings(LearnerConfig)}
    found: Dict[str, Any] = {}
    if params_file:
        try:
            with open(params_file, encoding='utf-8') as params:
                document = yaml.safe_load(params)
            found.update(document['learner']['ros__parameters'])
        except (OSError, yaml.YAMLError, KeyError, TypeError) as error:
            raise ValueError(f'{params_file}: not a readable learner parameters file ({error})')
    for assignment in assignments:
        name, equals, text = assignment.partition('=')
        if not equals:
            raise ValueError(f'--set takes NAME=VALUE, got {assignment!r}')
        found[name] = yaml.safe_load(text) if text else ''
    chosen = {name: value for name, value in found.items() if name in known}
    unknown = sorted(set(found) - set(known) - NODE_ONLY)
    if unknown:
        raise ValueError(f'unknown training setting {", ".join(unknown)}')
    for name in ('algorithm', 'seed', 'episodes'):
        chosen.pop(name, None)  # the command's own options set these
    for name, value in chosen.items():
        if isinstance(known[name], float) and isinstance(value, int):
            chosen[name] = float(value)
    problems = LearnerConfig(**chosen).problems()
    if problems:
        raise ValueError('; '.join(problems))
    return chosen


def run_experiment(grid: Grid, algorithms: List[str], seeds: range, episodes: int,
                   overrides: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
    """Run every algorithm for every seed; return the JSON document of the experiment."""
    warm_up()
    runs = []
    for algorithm in algorithms:
        for seed in seeds:
            config = LearnerConfig(algorithm=algorithm, seed=seed, episodes=episodes,
                                   **(overrides or {}))
            runs.append(run_once(grid, config))
    return {'scene': grid.name, 'optimal_length': shortest_path_length(grid), 'runs': runs}


def _cell(value: Optional[float], pattern: str, scale: float = 1.0) -> str:
    return '-' if value is None else pattern.format(value * scale)


def format_table(document: Dict[str, Any], algorithms: List[str]) -> str:
    """Format the experiment's table: one row per algorithm."""
    optimal_length = document['optimal_length']
    header = ('| algorithm | optimal path | converged | median episodes to convergence | '
              'median time to convergence | median run time | mean path length | mean turns |')
    lines = [header, '|' + '---|' * 8]
    for algorithm in algorithms:
        row = summarize([run for run in document['runs'] if run['algorithm'] == algorithm],
                        optimal_length)
        lines.append(
            f"| {algorithm} | {row['optimal']}/{row['runs']} | {row['converged']}/{row['runs']} "
            f"| {_cell(row['median_convergence_episode'], '{:.0f}')} "
            f"| {_cell(row['median_convergence_time_s'], '{:.3f} ms', 1e3)} "
            f"| {_cell(row['median_run_time_s'], '{:.3f} ms', 1e3)} "
            f"| {_cell(row['mean_path_length'], '{:.2f}')} "
            f"| {_cell(row['mean_turns'], '{:.2f}')} |")
    return '\n'.join(lines)


def main(argv: Optional[List[str]] = None) -> int:
    """Run the experiment command."""
    args = parse_args(argv)
    try:
        grid = load_scene(args.scene)
    except SceneError as error:
        print(f'experiment: {error}', file=sys.stderr)
        return 2
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    document = run_experiment(grid, args.algorithms, seeds, args.episodes, args.settings)
    print(f"{grid.name}: {grid.rows} x {grid.cols}, shortest path {document['optimal_length']} "
          f'moves; {args.seeds} seeds (from {args.first_seed}), {args.episodes} episodes each')
    print(format_table(document, args.algorithms))
    if args.json:
        try:
            with open(args.json, 'w', encoding='utf-8') as out:
                json.dump(document, out)
        except OSError as error:
            print(f'experiment: cannot write {args.json}: {error.strerror}', file=sys.stderr)
            return 2
        print(f'runs written to {args.json}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
