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
the map, not the episode budget (aeq_ros.core.learning.trainer.Trainer.state_arrays). Saving writes
a temporary file beside the target and moves it over with ``os.replace``, so a crash never leaves
half a file under the checkpoint's name; the lock file names the temporary while it is written,
so the next learner that claims the path removes that one (a write cut short by SIGKILL) and no
other file. Loading never unpickles (``allow_pickle=False``), refuses a file larger than the
run's state could make and an archive with compressed members (no zip bomb), and checks every
structure the compiled kernel indexes before the first step; any error while loading, of any
type, rejects the file.

What the user has at the path stays: anything but a regular file there is refused
(aeq_ros.core.files), and so is a file that does not begin as an aeq_ros checkpoint; a rejected
checkpoint is renamed to the first free ``.rejected``, ``.rejected.1``, ...; a file is replaced
only once it is this learner's own (it wrote it, or resumed from it), which the path's lock
(aeq_ros.core.storage.checkpoint_lock) keeps track of.
"""

from dataclasses import asdict
import hashlib
import json
import os
import secrets
from typing import Any, Dict, List, Optional, Tuple
import zipfile

from aeq_ros.core.files import NotARegularFile, open_regular, path_problem
from aeq_ros.core.learning.kernel import (C_BEST_MOVES, C_CERTIFIED_EPISODE, C_CONVERGENCE_EPISODE,
                                          C_ENV_STEPS, C_HEAP_SIZE, C_PATH_MOVES,
                                          C_PLANNING_UPDATES, C_SEEN_PAIRS, C_STABLE_EPISODES,
                                          C_STOPPED)
from aeq_ros.core.learning.paths import is_valid_path
from aeq_ros.core.learning.trainer import Trainer
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.storage.checkpoint_lock import (CheckpointLock, CheckpointPathError,
                                                  temporary_prefix)
import numpy as np

FORMAT = 'aeq_ros-checkpoint-2'
MAX_MEMBERS = 32  # a checkpoint has 16 arrays
HEADROOM_BYTES = 1 << 20  # the metadata and the archive's own records, beside the arrays
# The local header of a zip's first member, as np.savez writes a trainer's arrays: q first.
FIRST_MEMBER = b'q.npy'


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: unreadable, not a checkpoint, or for another run."""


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


def save_checkpoint(path: str, trainer: Trainer, lock: Optional[CheckpointLock] = None) -> None:
    """
    Write the trainer's state to ``path`` atomically; CheckpointPathError if it is no file.

    A learner whose state its session keeps (``AlgorithmSpec.state`` None) is refused.

    With the ``lock`` of the path, a file already there is replaced only when it is the lock
    holder's own, and the temporary is named in the lock file while it is written.
    """
    if trainer.spec.state is None:
        raise CheckpointError(f'{trainer.config.algorithm} keeps no run state to save: what it '
                              'learned lives in its session')
    problem = path_problem(path) or (lock.replace_problem() if lock else None)
    if problem:
        raise CheckpointPathError(problem)
    meta = dict(identity(trainer), episode=trainer.episode,
                algorithm=trainer.config.algorithm, seed=trainer.config.seed)
    arrays = trainer.state_arrays()
    arrays['meta'] = np.array(json.dumps(meta))
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    # Named in the lock file before it exists: a write cut short at any moment leaves no
    # temporary the next holder does not know of.
    name = temporary_prefix(path) + secrets.token_hex(8)
    temporary = os.path.join(folder, name)
    if lock:
        lock.note_temporary(name)
    created = False
    try:
        handle = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW |
                         os.O_CLOEXEC, 0o600)
        created = True  # from here on the temporary is this writer's, to remove on failure
        with os.fdopen(handle, 'wb') as out:
            np.savez(out, **arrays)
            out.flush()
            os.fsync(out.fileno())
        # Something put there while this one was written stays too.
        problem = path_problem(path) or (lock.replace_problem() if lock else None)
        if problem:
            raise CheckpointPathError(problem)
        os.replace(temporary, path)
        if lock:
            lock.adopt()
    except BaseException:
        if created and os.path.lexists(temporary):
            os.unlink(temporary)
        raise
    finally:
        if lock:
            lock.note_temporary(None)


def not_ours(path: str) -> str:
    """Say that ``path`` holds a file that is no aeq_ros checkpoint, which stays as it is."""
    return (f'{path} is not an aeq_ros checkpoint (it does not begin as one); it is left as it '
            'is, and this learner keeps no checkpoint: name a new file')


def _begins_as_checkpoint(source) -> bool:
    """Whether a file begins as np.savez writes a trainer: a zip whose first member is q.npy."""
    head = source.read(30 + len(FIRST_MEMBER))
    source.seek(0)
    return (len(head) == 30 + len(FIRST_MEMBER) and head[:4] == b'PK\x03\x04'
            and int.from_bytes(head[26:28], 'little') == len(FIRST_MEMBER)
            and head[30:] == FIRST_MEMBER)


def _check_archive(source, path: str, max_bytes: Optional[int]) -> None:
    """Refuse, before anything is decompressed, a file that could expand beyond its size."""
    size = os.fstat(source.fileno()).st_size
    if max_bytes is not None and size > max_bytes:
        raise CheckpointError(f'{path} is {size} bytes, more than a checkpoint of this run can '
                              f'be ({max_bytes})')
    with zipfile.ZipFile(source) as archive:
        members = archive.infolist()
        if len(members) > MAX_MEMBERS:
            raise CheckpointError(f'{path} has {len(members)} members, a checkpoint at most '
                                  f'{MAX_MEMBERS}')
        if any(member.compress_type != zipfile.ZIP_STORED or
               member.file_size != member.compress_size for member in members) or \
                sum(member.file_size for member in members) > size:
            raise CheckpointError(f'{path} has compressed members, which a checkpoint never '
                                  'has')
    source.seek(0)


def load_checkpoint(path: str, max_bytes: Optional[int] = None
                    ) -> Tuple[Dict[str, Any], Dict[str, np.ndarray]]:
    """
    Read a checkpoint's metadata and arrays; raise CheckpointError naming what is wrong.

    CheckpointPathError when the file is no regular file or does not begin as a checkpoint
    (it is not to be set aside: it is not this program's); a file over ``max_bytes`` or with
    compressed members is refused before anything is decompressed.
    """
    try:
        handle = open_regular(path, os.O_RDONLY)
    except NotARegularFile as error:
        raise CheckpointPathError(error.strerror) from None
    except FileNotFoundError:
        raise
    except OSError as error:
        raise CheckpointError(f'{path} cannot be opened ({error.strerror or error})') from None
    with os.fdopen(handle, 'rb') as source:
        if not _begins_as_checkpoint(source):
            raise CheckpointPathError(not_ours(path))
        try:
            _check_archive(source, path, max_bytes)
            with np.load(source, allow_pickle=False) as archive:
                arrays = {name: archive[name] for name in archive.files}
        except CheckpointError:
            raise
        except Exception as error:  # noqa: B902 (whatever a crafted file raises, it is refused)
            raise CheckpointError(f'{path} is not a readable checkpoint '
                                  f'({_short(error)})') from None
    if 'meta' not in arrays:
        raise CheckpointError(f'{path} is not an aeq_ros checkpoint (no metadata)')
    try:
        meta = json.loads(str(arrays.pop('meta')))
    except Exception as error:  # noqa: B902 (RecursionError on deep nesting, too)
        raise CheckpointError(f'{path} has unreadable metadata ({_short(error)})') from None
    if not isinstance(meta, dict) or meta.get('format') != FORMAT:
        raise CheckpointError(f'{path} is not an {FORMAT} file')
    return meta, arrays


def _short(error: BaseException) -> str:
    """Name an error by its type alone: its message may quote the file's bytes."""
    return type(error).__name__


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
            found.extend(_path_problems(trainer, cells_of[:moves + 1], what))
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
    if trainer.spec.model:
        found.extend(_model_problems(trainer, cells))
    elif counters[C_SEEN_PAIRS] != 0:
        found.append(f'it counts {counters[C_SEEN_PAIRS]} remembered pairs and keeps no model')
    return found


def _model_problems(trainer: Trainer, cells: int) -> List[str]:
    """Check a saved model of tried moves: flags, the pairs drawn from it, cells, rewards."""
    state, found = trainer.state, []
    if not np.isin(state.model_terminal, (-1, 0, 1)).all():
        found.append('its model holds terminal flags other than -1, 0 and 1')
    seen = int(trainer.counters[C_SEEN_PAIRS])
    remembered = np.flatnonzero(state.model_terminal.ravel() >= 0)
    if not trainer.spec.pairs:
        remembered = remembered[:0]  # no pairs are drawn from the model
    if seen != remembered.size:
        found.append(f'it counts {seen} remembered pairs, its model {remembered.size}')
    elif trainer.spec.pairs and not np.array_equal(np.sort(state.seen_pairs[:seen]), remembered):
        found.append('its remembered pairs do not match its model')
    tried = state.model_terminal >= 0
    if not ((state.model_next[tried] >= 0) & (state.model_next[tried] < cells)).all():
        found.append(f'its model leads to states outside 0..{cells - 1}')
    if not np.isfinite(state.model_reward).all():
        found.append('its model holds rewards that are not finite')
    return found


def _path_problems(trainer: Trainer, cells: np.ndarray, what: str) -> List[str]:
    """Check a saved path: on the map, free cells, 4-adjacent steps, start to goal, no loop."""
    grid = trainer.grid
    if not ((cells >= 0).all() and (cells[:, 0] < grid.rows).all() and
            (cells[:, 1] < grid.cols).all()):
        return [f'its {what} leaves the map']
    path = [(int(row), int(col)) for row, col in cells]
    if not is_valid_path(path, grid) or len(set(path)) != len(path):
        return [f'its {what} is no path: not over free cells in single steps from the start to '
                'the goal, each cell once']
    return []


def _heap_problems(trainer: Trainer, cells: int) -> List[str]:
    """Check prioritized sweeping's queue: distinct states, matching positions, heap order."""
    size = int(trainer.counters[C_HEAP_SIZE])
    if not trainer.spec.heap:
        return [] if size == 0 else [f'its backup queue holds {size} states and it keeps none']
    state = trainer.state
    heap, position, priority = state.heap, state.heap_position, state.heap_priority
    room = min(heap.size, position.size, priority.size, cells)
    if not 0 <= size <= room:
        return [f'its backup queue holds {size} states, at most {room} fit']
    queued = heap[:size]
    if size and not ((queued >= 0) & (queued < room)).all():
        return [f'its backup queue holds states outside 0..{room - 1}']
    if np.unique(queued).size != size:
        return ['its backup queue holds a state more than once']
    expected = np.full(position.size, -1, dtype=np.int64)
    expected[queued] = np.arange(size)
    if not np.array_equal(position, expected):
        return ['its backup queue and its positions disagree']
    # min_heap's order, lowest first: the keys are minus the backups' urgencies (sweeping).
    if not (np.isfinite(priority) & (priority <= 0)).all():
        return ['its backup priorities are not finite and non-positive']
    if size > 1 and (priority[queued[1:]] < priority[queued[(np.arange(1, size) - 1) // 2]]).any():
        return ['its backup queue is not in priority order']
    return []


def resume(path: str, trainer: Trainer) -> int:
    """
    Load a matching checkpoint into a fresh trainer and return the episode it resumes from.

    Raises FileNotFoundError when there is no checkpoint, CheckpointPathError when the path is
    not a regular file, and CheckpointError when there is one that does not match this map,
    start, goal and settings, or is damaged (the trainer is then not to be used).
    """
    kept = trainer.state_arrays().values() if trainer.spec.state is not None else ()
    limit = sum(array.nbytes for array in kept) + HEADROOM_BYTES
    meta, arrays = load_checkpoint(path, limit)
    if not trainer.spec.resumable:  # its arrays are not checked: none may reach its kernel
        raise CheckpointError(f'{path}: {trainer.config.algorithm} does not resume from '
                              'checkpoints')
    wanted = identity(trainer)
    try:
        differs = [key for key in wanted if meta.get(key) != wanted[key]]
    except Exception as error:  # noqa: B902 (a comparison that recurses too deep, say)
        raise CheckpointError(f'{path} has unusable metadata ({_short(error)})') from None
    if differs:
        raise CheckpointError(f'{path} belongs to another run (its {", ".join(differs)} '
                              f'differ{"s" if len(differs) == 1 else ""})')
    try:
        trainer.load_state_arrays(arrays)
        problems = kernel_problems(trainer)
    except (KeyError, ValueError) as error:
        raise CheckpointError(f'{path} is damaged: {error}') from None
    except Exception as error:  # noqa: B902 (OverflowError from a crafted random state, ...)
        raise CheckpointError(f'{path} is damaged: {_short(error)}') from None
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
