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
hash, shape, start, goal, algorithm, seed, episode and every training setting). Saving writes a
temporary file beside the target and moves it over with ``os.replace``, so a crash never leaves
half a file under the checkpoint's name. Loading never unpickles (``allow_pickle=False``).
"""

from dataclasses import asdict
import hashlib
import json
import os
import tempfile
from typing import Any, Dict, Tuple
import zipfile

from aeq_ros.core.grid import Grid
from aeq_ros.core.learners import Trainer
import numpy as np

FORMAT = 'aeq_ros-checkpoint-1'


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


def save_checkpoint(path: str, trainer: Trainer) -> None:
    """Write the trainer's state to ``path`` atomically."""
    meta = dict(identity(trainer), episode=trainer.episode,
                algorithm=trainer.config.algorithm, seed=trainer.config.seed)
    arrays = trainer.state_arrays()
    arrays['meta'] = np.array(json.dumps(meta))
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    handle, temporary = tempfile.mkstemp(prefix='.checkpoint-', suffix='.npz', dir=folder)
    try:
        with os.fdopen(handle, 'wb') as out:
            np.savez(out, **arrays)
            out.flush()
            os.fsync(out.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def load_checkpoint(path: str) -> Tuple[Dict[str, Any], Dict[str, np.ndarray]]:
    """Read a checkpoint's metadata and arrays; raise CheckpointError naming what is wrong."""
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {name: archive[name] for name in archive.files}
    except FileNotFoundError:
        raise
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


def resume(path: str, trainer: Trainer) -> int:
    """
    Load a matching checkpoint into a fresh trainer and return the episode it resumes from.

    Raises FileNotFoundError when there is no checkpoint, and CheckpointError when there is one
    that does not match this map, start, goal and settings, or is damaged.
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
    return trainer.episode


def set_aside(path: str) -> str:
    """Move a rejected checkpoint out of the way (keeping it for a person); say where."""
    target = path + '.rejected'
    try:
        os.replace(path, target)
    except OSError as error:
        return f'could not be set aside ({error.strerror or error})'
    return f'set aside as {target}'
