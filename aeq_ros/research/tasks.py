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
One sweep's tasks: which scenarios of which .scen files, and one run of one of them.

A task is one scenario x algorithm x seed under one set of settings; :func:`run_task` runs it
with the project's one run loop (``core.learning.runs.run_once``) and returns its JSON-lines
record.
The optimum is the scenario file's; a least-cost search runs only with ``check_optimum``, the
convergence replay only with ``time_convergence``. Workers read the maps by path, once each.
"""

from dataclasses import dataclass, field
import hashlib
import json
import os
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.algorithms import spec_of
from aeq_ros.core.learning.runs import run_once
from aeq_ros.core.learning.trainer import warm_up
from aeq_ros.core.maps.map_source import BENCHMARK_SETTINGS
from aeq_ros.core.maps.movingai import (BenchmarkFileError, is_optimal, load_map, load_scen,
                                        OctileMap, scen_map_path, SCEN_SUFFIX, Scenario,
                                        scenario_grid)
from aeq_ros.core.maps.plan_measures import path_length
from aeq_ros.core.maps.search import least_cost_path

# The fields of a record that are timings: they differ between runs of the same task.
TIMING_FIELDS = ('setup_s', 'run_time_s', 'convergence_time_s', 'check_s')


@dataclass(frozen=True)
class Task:
    """One run: a scenario of a .scen file on its .map, an algorithm, a seed, the settings."""

    map_path: str
    scen_path: str
    scenario: Scenario
    algorithm: str
    seed: int
    settings: Tuple[Tuple[str, Any], ...] = ()  # LearnerConfig overrides, sorted by name
    check_optimum: bool = False
    time_convergence: bool = False
    key: str = field(default='', compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'key', run_key(
            os.path.basename(self.map_path), os.path.basename(self.scen_path),
            self.scenario.index, self.algorithm, self.seed, self.settings_id))

    @property
    def settings_id(self) -> str:
        """Return a short name of the settings (and the asked-for extras) the run is under."""
        text = json.dumps([list(self.settings), self.check_optimum, self.time_convergence])
        return hashlib.sha1(text.encode()).hexdigest()[:12]


def run_key(map_name: str, scen_name: str, index: int, algorithm: str, seed: int,
            settings_id: str) -> str:
    """Return the name of a run in a results file: what identifies it, once."""
    return f'{map_name}|{scen_name}#{index}|{algorithm}|{seed}|{settings_id}'


def parse_buckets(text: Optional[str]) -> Optional[Tuple[int, int]]:
    """Read ``A-B`` (inclusive) or ``A``; None: every bucket. ValueError names the problem."""
    if text is None:
        return None
    first, dash, last = text.partition('-')
    try:
        low, high = int(first), int(last) if dash else int(first)
    except ValueError:
        raise ValueError(f'--buckets takes A-B or A (whole numbers), got {text!r}') from None
    if low < 0 or high < low:
        raise ValueError(f'--buckets A-B needs 0 <= A <= B, got {text!r}')
    return low, high


def scen_files(paths: Sequence[str]) -> List[str]:
    """Return the .scen files named, a folder standing for every .scen in it (sorted)."""
    found: List[str] = []
    for path in paths:
        if os.path.isdir(path):
            found += sorted(os.path.join(folder, name) for folder, _, names in os.walk(path)
                            for name in names if name.endswith(SCEN_SUFFIX))
        else:
            found.append(path)
    if not found:
        raise BenchmarkFileError('no .scen file', ', '.join(paths))
    return found


def select(scenarios: List[Scenario], buckets: Optional[Tuple[int, int]],
           per_bucket: Optional[int]) -> List[Scenario]:
    """Return the scenarios of the buckets chosen, the first ``per_bucket`` of each."""
    chosen: List[Scenario] = []
    taken: Dict[int, int] = {}
    for scenario in scenarios:
        if buckets and not buckets[0] <= scenario.bucket <= buckets[1]:
            continue
        if per_bucket is not None and taken.get(scenario.bucket, 0) >= per_bucket:
            continue
        taken[scenario.bucket] = taken.get(scenario.bucket, 0) + 1
        chosen.append(scenario)
    return chosen


def run_settings(algorithm: str, overrides: Dict[str, Any]) -> Dict[str, Any]:
    """
    Return the settings of one algorithm's runs on a benchmark map.

    The benchmark's (BENCHMARK_SETTINGS: 8 moves, no inflation, radius 0) for a learner that
    plans on 8 moves; the paper's learners keep their 4 (eq. 6), and their plans are measured
    against the same octile optimum. A learner that stops once its path is certain gets its
    episode budget from the map's size (``derive_from_map``, as on real maps): 300 episodes
    end it long before that on a 512 x 512 maze. The overrides (the command's) win.
    """
    chosen = dict(BENCHMARK_SETTINGS)
    spec = spec_of(algorithm)
    if not spec.costs:
        chosen['connectivity'] = 4
    if spec.stops_when_certain and 'episodes' not in overrides:
        chosen['derive_from_map'] = True
    chosen.update(overrides)
    return chosen


def make_tasks(scen_paths: Sequence[str], algorithms: Sequence[str], seeds: Sequence[int],
               overrides: Dict[str, Any], map_path: Optional[str] = None,
               buckets: Optional[Tuple[int, int]] = None, per_bucket: Optional[int] = None,
               check_optimum: bool = False, time_convergence: bool = False) -> List[Task]:
    """
    Return every task of a sweep: each chosen scenario x algorithm x seed, in that order.

    Every scenario is checked against its map here (sizes, free endpoints), so a bad file is
    refused before any run (BenchmarkFileError, naming the file, the line and the reason).
    """
    tasks: List[Task] = []
    for scen_path in scen_files(scen_paths):
        scenarios = load_scen(scen_path)
        chosen = select(scenarios, buckets, per_bucket)
        if not chosen:
            continue
        found_map = scen_map_path(scen_path, scenarios, map_path)
        octile = cached_map(found_map)
        for scenario in chosen:
            scenario_grid(octile, scenario, scen_path)
        for scenario in chosen:
            for algorithm in algorithms:
                settings = tuple(sorted(run_settings(algorithm, overrides).items()))
                tasks += [Task(found_map, scen_path, scenario, algorithm, seed, settings,
                               check_optimum, time_convergence) for seed in seeds]
    return tasks


_MAPS: Dict[str, Tuple[float, OctileMap]] = {}


def cached_map(path: str) -> OctileMap:
    """Load a .map once per process (again when the file changes)."""
    try:
        stamp = os.stat(path).st_mtime_ns
    except OSError as error:
        raise BenchmarkFileError(f'cannot read: {error.strerror}', path) from None
    known = _MAPS.get(path)
    if known is None or known[0] != stamp:
        _MAPS[path] = (stamp, load_map(path))
    return _MAPS[path][1]


_WARMED = []


def run_task(task: Task) -> Dict[str, Any]:
    """Run one task with the project's run loop; return its record (one JSON line)."""
    if not _WARMED:  # once a process: the kernels compiled or loaded before any timed run
        warm_up()
        _WARMED.append(True)
    scenario = task.scenario
    grid = scenario_grid(cached_map(task.map_path), scenario, task.scen_path)
    config = LearnerConfig(algorithm=task.algorithm, seed=task.seed, **dict(task.settings))
    record: Dict[str, Any] = {
        'key': task.key, 'map': os.path.basename(task.map_path),
        'scen': os.path.basename(task.scen_path), 'scenario': scenario.index,
        'bucket': scenario.bucket, 'algorithm': task.algorithm, 'seed': task.seed,
        'settings': task.settings_id, 'connectivity': config.connectivity,
        'start': [scenario.start[1], scenario.start[0]],
        'goal': [scenario.goal[1], scenario.goal[0]],
        'optimal_length': scenario.optimal_length}
    if grid.start == grid.goal:  # nothing to learn: the empty plan, as the learner node says
        run = {'path': [list(grid.start)], 'setup_s': 0.0, 'run_time_s': 0.0, 'env_steps': 0,
               'converged': True, 'convergence_episode': None, 'convergence_time_s': None,
               'episodes': 0, 'stop_reason': 'start is the goal'}
    else:
        run = run_once(grid, config, time_convergence=task.time_convergence)
    length = path_length(run['path'])
    record.update({
        'path_length': None if length is None else round(length, 6),
        'moves': None if run['path'] is None else len(run['path']) - 1,
        'optimal': is_optimal(length, scenario.optimal_length),
        'success': run['path'] is not None,
        'setup_s': run['setup_s'], 'run_time_s': run['run_time_s'],
        'env_steps': run['env_steps'], 'converged': run['converged'],
        'convergence_episode': run['convergence_episode'], 'episodes': run['episodes'],
        'stop_reason': run['stop_reason']})
    if task.time_convergence:
        record['convergence_time_s'] = run['convergence_time_s']
    if task.check_optimum:
        began = time.perf_counter()
        found = least_cost_path(grid, 8)  # octile: the benchmark's measure, whatever the run's
        record['least_cost_length'] = None if found is None else round(found[0], 6)
        record['optimum_agrees'] = found is not None and is_optimal(found[0],
                                                                    scenario.optimal_length)
        record['check_s'] = round(time.perf_counter() - began, 7)
    return record
