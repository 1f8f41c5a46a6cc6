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
The claim of one learner on a checkpoint path: a lock file (``PATH.lock``) held with ``flock``.

It keeps a second learner from writing over the first one's checkpoint while the first lives,
names the temporary being written (so that the next holder removes a write cut short by
SIGKILL, and no other file), and remembers which file at the path is the holder's own. A
``PATH.lock`` that is not such a lock, or has other hard links, is refused and left as it is.
"""

import fcntl
import os
import re
import stat
from typing import Optional, Tuple

from aeq_ros.core.files import open_regular, path_problem

LOCK_LINE = re.compile(r'[^\n]*, pid \d+\n(temporary [^\n/]+\n)?')


class CheckpointPathError(OSError):
    """The checkpoint path cannot be used at all (not a regular file, or another's); say why."""


def temporary_prefix(path: str) -> str:
    """Return how the temporaries of a checkpoint being written at ``path`` are named."""
    return f'.{os.path.basename(path)}.tmp-'


class CheckpointLock:
    """
    The claim of one learner on a checkpoint path: ``PATH.lock``, held with flock.

    The lock file holds one line naming the holder and, while a checkpoint is written, a second
    one naming its temporary. What is at the path is the holder's own once it wrote it or
    resumed from it (:meth:`adopt`); until then a file there is not replaced.
    """

    def __init__(self, path: str, owner: str):
        """
        Claim ``path`` for ``owner`` (words naming this learner), and remove a stale temporary.

        Raises CheckpointPathError naming the holder when another learner has the path, and
        naming the problem when ``PATH.lock`` is not a lock file of this program.
        """
        self.path, self._handle, self.lock_path = path, None, path + '.lock'
        self._owner = f'{" ".join(owner.split())}, pid {os.getpid()}\n'
        self._own: Optional[Tuple[int, int]] = None  # (device, inode) of this holder's file
        handle = self._open()
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.read(handle, 200).decode(errors='replace').split('\n')[0] or 'unknown'
            os.close(handle)
            raise CheckpointPathError(f'{path} is in use by another learner ({holder}, holding '
                                      f'{self.lock_path}); this one keeps no checkpoint') from None
        self._handle = handle
        earlier = self._read_lock()
        self._write_lock(None)
        if earlier.startswith('temporary '):  # a write of the last holder, cut short
            stale = os.path.join(os.path.dirname(os.path.abspath(path)), earlier[10:])
            if earlier[10:].startswith(temporary_prefix(path)) and os.path.lexists(stale) \
                    and not path_problem(stale):
                os.unlink(stale)

    def _open(self) -> int:
        """Open (or make) the lock file: a regular file, one link, holding a lock line or empty."""
        try:
            os.makedirs(os.path.dirname(os.path.abspath(self.path)), exist_ok=True)
            handle = open_regular(self.lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as error:
            where = f' ({error.filename})' if error.filename else ''
            raise CheckpointPathError(f'cannot write the checkpoint {self.path}: '
                                      f'{error.strerror or error}{where}') from None
        info, text = os.fstat(handle), os.pread(handle, 1000, 0)
        problem = None
        if info.st_nlink != 1:
            problem = 'it has other hard links, so writing it would change another file'
        elif info.st_size > 500 or (text and not LOCK_LINE.fullmatch(
                text.decode(errors='replace'))):
            problem = 'it is not a checkpoint lock file'
        if problem:
            os.close(handle)
            raise CheckpointPathError(f'{self.lock_path} is left as it is: {problem}; this '
                                      f'learner keeps no checkpoint at {self.path}')
        return handle

    def _read_lock(self) -> str:
        """Return the lock file's second line ('' if none): the temporary being written."""
        lines = os.pread(self._handle, 1000, 0).decode(errors='replace').split('\n')
        return lines[1] if len(lines) > 1 else ''

    def _write_lock(self, temporary: Optional[str]) -> None:
        text = self._owner + (f'temporary {temporary}\n' if temporary else '')
        os.pwrite(self._handle, text.encode(), 0)
        os.ftruncate(self._handle, len(text.encode()))

    def note_temporary(self, name: Optional[str]) -> None:
        """Name in the lock file the temporary being written (None: none any more)."""
        if self._handle is not None:
            self._write_lock(name)

    def adopt(self) -> None:
        """Take the file now at the path as this holder's own (written by it, or resumed)."""
        info = os.lstat(self.path)
        self._own = (info.st_dev, info.st_ino)

    def replace_problem(self) -> Optional[str]:
        """Return why the file at the path must not be replaced by this holder, or None."""
        try:
            info = os.lstat(self.path)
        except FileNotFoundError:
            return None
        except OSError as error:
            return f'{self.path} cannot be examined ({error.strerror or error})'
        if stat.S_ISREG(info.st_mode) and (info.st_dev, info.st_ino) == self._own:
            return None
        return (f'{self.path} is a file this learner did not write; it is left as it is, and '
                'this learner keeps no checkpoint there: name a new file')

    def release(self) -> None:
        """Give the path up (the lock file stays: removing it would race a new claimant)."""
        if self._handle is not None:
            os.close(self._handle)
            self._handle = None

    def __del__(self):
        """Release the claim when the lock is dropped."""
        self.release()
