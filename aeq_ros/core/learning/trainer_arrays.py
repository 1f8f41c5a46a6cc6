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
The arrays a Trainer keeps: made as its registry entry says, grown, and checked on a resume.

A run holds the arrays of its entry's state (``learned_state``) and no others; the kernels,
compiled for one signature, get one-element stand-ins for the groups a learner has no use for
(``unused_model``, ``unused_heap``), made for the call and never read. A learner that writes
an array before it reads it may have it allocated unfilled (``filled=False``): the queue
positions and the tried flags are filled still, so its setup costs little on a large map.
"""

import json
from typing import Callable, Dict, NamedTuple, Optional, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.algorithms import AlgorithmSpec
from aeq_ros.core.learning.kernel import (C_BEST_MOVES, C_CERTIFIED_EPISODE, C_CONVERGENCE_EPISODE,
                                          C_PATH_MOVES, Heap, Model, N_COUNTERS, Settings)
from aeq_ros.core.learning.schedules import Schedule
from aeq_ros.core.learning.sweeping import optimistic_q, UNKNOWN
from aeq_ros.core.learning.updates import N_ACTIONS
from aeq_ros.core.maps.grid import Grid, MAX_COST
import numpy as np

HISTORY_ROOM = 4096  # episodes of history made at the start
HISTORY_TYPES = {'success': np.int8, 'steps': np.int64, 'return': np.float64,
                 'epsilon': np.float64, 'alpha': np.float64, 'path_moves': np.int64,
                 'converged': np.int8, 'elapsed_s': np.float64}


def initial_values(grid: Grid, config: LearnerConfig, spec: AlgorithmSpec,
                   warm_start: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Return the Q-table a run starts from (rows * cols, 4).

    The optimistic learners: the values of an obstacle-free grid of this size; the others:
    ``q_init`` everywhere. A warm start (what an earlier run on this shape learned) replaces it.
    """
    if spec.optimistic:
        q = optimistic_q(grid.rows, grid.cols, grid.goal[0], grid.goal[1], config.gamma)
    else:
        q = np.full((grid.rows * grid.cols, N_ACTIONS), config.q_init, dtype=np.float64)
    if warm_start is not None:
        if warm_start.shape != q.shape:
            raise ValueError(f'a warm start needs a Q-table of shape {q.shape}, got '
                             f'{warm_start.shape}')
        q[:] = warm_start
    return q


def kernel_settings(config: LearnerConfig, spec: AlgorithmSpec, cells: int) -> Settings:
    """Return the settings the episodes kernel reads, as the types it is compiled for."""
    return Settings(
        rule=int(spec.rule), plans=bool(spec.pairs),
        stops_when_certain=bool(spec.stops_when_certain),
        schedule=int(Schedule[config.schedule_name.upper()]),
        episodes=int(config.episodes), T1=int(config.T1), T2=int(config.T2), T3=int(config.T3),
        success_window=int(config.success_window), max_steps=int(config.max_steps or cells),
        convergence_window=int(config.convergence_window),
        planning_steps=int(config.planning_steps),
        collision_ends=bool(config.collision_ends_episode), gamma=float(config.gamma),
        alpha_start=float(config.alpha_start), alpha_end=float(config.alpha_end),
        step1=float(config.step1), step2=float(config.step2), step3=float(config.step3),
        rate=float(config.rate), epsilon=float(config.epsilon))


def new_counters() -> np.ndarray:
    """Return the counters of a run that has not begun (the unset ones -1)."""
    counters = np.zeros(N_COUNTERS, dtype=np.int64)
    for unset in (C_PATH_MOVES, C_CONVERGENCE_EPISODE, C_BEST_MOVES, C_CERTIFIED_EPISODE):
        counters[unset] = -1
    return counters


def new_state(spec: AlgorithmSpec, cells: int, q: np.ndarray, moves: int, path_room: int,
              filled: bool = True, **own: np.ndarray) -> NamedTuple:
    """
    Return the entry's state (``spec.state``) for a run that has not begun.

    ``q``: its table; ``moves``: the model's moves a cell; ``path_room``: cells the paths hold;
    ``own``: arrays of the learner's own that are made by its module. Only the fields the state
    names are made: every move untried, no cell queued.
    """
    allocate = np.zeros if filled else np.empty
    makers: Dict[str, Callable[[], np.ndarray]] = {
        'q': lambda: q, 'counters': new_counters,
        'path': lambda: np.zeros((path_room, 2), dtype=np.int64),
        'best_path': lambda: np.zeros((path_room, 2), dtype=np.int64),
        'model_next': lambda: allocate((cells, moves), dtype=np.int64),
        'model_reward': lambda: allocate((cells, moves), dtype=np.float64),
        'model_terminal': lambda: np.full((cells, moves), UNKNOWN, dtype=np.int8),
        'seen_pairs': lambda: np.zeros(cells * N_ACTIONS, dtype=np.int64),
        'heap': lambda: allocate(cells, dtype=np.int64),
        'heap_position': lambda: np.full(cells, -1, dtype=np.int64),
        'heap_priority': lambda: allocate(cells, dtype=np.float64)}
    return spec.state(**{name: own[name] if name in own else makers[name]()
                         for name in spec.state_fields})


def unused_model() -> Model:
    """Return the model group of a kernel call for a learner without one (never read)."""
    return Model(np.zeros((1, 1), dtype=np.int64), np.zeros((1, 1), dtype=np.float64),
                 np.full((1, 1), UNKNOWN, dtype=np.int8), np.zeros(1, dtype=np.int64))


def unused_heap() -> Heap:
    """Return the heap group of a kernel call for a learner without one (never read)."""
    return Heap(np.zeros(1, dtype=np.int64), np.full(1, -1, dtype=np.int64),
                np.zeros(1, dtype=np.float64))


def new_history(episodes: int) -> Dict[str, np.ndarray]:
    """
    Return the per-episode history, with room for the first of a budget of ``episodes``.

    'success' doubles as the kernels' record for sRate. It grows with the episodes trained
    (``grow_history``), so a derived budget of millions costs nothing until used.
    """
    room = min(episodes, HISTORY_ROOM)
    return {name: np.zeros(room, dtype=kind) for name, kind in HISTORY_TYPES.items()}


def grow_history(history: Dict[str, np.ndarray], episodes: int, budget: int) -> int:
    """Grow ``history`` in place (doubling, up to ``budget``) to hold ``episodes``; its room."""
    room = history['success'].size
    if episodes > room:
        room = min(budget, max(episodes, 2 * room))
        for name, values in history.items():
            grown = np.zeros(room, dtype=values.dtype)
            grown[:values.size] = values
            history[name] = grown
    return room


def travel_costs(grid: Grid, config: LearnerConfig) -> np.ndarray:
    """
    Return what entering each cell costs beyond its length: multiplier x cost / MAX_COST.

    A 1 x 1 array when the grid has no costs, the settings ask for none (``inflation_radius``
    or the multiplier 0), or none is above 0: the kernel then skips it.
    """
    if grid.costs is None or config.inflation_radius <= 0 or \
            config.cost_travel_multiplier == 0 or not grid.costs.any():
        return np.zeros((1, 1))
    return config.cost_travel_multiplier * grid.costs.astype(np.float64) / MAX_COST


def saved_whole_number(saved, name: str) -> int:
    """Return a saved whole number (a 0-d integer array); ValueError if it is not one."""
    if not isinstance(saved, np.ndarray) or saved.shape != () or saved.dtype.kind not in 'iu':
        raise ValueError(f'saved {name} is not one whole number')
    return int(saved)


def checked_saved_state(arrays: Dict[str, np.ndarray], targets: Dict[str, np.ndarray],
                        bit_generator) -> Tuple[dict, float]:
    """
    Check a saved state (``Trainer.state_arrays``) against the arrays it is to replace.

    Every target needs a saved array of its shape and type, the seconds trained one finite
    number, and the Generator's state one that ``bit_generator``'s kind accepts. Returns that
    state and the seconds; a ValueError names the first that does not fit.
    """
    for name, target in targets.items():
        saved = arrays.get(name)
        if not isinstance(saved, np.ndarray) or saved.shape != target.shape or \
                saved.dtype != target.dtype:
            found = 'nothing' if saved is None else f'{getattr(saved, "dtype", "?")} ' \
                f'{getattr(saved, "shape", "?")}'
            raise ValueError(f'saved {name} is {found}, this run needs {target.dtype} '
                             f'{target.shape}')
    elapsed = arrays.get('elapsed_s')
    if not isinstance(elapsed, np.ndarray) or elapsed.shape != () or \
            elapsed.dtype != np.float64 or not 0.0 <= float(elapsed) < float('inf'):
        raise ValueError('saved elapsed_s is not one finite number of seconds')
    try:
        state = json.loads(str(arrays['rng_state']))
        probe = np.random.Generator(type(bit_generator)())
        probe.bit_generator.state = state  # raises on a state of another kind or shape
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        raise ValueError(f'saved random state is unusable ({error})') from None
    return state, float(elapsed)
