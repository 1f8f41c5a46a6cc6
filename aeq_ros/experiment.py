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

    experiment [--scene {scene1|scene2|PATH} | --map-yaml FILE --start X,Y --goal X,Y]
               [--algorithms A,B,...] [--seeds N] [--first-seed S] [--episodes N]
               [--json PATH] [--params-file PATH] [--set NAME=VALUE ...]

A map file is planned on as the learner node plans on it: its planning grid (robot_radius,
planning_resolution, unknown_is_free from the settings), start and goal in metres in the map
frame; occupied_from, the node's setting, from --params-file or --set as the node reads it. The
command line's options win over the same settings in --params-file or --set (algorithm, seed,
episodes), which win over the defaults.

    experiment --scen FILE.scen [...]

runs a sweep of Moving AI benchmark scenarios instead (aeq_ros.research.command: every
scenario x algorithm x seed, resumable, serial or on Dask).
"""

import argparse
import json
import math
import os
import sys
from typing import Any, Dict, List, Optional, Tuple

from aeq_ros.core.config import (ALGORITHMS, check_value, LearnerConfig, LearnerNodeConfig,
                                 parse_value, problems_of, settings)
from aeq_ros.core.files import owned_file_problem, write_owned_file
from aeq_ros.core.learning.algorithms import PAPER_ALGORITHMS
from aeq_ros.core.learning.runs import run_once, summarize
from aeq_ros.core.learning.trainer import travel_costs, warm_up
from aeq_ros.core.maps.endpoints import endpoints_grid, PlanError
from aeq_ros.core.maps.grid import Grid, SceneError
from aeq_ros.core.maps.map_source import load_source, MAP_FILE, source_kind
from aeq_ros.core.maps.mapfile import MapFileError
from aeq_ros.core.maps.plan_measures import occupied_centres, plan_measures
from aeq_ros.core.maps.planning_grid import build_planning_grid, GridGeometry, occupied_cells
from aeq_ros.core.maps.search import least_cost_path
from aeq_ros.core.params_file import node_parameters_of
from aeq_ros.core.serving.optimum import optimal_moves
import numpy as np

# A scene's cells are 1 m, from the origin, as gridmap publishes a scene by default.
SCENE_RESOLUTION = 1.0

# The options that take X,Y, whose X may be negative (most nav2 maps have a negative origin).
POINT_OPTIONS = ('--start', '--goal')

# Settings of the learner node that are not about training: a parameters file may hold them.
NODE_ONLY = {name for name, _, _ in settings(LearnerNodeConfig)}
# Of those, the ones that shape the planning grid of a map file, as they shape the node's.
PLANNING_NODE_SETTINGS = ('occupied_from',)
# The first key of every --json file: a file that begins otherwise is not replaced.
JSON_MARK = {'written_by': 'aeq_ros experiment'}
JSON_SIGNATURE = json.dumps(JSON_MARK)[:-1].encode('utf-8') + b','


def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    """Read the command line."""
    parser = argparse.ArgumentParser(
        prog='experiment', description="Train learners (by default the paper's) on a scene for "
        'many seeds and print how often each finds the shortest path and how fast it converges.',
        epilog='experiment --scen FILE.scen [...] runs a sweep of Moving AI benchmark '
        'scenarios instead: experiment --scen --help says how.')
    parser.add_argument('--scene', default='scene1',
                        help='a built-in scene (scene1, scene2), a scene file or a generator '
                        'spec (random:, maze:, office:, aisles:); default scene1')
    parser.add_argument('--map-yaml', metavar='FILE',
                        help='a map_server map (YAML + image) instead of a scene (as is a '
                        '--scene ending in .yaml); needs --start and --goal')
    parser.add_argument('--start', metavar='X,Y', help='start in metres, map frame')
    parser.add_argument('--goal', metavar='X,Y', help='goal in metres, map frame')
    parser.add_argument('--algorithms',
                        help="comma-separated, from {} (default: the parameters file's "
                        "algorithm, else the paper's: {})".format(
                            ','.join(ALGORITHMS), ','.join(PAPER_ALGORITHMS)))
    parser.add_argument('--seeds', type=int, default=100, help='number of seeds (default 100)')
    parser.add_argument('--first-seed', type=int,
                        help="first seed (default: the settings' seed, else 0)")
    parser.add_argument('--episodes', type=int,
                        help="episodes per run (default: the settings' episodes, else "
                        f'{LearnerConfig.episodes})')
    parser.add_argument('--json', metavar='PATH', help='write every run to this JSON file')
    parser.add_argument('--params-file', metavar='PATH',
                        help="a learner parameters file (the node's 'learner: ros__parameters:' "
                        'layout, e.g. msg_configs/learner_dyna_fast.yaml); its training '
                        'settings apply to every algorithm run')
    parser.add_argument('--set', metavar='NAME=VALUE', action='append', default=[],
                        help='a training setting for every run, e.g. --set gamma=0.99 '
                        '(repeatable; after --params-file)')
    args = parser.parse_args(_joined_points(sys.argv[1:] if argv is None else argv))
    if not args.map_yaml and source_kind(args.scene) == MAP_FILE:
        args.map_yaml = args.scene  # a map file given as --scene is planned on as one
    try:
        args.settings, args.node_settings = training_settings(args.params_file, args.set)
        args.start_xy, args.goal_xy = (_point(args.start, '--start'),
                                       _point(args.goal, '--goal'))
    except ValueError as error:
        parser.error(str(error))
    if args.map_yaml and (args.start_xy is None or args.goal_xy is None):
        parser.error('--map-yaml needs --start X,Y and --goal X,Y (metres, map frame)')
    if not args.map_yaml and (args.start or args.goal):
        parser.error('--start and --goal go with --map-yaml (a scene has its own S and G)')
    # The command line wins over the settings, which win over the defaults.
    settings_algorithm = args.settings.pop('algorithm', None)
    if args.algorithms is None:
        args.algorithms = settings_algorithm or ','.join(PAPER_ALGORITHMS)
    seed = args.settings.pop('seed', 0)
    args.first_seed = seed if args.first_seed is None else args.first_seed
    episodes = args.settings.pop('episodes', LearnerConfig.episodes)
    args.episodes = episodes if args.episodes is None else args.episodes
    args.algorithms = [name.strip() for name in args.algorithms.split(',') if name.strip()]
    unknown = [name for name in args.algorithms if name not in ALGORITHMS]
    if unknown or not args.algorithms:
        parser.error(f'unknown algorithm {", ".join(unknown) or "(none given)"}; '
                     f'choose from {", ".join(ALGORITHMS)}')
    problem = number_problem(args)
    if problem:
        parser.error(problem)
    return args


def _joined_points(argv: List[str]) -> List[str]:
    """Join ``--start -1.5,2`` into ``--start=-1.5,2``: argparse takes '-1.5,2' for an option."""
    joined: List[str] = []
    for word in argv:
        if joined and joined[-1] in POINT_OPTIONS and word.startswith('-'):
            joined[-1] = f'{joined[-1]}={word}'
        else:
            joined.append(word)
    return joined


def number_problem(args: argparse.Namespace) -> Optional[str]:
    """Return why --episodes, --seeds or --first-seed is out of the learner's ranges, or None."""
    ranges = {name: meta for name, _, meta in settings(LearnerConfig)}
    if args.seeds < 1:
        return f'--seeds must be at least 1, got {args.seeds}'
    return (check_value('--episodes', args.episodes, ranges['episodes'], int)
            or check_value('--first-seed', args.first_seed, ranges['seed'], int)
            or check_value('the last seed (--first-seed + --seeds - 1)',
                           args.first_seed + args.seeds - 1, ranges['seed'], int))


def training_settings(params_file: Optional[str],
                      assignments: List[str]) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """
    Read settings from a learner parameters file and NAME=VALUE assignments.

    Return the training settings (LearnerConfig's) and those of the node's settings that
    shape the planning grid (PLANNING_NODE_SETTINGS); the node's other settings are ignored.
    """
    known = {name: default for name, default, _ in settings(LearnerConfig)}
    kinds = {name: type(default) for name, default, _ in settings(LearnerNodeConfig)}
    kinds.update((name, type(default)) for name, default in known.items())
    found: Dict[str, Any] = {}
    found.update(node_parameters_of(params_file, 'learner'))  # ParamsFileError: a ValueError
    for assignment in assignments:
        name, equals, text = assignment.partition('=')
        if not equals:
            raise ValueError(f'--set takes NAME=VALUE, got {assignment[:40]!r}')
        if name not in kinds:
            raise ValueError(f'--set: unknown training setting {name[:40]!r}')
        found[name] = parse_value(f'--set {name}', text, kinds[name])  # as -p reads it
    chosen = {name: value for name, value in found.items() if name in known}
    unknown = sorted(set(found) - set(known) - NODE_ONLY)
    if unknown:
        raise ValueError(f'unknown training setting {", ".join(unknown)}')
    for name, value in chosen.items():
        if isinstance(known[name], float) and isinstance(value, int):
            chosen[name] = float(value)
    node = {name: found[name] for name in PLANNING_NODE_SETTINGS if name in found}
    # Each value on its own here; whether they suit the algorithms run: setting_problems.
    problems = problems_of(LearnerConfig(**chosen)) + problems_of(LearnerNodeConfig(**node))
    if problems:
        raise ValueError('; '.join(problems))
    return chosen, node


def _point(text: Optional[str], option: str) -> Optional[Tuple[float, float]]:
    if text is None:
        return None
    parts = text.split(',')
    try:
        x, y = (float(part) for part in parts)
    except ValueError:
        raise ValueError(f'{option} takes X,Y in metres, e.g. 1.5,-2.0; got {text!r}') from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ValueError(f'{option} must be finite, got {text!r}')
    return x, y


def run_experiment(grid: Grid, algorithms: List[str], seeds: range, episodes: int,
                   overrides: Optional[Dict[str, Any]] = None,
                   geometry: Optional[GridGeometry] = None,
                   occupied_xy: Optional[np.ndarray] = None, time_convergence: bool = True,
                   check_optimum: bool = True) -> Dict[str, Any]:
    """
    Run every algorithm for every seed; return the JSON document of the experiment.

    Each run's ``path_xy`` is its path's cell centres in metres (``geometry``: where the
    cells lie; a scene's are 1 m from the origin), with its length and cost in metres and its
    clearance from ``occupied_xy`` (the map's occupied cell centres; a scene's blocked cells by
    default). The document's optimum is the first algorithm's (a least-cost path's moves when
    it plans with costs or diagonals, and that path's cost as ``optimal_cost``, in the runs'
    ``path_cost`` units). The extra work, none of it in the runs' times, is optional: the
    timed replay to convergence (``time_convergence``) and the search for the optimum
    (``check_optimum``; without it the optimum is None).
    """
    warm_up()
    geometry = geometry or GridGeometry(SCENE_RESOLUTION, 0.0, 0.0, 0.0, grid.rows, grid.cols)
    if occupied_xy is None:
        occupied_xy = occupied_centres(grid.blocked[::-1], geometry)
    runs = []
    for algorithm in algorithms:
        for seed in seeds:
            config = LearnerConfig(algorithm=algorithm, seed=seed, episodes=episodes,
                                   **(overrides or {}))
            run = run_once(grid, config, time_convergence=time_convergence)
            run['path_xy'] = None if run['path'] is None else [
                [round(value, 6) for value in geometry.centre_of(tuple(cell))]
                for cell in run['path']]
            run.update(plan_measures(run['path'], geometry, travel_costs(grid, config),
                                     occupied_xy))
            runs.append(run)
    first = LearnerConfig(algorithm=algorithms[0], **(overrides or {}))
    travel = travel_costs(grid, first)
    plain = first.connectivity == 4 and travel.shape[0] <= 1  # 4 moves, no costs: BFS's
    document = {'scene': grid.name, 'optimal_length': None, 'optimal_cost': None,
                'optimum': 'shortest path' if plain else 'least-cost path', 'runs': runs}
    if check_optimum:
        document['optimal_length'] = optimal_moves(grid, first, max_cells=None)
        if not plain:
            found = least_cost_path(grid, first.connectivity, travel)
            document['optimal_cost'] = None if found is None else \
                round(found[0] * geometry.resolution, 6)
    return document


def setting_problems(algorithms: List[str], overrides: Dict[str, Any]) -> List[str]:
    """Return why the settings do not suit one of the algorithms (e.g. costs for AEQ)."""
    return [f'{algorithm}: {problem}' for algorithm in algorithms
            for problem in LearnerConfig(**dict(overrides, algorithm=algorithm)).problems()]


def map_file_grid(yaml_path: str, start_xy: Tuple[float, float], goal_xy: Tuple[float, float],
                  overrides: Dict[str, Any], occupied_from: int = LearnerNodeConfig.occupied_from
                  ) -> Tuple[Grid, GridGeometry, str, np.ndarray]:
    """
    Build the planning grid of a map file, as the learner node would, with start and goal.

    ``overrides`` are training settings; ``occupied_from`` is the node's setting of that name.
    Also returns the planning grid's description and the map's obstacle centres (metres).

    Raises SceneError naming the problem (with nav2's error names for start and goal, as the
    node says them).
    """
    config = LearnerConfig(**overrides)
    try:  # bounded as the learner node bounds it
        data = load_source(yaml_path, LearnerNodeConfig.max_cells, MAP_FILE).data
    except MapFileError as error:
        raise SceneError(str(error), yaml_path) from None
    planning = build_planning_grid(data.values, data.resolution, data.origin,
                                   config.robot_radius, config.planning_resolution,
                                   config.unknown_is_free, occupied_from,
                                   config.inflation_radius, config.cost_scaling_factor)
    start, goal = (planning.geometry.cell_of(*xy) for xy in (start_xy, goal_xy))
    try:
        grid, _ = endpoints_grid(planning.blocked, start, goal, planning.costs,
                                 os.path.basename(yaml_path),
                                 [f'({x:g}, {y:g})' for x, y in (start_xy, goal_xy)])
    except PlanError as error:
        raise SceneError(str(error), yaml_path) from None
    values = np.asarray(data.values)
    origin = list(data.origin) + [0.0] * (3 - len(data.origin))
    map_geometry = GridGeometry(data.resolution, float(origin[0]), float(origin[1]),
                                float(origin[2]), *values.shape)
    obstacles = occupied_cells(values, config.unknown_is_free, occupied_from)
    return grid, planning.geometry, planning.describe(), occupied_centres(obstacles,
                                                                          map_geometry)


def _cell(value: Optional[float], pattern: str, scale: float = 1.0) -> str:
    return '-' if value is None else pattern.format(value * scale)


def format_table(document: Dict[str, Any], algorithms: List[str]) -> str:
    """Format the experiment's table: one row per algorithm."""
    optimal_length, optimal_cost = document['optimal_length'], document.get('optimal_cost')
    header = ('| algorithm | optimal path | converged | median episodes to convergence | '
              'median time to convergence | median run time | median setup time | '
              'mean path length | mean turns |')
    lines = [header, '|' + '---|' * 9]
    for algorithm in algorithms:
        row = summarize([run for run in document['runs'] if run['algorithm'] == algorithm],
                        optimal_length, optimal_cost)
        lines.append(
            f"| {algorithm} | {row['optimal']}/{row['runs']} | {row['converged']}/{row['runs']} "
            f"| {_cell(row['median_convergence_episode'], '{:g}')} "
            f"| {_cell(row['median_convergence_time_s'], '{:.3f} ms', 1e3)} "
            f"| {_cell(row['median_run_time_s'], '{:.3f} ms', 1e3)} "
            f"| {_cell(row['median_setup_s'], '{:.3f} ms', 1e3)} "
            f"| {_cell(row['mean_path_length'], '{:.2f}')} "
            f"| {_cell(row['mean_turns'], '{:.2f}')} |")
    return '\n'.join(lines)


def main(argv: Optional[List[str]] = None) -> int:
    """Run the experiment command."""
    words = sys.argv[1:] if argv is None else argv
    if any(word == '--scen' or word.startswith('--scen=') for word in words):
        from aeq_ros.research.command import main as sweep_main
        return sweep_main(list(words))
    args = parse_args(argv)
    geometry, described, obstacles = None, '', None
    problems = setting_problems(args.algorithms, args.settings)
    if args.json and owned_file_problem(args.json, JSON_SIGNATURE):  # before all the work
        problems.append(f'--json: {owned_file_problem(args.json, JSON_SIGNATURE)}')
    if problems:
        print(f'experiment: {"; ".join(problems)}', file=sys.stderr)
        return 2
    try:
        if args.map_yaml:
            grid, geometry, described, obstacles = map_file_grid(
                args.map_yaml, args.start_xy, args.goal_xy, args.settings,
                **args.node_settings)
        else:
            grid = load_source(args.scene).grid
    except SceneError as error:
        print(f'experiment: {error}', file=sys.stderr)
        return 2
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    document = run_experiment(grid, args.algorithms, seeds, args.episodes, args.settings,
                              geometry, obstacles)
    if described:
        print(f'{grid.name}: {described}')
    print(f'{grid.name}: {grid.cols} x {grid.rows} cells (columns x rows), '
          f"{document['optimum']} {document['optimal_length']} moves"
          + ('' if document['optimal_cost'] is None else
             f" (cost {document['optimal_cost']:g})")
          + f'; {args.seeds} seeds (from {args.first_seed}), '
          + ('episodes and gamma derived from the grid (derive_from_map)'
             if args.settings.get('derive_from_map') else f'{args.episodes} episodes each'))
    print(format_table(document, args.algorithms))
    if args.json:
        try:
            write_owned_file(args.json, json.dumps(dict(JSON_MARK, **document)),
                             JSON_SIGNATURE)
        except OSError as error:
            print(f'experiment: cannot write {args.json}: {error.strerror}', file=sys.stderr)
            return 2
        print(f'runs written to {args.json}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
