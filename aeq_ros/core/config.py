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
The learner's settings: one dataclass, the single source of defaults, ranges and descriptions.

The learner node declares one ROS parameter per field, with the field's description and range;
the experiment command and the tests build the same dataclass directly.
"""

from dataclasses import dataclass, field, fields, MISSING, replace
import math
from typing import Any, Dict, List, Optional, Tuple

from aeq_ros.core.learning.algorithms import (  # noqa: F401 (Algorithm re-exported)
    Algorithm, ALGORITHMS, names_where, REGISTRY)
from aeq_ros.core.learning.schedules import SCHEDULES


# Each algorithm's own exploration schedule (READING 7: the baselines use the linear one).
DEFAULT_SCHEDULE = {name: spec.schedule for name, spec in REGISTRY.items()}
# What the descriptions below say of each algorithm, from its registry entry.
_OWN_SCHEDULES = ', '.join(
    f"{' and '.join(name for name in ALGORITHMS if DEFAULT_SCHEDULE[name] == schedule)}: "
    f'{schedule}' for schedule in dict.fromkeys(DEFAULT_SCHEDULE.values()))
_PLANNING_STEPS = '; '.join(f'{name}: {spec.planning_steps}' for name, spec in REGISTRY.items()
                            if spec.planning_steps)
_ON_COSTS = names_where('costs')


def _setting(default: Any, description: str, low: Optional[float] = None,
             high: Optional[float] = None, open_low: bool = False, open_high: bool = False,
             choices: Tuple[str, ...] = (), restarts: bool = True,
             lengths: Tuple[int, ...] = (), read_only: bool = False):
    """
    Declare a field with what a ROS ParameterDescriptor needs and what validation checks.

    ``read_only``: set at start-up only (command line, parameter file), refused at run time. A
    bound (max_cells), a file a node writes (checkpoint_path, csv_path, bag_path) and the folder
    the files a peer names must lie in (map_folder) are so: a bound any peer on the domain can
    lift is no bound, and a path it can name is a file it can have written anywhere
    (docs/security.md).
    """
    metadata = {'description': description, 'low': low, 'high': high, 'open_low': open_low,
                'open_high': open_high, 'choices': choices, 'restarts': restarts,
                'lengths': lengths, 'read_only': read_only}
    if isinstance(default, list):
        return field(default_factory=lambda: list(default), metadata=metadata)
    return field(default=default, metadata=metadata)


@dataclass
class LearnerConfig:
    """Everything a training run depends on; the paper's constants are the defaults (READING 6)."""

    algorithm: str = _setting('aeq', 'learning algorithm', choices=ALGORITHMS)
    schedule: str = _setting('', "exploration schedule; '' uses the algorithm's own "
                             f'({_OWN_SCHEDULES})', choices=('',) + SCHEDULES)
    episodes: int = _setting(300, "training episodes in a run (the paper's Tmax)", 1, 10_000_000)
    seed: int = _setting(0, 'seed of the random generator: same seed, same Q-table and path',
                         0, 2**31 - 1)
    gamma: float = _setting(0.9, 'discount factor', 0.0, 1.0)
    # READING 6: the paper gives no values; docs/learning_rate.md shows the sweep that chose
    # these (scripts/sweep_learning_rate.py, on seeds the experiment does not report).
    alpha_start: float = _setting(0.3, 'learning rate at the first episode (decays linearly)',
                                  0.0, 1.0, open_low=True)
    alpha_end: float = _setting(0.1, 'learning rate at the last episode', 0.0, 1.0,
                                open_low=True)
    T1: int = _setting(100, 'episodes of AEQ stage 1 (exploration)', 1, 10_000_000)
    T2: int = _setting(100, 'episodes of AEQ stage 2 (explore while exploiting)', 1, 10_000_000)
    T3: int = _setting(100, 'episodes of AEQ stage 3 (exploitation)', 1, 10_000_000)
    step1: float = _setting(0.4, 'AEQ stage-1 step size, in (0, 0.5)', 0.0, 0.5,
                            open_low=True, open_high=True)
    step2: float = _setting(0.2, 'AEQ stage-2 step size, in (0, 1)', 0.0, 1.0,
                            open_low=True, open_high=True)
    step3: float = _setting(0.4, "AEQ stage-3 step size, in (0.5, 1); the paper's 0.4 is "
                            'outside its own range, so (0, 1) is accepted', 0.0, 1.0,
                            open_low=True, open_high=True)
    rate: float = _setting(0.4, 'AEQ stage 2 speeds up while sRate exceeds this rate', 0.0, 1.0)
    success_window: int = _setting(10, 'episodes in sRate, the recent success rate', 1, 100_000)
    epsilon: float = _setting(0.9, 'greedy probability of the constant schedule', 0.0, 1.0)
    max_steps: int = _setting(0, 'step cap of an episode, which then truncates; 0 means '
                              'rows * cols', 0, 100_000_000)
    convergence_window: int = _setting(20, 'converged once the greedy path stays the same for '
                                       'this many more episodes (READING 8)', 1, 1_000_000)
    planning_steps: int = _setting(10, _PLANNING_STEPS, 0, 100_000)
    q_init: float = _setting(0.0, 'initial value of every Q-table entry', -1000.0, 1000.0)
    unknown_is_free: bool = _setting(False, 'treat unknown map cells (-1) as free; by default '
                                     'they count as occupied (READING 4)')
    robot_radius: float = _setting(0.0, 'metres: cells whose centre lies within this distance '
                                   "of an occupied cell's centre are blocked, as nav2's "
                                   'inflation layer does; 0: no inflation', 0.0, 100.0)
    planning_resolution: float = _setting(0.0, 'metres per planning cell: the map is coarsened '
                                          'to the nearest whole number of map cells, a planning '
                                          'cell blocked if any map cell in it is; 0: the '
                                          "map's own", 0.0, 100.0)
    derive_from_map: bool = _setting(False, 'derive gamma and the episode budget from the '
                                     "planning grid's size (see docs/real_maps.md) instead of "
                                     'the values given')
    max_training_s: float = _setting(0.0, 'end training after this many seconds of it, with the '
                                     'best greedy path found so far; 0: no limit', 0.0, 1e6)
    connectivity: int = _setting(4, "moves from a cell: 4 (the paper's left, right, up, down) "
                                 'or 8 (diagonals too, never past a blocked corner; '
                                 f'{_ON_COSTS})', 4, 8)
    inflation_radius: float = _setting(0.0, "metres, nav2's: cells within it of an obstacle "
                                       'cost more to enter (at least robot_radius; 0: no '
                                       f'costs; {_ON_COSTS})', 0.0, 100.0)
    cost_scaling_factor: float = _setting(3.0, "nav2's: how fast the cost falls with the "
                                          'distance past robot_radius (per metre)', 0.0,
                                          100.0, open_low=True)
    cost_travel_multiplier: float = _setting(2.0, "Smac 2D's: a move costs its length times 1 "
                                             '+ this x cost / 252 of the cell it enters', 0.0,
                                             1000.0)
    collision_ends_episode: bool = _setting(True, 'a collision ends the episode (READING 3, the '
                                            "paper's learners); false: the agent stays where "
                                            'it was, learns the wall and goes on')

    @property
    def schedule_name(self) -> str:
        """Return the schedule in force: the explicit one, or the algorithm's own."""
        return self.schedule or DEFAULT_SCHEDULE.get(self.algorithm, 'aeq')

    def problems(self) -> List[str]:
        """Every reason this configuration cannot run, one sentence each; empty when it can."""
        found = problems_of(self)
        if self.connectivity not in (4, 8):
            found.append(f'connectivity must be 4 or 8, got {self.connectivity}')
        costs = REGISTRY[self.algorithm].costs if self.algorithm in REGISTRY else True
        if not costs and (self.connectivity != 4 or self.inflation_radius > 0):
            found.append(f'connectivity 8 and inflation costs are for {_ON_COSTS}; '
                         f'{self.algorithm} keeps eq. 6 on 4 moves (connectivity 4, '
                         'inflation_radius 0)')
        if 0 < self.inflation_radius < self.robot_radius:
            found.append(f'inflation_radius ({self.inflation_radius:g} m) must be at least '
                         f'robot_radius ({self.robot_radius:g} m), or 0 for no costs')
        if not found and not math.isclose(self.step1 + self.step2 + self.step3, 1.0,
                                          abs_tol=1e-9):
            found.append(f"step1 + step2 + step3 must be 1 (the paper's rule), got "
                         f'{self.step1} + {self.step2} + {self.step3} = '
                         f'{self.step1 + self.step2 + self.step3:g}')
        if not found and self.algorithm in REGISTRY:
            found.extend(REGISTRY[self.algorithm].problems(self))
        return found

    def validated(self) -> 'LearnerConfig':
        """Return self, or raise ValueError listing every problem."""
        found = self.problems()
        if found:
            raise ValueError('; '.join(found))
        return self


# derive_from_map: gamma keeps the longest possible path (every cell once) worth more than
# exp(-GAMMA_HORIZON_NATS) of the goal, far from underflow; the budget allows EPISODES_PER_CELL
# episodes a planning cell: each episode that misses the goal teaches a new move (at most four
# a cell), and mazes, the worst case measured, need about one a cell.
GAMMA_FLOOR = 0.99
GAMMA_CEILING = 1.0 - 1e-6
GAMMA_HORIZON_NATS = 100.0
EPISODES_PER_CELL = 2.0
MIN_DERIVED_EPISODES = 1000


def derive_for_grid(config: LearnerConfig, rows: int, cols: int) -> Tuple[LearnerConfig, str]:
    """
    Return the settings for a grid of this size, and a sentence saying what was chosen.

    Without ``derive_from_map`` the settings are returned as they are. The choice uses only the
    grid's size (never its cells), so the learner still learns the map only by moving in it.
    """
    if not config.derive_from_map:
        return config, ''
    cells = rows * cols
    gamma = min(GAMMA_CEILING, max(GAMMA_FLOOR, 1.0 - GAMMA_HORIZON_NATS / cells))
    episodes = int(min(10_000_000, max(MIN_DERIVED_EPISODES, EPISODES_PER_CELL * cells)))
    derived = replace(config, gamma=round(gamma, 9), episodes=episodes)
    return derived, (f'derived from the {cols} x {rows} planning grid: gamma {derived.gamma:g}, '
                     f'at most {episodes} episodes')


def problems_of(settings_object: Any) -> List[str]:
    """Return the range and type problems of every field of a settings dataclass."""
    found = []
    for name, default, meta in settings(type(settings_object)):
        problem = check_value(name, getattr(settings_object, name), meta, type(default))
        if problem:
            found.append(problem)
    return found


# The words rcl's parameter parser reads as booleans (a `-p name:=value`).
_TRUE_WORDS = frozenset('y Y yes Yes YES true True TRUE on On ON'.split())
_FALSE_WORDS = frozenset('n N no No NO false False FALSE off Off OFF'.split())
_SPECIAL_FLOATS = {'.inf': math.inf, '+.inf': math.inf, '-.inf': -math.inf, '.nan': math.nan}


def parse_value(name: str, text: str, kind: type) -> Any:
    """
    Read a command-line value of a setting of type ``kind`` as ROS's ``-p name:=value`` does.

    Plain text, never YAML: no tags, no aliases, no nesting; ``1e6`` is a number. Raises
    ValueError naming the setting and what it takes (never repeating a long value).
    """
    word = text.strip()
    shown = repr(word) if len(word) <= 40 else f'a value of {len(word)} characters'
    if kind is bool:
        if word in _TRUE_WORDS or word in _FALSE_WORDS:
            return word in _TRUE_WORDS
        raise ValueError(f'{name} must be true or false, got {shown}')
    if kind is int:
        try:
            return int(word, 0) if word[:2].lower() in ('0x', '0o', '0b') else int(word)
        except ValueError:
            raise ValueError(f'{name} must be an integer, got {shown}') from None
    if kind is float:
        if word.lower() in _SPECIAL_FLOATS:
            return _SPECIAL_FLOATS[word.lower()]
        try:
            return float(word)
        except ValueError:
            raise ValueError(f'{name} must be a number, got {shown}') from None
    if kind is str:
        return text
    raise ValueError(f'{name} cannot be given on the command line')


def check_value(name: str, value: Any, meta: Dict[str, Any], kind: type) -> Optional[str]:
    """Return why ``value`` is not acceptable for setting ``name``, or None."""
    if kind is list:
        if not isinstance(value, (list, tuple)) or not all(
                isinstance(item, (int, float)) and not isinstance(item, bool)
                and math.isfinite(item) for item in value):
            return f'{name} must be a list of finite numbers, got {value!r}'
        if meta.get('lengths') and len(value) not in meta['lengths']:
            counts = ' or '.join(str(count) for count in meta['lengths'])
            return f'{name} must have {counts} numbers, got {len(value)}'
        return None
    if kind is bool:
        return None if isinstance(value, bool) else f'{name} must be true or false'
    if kind is int and (isinstance(value, bool) or not isinstance(value, int)):
        return f'{name} must be an integer, got {value!r}'
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f'{name} must be a number, got {value!r}'
        if not math.isfinite(value):
            return f'{name} must be finite, got {value!r}'
    if kind is str:
        if not isinstance(value, str):
            return f'{name} must be a string, got {value!r}'
        if meta.get('choices') and value not in meta['choices']:
            return f'{name} must be one of {", ".join(repr(c) for c in meta["choices"])}, ' \
                   f'got {value!r}'
        return None
    low, high = meta.get('low'), meta.get('high')
    if low is not None and (value < low or (meta.get('open_low') and value == low)):
        return f'{name} must be {"above" if meta.get("open_low") else "at least"} {low}, ' \
               f'got {value!r}'
    if high is not None and (value > high or (meta.get('open_high') and value == high)):
        return f'{name} must be {"below" if meta.get("open_high") else "at most"} {high}, ' \
               f'got {value!r}'
    return None


def restarting_changes(old: Any, new: Any) -> List[str]:
    """List the fields that differ between two settings objects and start a new run."""
    return [name for name, _, meta in settings(type(old))
            if meta['restarts'] and getattr(old, name) != getattr(new, name)]


def settings(settings_class: type = None) -> List[Tuple[str, Any, Dict[str, Any]]]:
    """Return the (name, default, metadata) of every field of a settings dataclass, in order."""
    result = []
    for spec in fields(settings_class or LearnerConfig):
        default = spec.default if spec.default is not MISSING else spec.default_factory()
        result.append((spec.name, default, dict(spec.metadata)))
    return result


@dataclass
class LearnerNodeConfig:
    """The learner node's own settings, beside the training settings of LearnerConfig."""

    episode_period_s: float = _setting(0.0, 'seconds between episodes, to watch training in '
                                       'RViz; 0 trains as fast as it can', 0.0, 3600.0,
                                       restarts=False)
    exit_when_done: bool = _setting(False, 'end the node once training has finished',
                                    restarts=False)
    min_episode_subscribers: int = _setting(0, 'wait for this many subscribers of aeq/episode '
                                            'before training, so none misses an episode', 0,
                                            1000, restarts=False)
    chunk_seconds: float = _setting(0.02, 'longest stretch of training between two turns of '
                                    'the executor', 0.001, 10.0, open_low=False, restarts=False)
    occupied_from: int = _setting(50, 'map cells with at least this value are obstacles', 1,
                                  100)
    max_cells: int = _setting(4_000_000, 'largest map accepted, in cells', 1, 2**30,
                              restarts=False, read_only=True)
    warm_start: bool = _setting(True, 'after a new map of the same shape (same start, goal and '
                                'settings), start from the Q-table learned so far and explore '
                                'with the constant schedule (greedy with probability epsilon)',
                                restarts=False)
    checkpoint_path: str = _setting('', 'save the learned state to this file; the first run '
                                    'after start-up resumes from it when it matches; empty: no '
                                    'checkpoints', restarts=False, read_only=True)
    checkpoint_every: int = _setting(50, 'episodes between checkpoints', 1, 100_000_000,
                                     restarts=False)
    plan_period_s: float = _setting(0.5, 'while training, publish a changed greedy path on plan '
                                    'at most this often (every change when episode_period_s '
                                    'paces the run; always when it ends)', 0.0, 3600.0,
                                    restarts=False)
    visual_period_s: float = _setting(2.0, 'seconds between updates of aeq/value and aeq/policy '
                                      'while training (they are also sent when a run ends)',
                                      0.1, 3600.0, restarts=False)
    progress_period_s: float = _setting(5.0, 'seconds between progress lines in the log during '
                                        'long training', 0.1, 3600.0, restarts=False)
    restart_delay_s: float = _setting(0.05, 'wait this long after a new map, start or goal '
                                      'before restarting, so that a burst restarts once (at '
                                      'most 10 times this after its first message)', 0.0,
                                      10.0, restarts=False)
    run_tag: str = _setting('', 'a word put before every run id (bringup gives one of its own, '
                            'so that its monitor follows only its runs); empty: none',
                            restarts=False)


@dataclass
class GridmapConfig:
    """The grid-map publisher's settings."""

    scene: str = _setting('scene1', 'a built-in scene (scene1, scene2), a scene file path, a '
                          'generator spec (random:, maze:, office:, aisles:) or a map YAML')
    map_yaml: str = _setting('', 'a map_server map YAML; wins over scene when set')
    map_folder: str = _setting('', 'a map file named at run time (map_yaml, scene, ~/load_map) '
                               'must lie in this folder; empty: the folder of the start-up '
                               'map file, else the working directory', read_only=True)
    frame_id: str = _setting('map', 'frame of the map, start and goal')
    resolution: float = _setting(1.0, 'metres per cell of a scene', 0.0, 1000.0, open_low=True)
    origin: list = _setting([0.0, 0.0, 0.0], "map-frame [x, y, yaw] of a scene's bottom-left "
                            'corner', lengths=(3,))
    start: list = _setting([], "[x, y] of the start in metres; empty: the scene's S",
                           lengths=(0, 2))
    goal: list = _setting([], "[x, y] of the goal in metres; empty: the scene's G",
                          lengths=(0, 2))


@dataclass
class MonitorConfig:
    """The success-rate monitor's settings."""

    window: int = _setting(10, "episodes in the windowed success rate (the paper's sRate)", 1,
                           1_000_000)
    log_every: int = _setting(10, 'log a line every this many episodes', 1, 1_000_000)
    csv_path: str = _setting('', 'write every episode to this CSV file (appending to one this '
                             'monitor wrote before); empty: none', read_only=True)
    exit_when_done: bool = _setting(False, "end the node once a run's last episode has arrived; "
                                    'exit code 1 if any of its episodes never did',
                                    restarts=False)
    run_tag: str = _setting('', 'follow only runs whose id begins with this word and a dash (a '
                            "learner's run_tag); the episodes of others are ignored; empty: "
                            'every run', restarts=False)
    min_rate_subscribers: int = _setting(0, 'hold the episodes, publishing no rate, until this '
                                         'many subscribers of aeq/success_rate have come, so '
                                         'none misses a rate (bringup --record: its recorder)',
                                         0, 1000, read_only=True)


@dataclass
class RecorderConfig:
    """The bag recorder's settings."""

    bag_path: str = _setting('', 'folder of the rosbag2 bag to write (MCAP storage); it must '
                             'not exist yet', read_only=True)

    def problems(self) -> List[str]:
        """Every reason the recorder cannot start with these settings."""
        return problems_of(self) or ([] if self.bag_path else [
            'bag_path is empty: name the folder of the bag to write'])
