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
Checkpoints: a Trainer's learned state and what identifies it, saved atomically, loaded safely.

A checkpoint is a NumPy ``.npz`` archive of plain arrays plus one JSON text of metadata (map
hash, shape, start, goal, algorithm, seed, episode and every training setting). Its size follows
the map, not the episode budget (aeq_ros.core.learners.Trainer.state_arrays). Saving writes a
temporary file beside the target and moves it over with ``os.replace``, so a crash never leaves
half a file under the checkpoint's name; the temporaries of a write cut short (SIGKILL) are
removed by the next learner that claims the path. Loading never unpickles
(``allow_pickle=False``) and checks every value the compiled kernel trusts before the first step.

What the user has at the path stays: anything but a regular file there is refused
(aeq_ros.core.files), a rejected checkpoint is renamed to the first free ``.rejected``,
``.rejected.1``, ... and a lock file (``PATH.lock``, held with ``flock`` while the learner lives)
keeps a second learner from writing over the first one's checkpoint.
"""

from dataclasses import asdict
import fcntl
import glob
import hashlib
import json
import os
import tempfile
from typing import Any, Dict, List, Tuple
import zipfile

from aeq_ros.core.files import NotARegularFile, open_regular, path_problem
from aeq_ros.core.grid import Grid
from aeq_ros.core.kernel import (C_BEST_MOVES, C_CERTIFIED_EPISODE, C_CONVERGENCE_EPISODE,
                                 C_ENV_STEPS, C_HEAP_SIZE, C_PATH_MOVES, C_PLANNING_UPDATES,
                                 C_SEEN_PAIRS, C_STABLE_EPISODES, C_STOPPED)
from aeq_ros.core.learners import Trainer
import numpy as np

FORMAT = 'aeq_ros-checkpoint-2'


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: unreadable, not a checkpoint, or for another run."""


class CheckpointPathError(OSError):
    """The checkpoint path cannot be used at all (not a regular file, or another's); say why."""


def map_hash(grid: Grid) -> str:
    """Return a SHA-256 of the grid's shape and obstacles."""
    digest = hashlib.sha256(str(grid.blocked.shape).encode())
    digest.update(np.packbits(grid.blocked).tobytes())
    return digest.hexdigest()


def identity(trainer: Trainer) -> Dict[str, Any]:
    """Return what a checkpoint must match to be resumed by this trainer."""
    return {'format': FORMAT, 'map_hash': map_hash(trainer.grid),
            'shape': list(trainer.grid.blocked.shape), 'start': list(trainer.grid.start),
            'goal': list(trainer.grid.goal), 'config': asdict(trainer.config)}


def _temporary_prefix(path: str) -> str:
    return f'.{os.path.basename(path)}.tmp-'


def save_checkpoint(path: str, trainer: Trainer) -> None:
    """Write the trainer's state to ``path`` atomically; CheckpointPathError if it is no file."""
    problem = path_problem(path)
    if problem:
        raise CheckpointPathError(problem)
    meta = dict(identity(trainer), episode=trainer.episode,
                algorithm=trainer.config.algorithm, seed=trainer.config.seed)
    arrays = trainer.state_arrays()
    arrays['meta'] = np.array(json.dumps(meta))
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix=_temporary_prefix(path), dir=folder)
    try:
        with os.fdopen(handle, 'wb') as out:
            np.savez(out, **arrays)
            out.flush()
            os.fsync(out.fileno())
        problem = path_problem(path)  # something put there while this one was written
        if problem:
            raise CheckpointPathError(problem)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def load_checkpoint(path: str) -> Tuple[Dict[str, Any], Dict[str, np.ndarray]]:
    """Read a checkpoint's metadata and arrays; raise CheckpointError naming what is wrong."""
    try:
        handle = open_regular(path, os.O_RDONLY)
    except NotARegularFile as error:
        raise CheckpointPathError(error.strerror) from None
    except FileNotFoundError:
        raise
    except OSError as error:
        raise CheckpointError(f'{path} cannot be opened ({error.strerror or error})') from None
    try:
        with os.fdopen(handle, 'rb') as source, np.load(source, allow_pickle=False) as archive:
            arrays = {name: archive[name] for name in archive.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as error:
        raise CheckpointError(f'{path} is not a readable checkpoint ({error})') from None
    if 'meta' not in arrays:
        raise CheckpointError(f'{path} is not an aeq_ros checkpoint (no metadata)')
    try:
        meta = json.loads(str(arrays.pop('meta')))
    except ValueError as error:
        raise CheckpointError(f'{path} has unreadable metadata ({error})') from None
    if not isinstance(meta, dict) or meta.get('format') != FORMAT:
        raise CheckpointError(f'{path} is not an {FORMAT} file')
    return meta, arrays


def kernel_problems(trainer: Trainer) -> List[str]:
    """
    List what in a loaded trainer the compiled kernel would trust and must not.

    The kernel indexes with the counters, the path, the remembered pairs and the model without
    bounds checks, so a crafted value there would write out of bounds; a Q-table that is not
    finite would train on silently.
    """
    rows, cols = trainer.grid.rows, trainer.grid.cols
    cells, counters, found = rows * cols, trainer.counters, []
    if not np.isfinite(trainer.q).all():
        found.append('its Q-table holds values that are not finite')
    for counter, cells_of, what in ((C_PATH_MOVES, trainer.path, 'greedy path'),
                                    (C_BEST_MOVES, trainer.best_path, 'best path')):
        moves = int(counters[counter])
        if not -1 <= moves < cells:
            found.append(f'its {what} length {moves} is not in -1..{cells - 1}')
        elif moves >= 0:
            path = cells_of[:moves + 1]
            if not ((path >= 0).all() and (path[:, 0] < rows).all() and
                    (path[:, 1] < cols).all()):
                found.append(f'its {what} leaves the map')
    if not -1 <= counters[C_CERTIFIED_EPISODE] < max(trainer.episode, 0) or \
            counters[C_STOPPED] not in (0, 1):
        found.append('its certainty counters are out of range')
    found.extend(_heap_problems(trainer, cells))
    if min(counters[C_STABLE_EPISODES], counters[C_ENV_STEPS],
           counters[C_PLANNING_UPDATES]) < 0:
        found.append('a counter of it is negative')
    if not -1 <= counters[C_CONVERGENCE_EPISODE] < max(trainer.episode, 0):
        found.append(f'its convergence episode {counters[C_CONVERGENCE_EPISODE]} is not before '
                     f'episode {trainer.episode}')
    recent = trainer.history['success'][max(0, trainer.episode - trainer.config.success_window):
                                        trainer.episode]
    if not np.isin(recent, (0, 1)).all():
        found.append('its recent successes are not all 0 or 1')
    if not np.isin(trainer.model_terminal, (-1, 0, 1)).all():
        found.append('its model holds terminal flags other than -1, 0 and 1')
    seen = int(counters[C_SEEN_PAIRS])
    remembered = np.flatnonzero(trainer.model_terminal.ravel() >= 0)
    if trainer.config.algorithm != 'dyna_aeq':
        remembered = remembered[:0]  # the model is not used
    if seen != remembered.size:
        found.append(f'it counts {seen} remembered pairs, its model {remembered.size}')
    elif not np.array_equal(np.sort(trainer.seen_pairs[:seen]), remembered):
        found.append('its remembered pairs do not match its model')
    tried = trainer.model_terminal >= 0
    if trainer.model_next.shape == tried.shape and not (
            (trainer.model_next[tried] >= 0) & (trainer.model_next[tried] < cells)).all():
        found.append(f'its model leads to states outside 0..{cells - 1}')
    if not np.isfinite(trainer.model_reward).all():
        found.append('its model holds rewards that are not finite')
    return found


def _heap_problems(trainer: Trainer, cells: int) -> List[str]:
    """Check prioritized sweeping's queue: its size, its states and their positions."""
    size = int(trainer.counters[C_HEAP_SIZE])
    heap, position = trainer.heap, trainer.heap_position
    if not 0 <= size <= heap.size:
        return [f'its backup queue holds {size} states, at most {heap.size} fit']
    queued = heap[:size]
    if size and not ((queued >= 0) & (queued < min(cells, position.size))).all():
        return [f'its backup queue holds states outside 0..{cells - 1}']
    expected = np.full(position.size, -1, dtype=np.int64)
    expected[queued] = np.arange(size)
    if not np.array_equal(position, expected):
        return ['its backup queue and its positions disagree']
    if not (np.isfinite(trainer.heap_priority) & (trainer.heap_priority >= 0)).all():
        return ['its backup priorities are not finite and non-negative']
    return []


def resume(path: str, trainer: Trainer) -> int:
    """
    Load a matching checkpoint into a fresh trainer and return the episode it resumes from.

    Raises FileNotFoundError when there is no checkpoint, CheckpointPathError when the path is
    not a regular file, and CheckpointError when there is one that does not match this map,
    start, goal and settings, or is damaged (the trainer is then not to be used).
    """
    meta, arrays = load_checkpoint(path)
    wanted = identity(trainer)
    differs = [key for key in wanted if meta.get(key) != wanted[key]]
    if differs:
        raise CheckpointError(f'{path} belongs to another run (its {", ".join(differs)} '
                              f'differ{"s" if len(differs) == 1 else ""})')
    try:
        trainer.load_state_arrays(arrays)
    except (KeyError, ValueError) as error:
        raise CheckpointError(f'{path} is damaged: {error}') from None
    problems = kernel_problems(trainer)
    if problems:
        raise CheckpointError(f'{path} is damaged: {"; ".join(problems)}')
    return trainer.episode


def set_aside(path: str) -> str:
    """Move a rejected checkpoint to the first free .rejected name (keeping it); say where."""
    for number in range(1000):
        target = path + ('.rejected' if number == 0 else f'.rejected.{number}')
        if os.path.lexists(target):
            continue
        try:
            os.rename(path, target)
        except OSError as error:
            return f'could not be set aside ({error.strerror or error})'
        return f'set aside as {target}'
    return 'could not be set aside (1000 rejected copies are there already)'


class CheckpointLock:
    """The claim of one learner on a checkpoint path: ``PATH.lock``, held with flock."""

    def __init__(self, path: str, owner: str):
        """
        Claim ``path`` for ``owner`` (words naming this learner), and remove stale temporaries.

        Raises CheckpointPathError naming the holder when another learner has the path.
        """
        self.path, self._handle, lock_path = path, None, path + '.lock'
        try:
            folder = os.path.dirname(os.path.abspath(path))
            os.makedirs(folder, exist_ok=True)
            handle = open_regular(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as error:
            where = f' ({error.filename})' if error.filename else ''
            raise CheckpointPathError(f'cannot write the checkpoint {path}: '
                                      f'{error.strerror or error}{where}') from None
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.read(handle, 200).decode(errors='replace').strip() or 'unknown'
            os.close(handle)
            raise CheckpointPathError(f'{path} is in use by another learner ({holder}, holding '
                                      f'{lock_path}); this one keeps no checkpoint') from None
        self._handle = handle
        os.ftruncate(self._handle, 0)
        os.pwrite(self._handle, f'{owner}, pid {os.getpid()}\n'.encode(), 0)
        for stale in glob.glob(os.path.join(glob.escape(folder),
                                            glob.escape(_temporary_prefix(path)) + '*')):
            if not path_problem(stale):  # a write of an earlier learner, cut short
                os.unlink(stale)

    def release(self) -> None:
        """Give the path up (the lock file stays: removing it would race a new claimant)."""
        if self._handle is not None:
            os.close(self._handle)
            self._handle = None

    def __del__(self):
        """Release the claim when the lock is dropped."""
        self.release()
