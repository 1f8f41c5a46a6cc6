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
Files written for the user (checkpoints, CSV, reports, runs): never anything but a regular file.

What the user has at a path stays: a directory, a symbolic link, a FIFO (whose opening would
block for ever), a socket or a device there is refused with a sentence that says which, and is
not opened, renamed or replaced. Opening uses O_NOFOLLOW and O_NONBLOCK and checks the opened
file again, so a path that changes between the check and the open is refused as well.

A command's outputs (``report --out DIR``, ``experiment --json PATH``) go only into what the
command made: a new (or empty) folder, which then holds a marker file listing what was written
(``MARKER``), and a file whose first bytes are the command's signature. Such a folder is the
command's to replace (the files the marker lists are removed first, so no old picture stays); a
folder holding anything else, or a file without the signature, is refused, and not touched.

A file a peer names at run time (the gridmap's ``map_yaml``, ``scene``, ``~/load_map``) is read
only inside the folder the node was started with (:func:`start_up_folder`,
:func:`outside_folder_problem`); the files a node writes are named at start-up only.
"""

import errno
import os
import stat
from typing import List, Optional, Sequence

_KINDS = ((stat.S_ISDIR, 'a directory'), (stat.S_ISLNK, 'a symbolic link'),
          (stat.S_ISFIFO, 'a FIFO'), (stat.S_ISSOCK, 'a socket'),
          (stat.S_ISCHR, 'a character device'), (stat.S_ISBLK, 'a block device'))


class NotARegularFile(OSError):
    """Something other than a regular file is at the path; the message says what."""


def _kind(mode: int) -> str:
    return next((words for test, words in _KINDS if test(mode)), 'not a regular file')


def start_up_folder(given: str, start_up_files: Sequence[Optional[str]]) -> str:
    """
    Return the folder a node was started with, for the files a peer names at run time.

    ``given`` when set (a read-only setting); else the folder of the first of
    ``start_up_files`` (the files its start-up settings name; None: a setting naming none);
    else the working directory it was started in. Links and ``..`` are resolved.
    """
    named = next((path for path in start_up_files if path), None)
    folder = given or (os.path.dirname(os.path.abspath(named)) if named else os.getcwd())
    return os.path.realpath(folder)


def outside_folder_problem(path: str, folder: str, setting: str) -> Optional[str]:
    """
    Say why ``path``, named at run time by ``setting``, may not be read; None when it may.

    It must lie inside ``folder`` (start_up_folder) once links and ``..`` are resolved, so a
    peer cannot have a node read a file elsewhere. The answer depends on the name alone, not
    on whether a file is there.
    """
    real = os.path.realpath(path)
    if os.path.commonpath([real, folder]) == folder:
        return None
    return (f'{setting} {path!r} is outside {folder!r}, the folder this node was started '
            'with: a file named at run time must lie in it')


def path_problem(path: str) -> Optional[str]:
    """Return why ``path`` cannot be written as a regular file ('... is a FIFO'), or None."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return None
    except OSError as error:
        return f'{path} cannot be examined ({error.strerror or error})'
    if stat.S_ISREG(mode):
        return None
    return f'{path} is {_kind(mode)}, not a regular file; it is left as it is'


def open_regular(path: str, flags: int, mode: int = 0o666) -> int:
    """
    Open a regular file (never through a link, never blocking) and return its descriptor.

    Raises NotARegularFile when something else is at ``path``, and OSError as os.open does.
    """
    problem = path_problem(path)
    if problem:
        raise NotARegularFile(errno.EINVAL, problem)
    try:
        handle = os.open(path, flags | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, mode)
    except OSError as error:
        if error.errno in (errno.ELOOP, errno.EISDIR, errno.ENXIO):  # changed since the check
            raise NotARegularFile(error.errno, path_problem(path) or str(error)) from None
        raise
    opened = os.fstat(handle).st_mode
    if not stat.S_ISREG(opened):
        os.close(handle)
        raise NotARegularFile(errno.EINVAL, f'{path} is {_kind(opened)}, not a regular file; '
                              'it is left as it is')
    os.set_blocking(handle, True)
    return handle


MARKER = '.aeq_ros-output'
_MARKER_HEAD = 'aeq_ros output folder, written by '
_IN_PROGRESS = '(a run in progress: every file here is its own)'


class NotOurs(OSError):
    """The path holds something the command did not write; the message says what."""


def owned_file_problem(path: str, signature: bytes) -> Optional[str]:
    """Return why ``path`` may not be (over)written by a command whose files begin so, or None."""
    problem = path_problem(path)
    if problem or not os.path.lexists(path):
        return problem
    try:
        handle = open_regular(path, os.O_RDONLY)
    except OSError as error:
        return f'{path} cannot be examined ({error.strerror or error})'
    with os.fdopen(handle, 'rb') as existing:
        head = existing.read(len(signature))
    if head != signature:
        return (f'{path} exists and was not written by this command; it is left as it is '
                '(remove it or choose another path)')
    return None


def write_owned_file(path: str, text: str, signature: bytes) -> None:
    """
    Write ``text`` (which begins with ``signature``) to a new file or one the command wrote.

    The text goes to a new file beside ``path`` that then replaces it, so nothing is written
    through a link. Raises NotOurs (see ``owned_file_problem``) or OSError.
    """
    if not text.encode('utf-8').startswith(signature):
        raise ValueError('the text does not begin with its signature')
    problem = owned_file_problem(path, signature)
    if problem:
        raise NotOurs(errno.EEXIST, problem)
    folder, name = os.path.split(os.path.abspath(path))
    temporary = os.path.join(folder, f'.{name}.{os.getpid()}.tmp')
    try:
        with os.fdopen(open_regular(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644),
                       'w', encoding='utf-8') as out:
            out.write(text)
        os.replace(temporary, path)
    finally:
        if os.path.lexists(temporary):
            os.unlink(temporary)


def _listed(path: str) -> Optional[List[str]]:
    """Return the names a folder's marker lists, or None when it has no marker of ours."""
    marker = os.path.join(path, MARKER)
    if path_problem(marker) or not os.path.lexists(marker):
        return None
    with os.fdopen(open_regular(marker, os.O_RDONLY), encoding='utf-8',
                   errors='replace') as source:
        lines = source.read().splitlines()
    if not lines or not lines[0].startswith(_MARKER_HEAD):
        return None
    if lines[1:] == [_IN_PROGRESS]:  # a run cut short: what it left is its own, files alone
        return [name for name in os.listdir(path) if name != MARKER]
    return [line for line in lines[1:] if line and os.sep not in line and line not in
            ('.', '..', MARKER)]


def claim_folder(path: str, command: str) -> None:
    """
    Make ``path`` the command's output folder: new, empty, or one it wrote before (emptied).

    Raises NotOurs naming what is there that the command did not write (nothing is removed
    then), or OSError.
    """
    problem = path_problem(path)
    if problem and not os.path.isdir(path) or os.path.islink(path):
        raise NotOurs(errno.EEXIST, problem or f'{path} is a symbolic link; it is left as it is')
    if not os.path.lexists(path):
        os.makedirs(path)
    entries = sorted(os.listdir(path))
    listed = _listed(path) if MARKER in entries else None
    if listed is None and entries:
        raise NotOurs(errno.EEXIST, f'{path} is a folder that {command} did not make (it holds '
                      f'{_some(entries)}); nothing is written into it (choose a new or empty '
                      'folder)')
    strangers = [name for name in entries if name != MARKER and
                 (name not in (listed or ()) or path_problem(os.path.join(path, name)))]
    if strangers:
        raise NotOurs(errno.EEXIST, f'{path} holds {_some(strangers)}, which {command} did '
                      'not write; nothing is written into it (remove that or choose another '
                      'folder)')
    for name in entries:
        if name != MARKER:
            os.unlink(os.path.join(path, name))
    _write_marker(path, command, [_IN_PROGRESS])


def seal_folder(path: str, command: str) -> None:
    """List in the marker every file now in the command's folder (all of them its own)."""
    _write_marker(path, command, sorted(name for name in os.listdir(path) if name != MARKER))


def _write_marker(path: str, command: str, names: List[str]) -> None:
    marker = os.path.join(path, MARKER)
    with os.fdopen(open_regular(marker, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644), 'w',
                   encoding='utf-8') as out:
        out.write('\n'.join([_MARKER_HEAD + command + '; the files it wrote here (the next run '
                             'replaces them):'] + names) + '\n')


def _some(names: List[str]) -> str:
    shown = ', '.join(names[:3])
    return shown + (f' and {len(names) - 3} more' if len(names) > 3 else '')


# --- files named to be read (maps, scenes, parameter files) ---------------------------------
# A path a peer names may be anyone's file: a refusal says only that it cannot be read as what
# was asked and which requirement of that format it misses, never a character, a length, a
# value or a position of its content, nor whether it exists (missing, unreadable, a folder or
# a FIFO are one reason).


NO_FILE = 'there is no readable regular file there'


class UnreadableFile(ValueError):
    """A named file cannot be read as what was asked; the message reveals nothing of it."""


def cannot_read_as(path: str, what: str, why: str = NO_FILE) -> str:
    """Return the one sentence of a refusal of a named file: '{path} cannot be read as ...'."""
    return f'{path} cannot be read as {what}: {why}'


def read_named_file(path: str, what: str, max_bytes: Optional[int] = None) -> bytes:
    """
    Return the bytes of a regular file (never through a FIFO, a device or a folder).

    Raises UnreadableFile with one sentence for every failure to open or read it, and for a
    file larger than ``max_bytes``.
    """
    try:
        handle = open_regular(path, os.O_RDONLY)
    except (OSError, ValueError):  # ValueError: a NUL in the path
        raise UnreadableFile(cannot_read_as(path, what)) from None
    with os.fdopen(handle, 'rb') as source:
        try:
            data = source.read(-1 if max_bytes is None else max_bytes + 1)
        except OSError:
            raise UnreadableFile(cannot_read_as(path, what)) from None
    if max_bytes is not None and len(data) > max_bytes:
        raise UnreadableFile(cannot_read_as(path, what, f'it is larger than {what} can be '
                                            f'({max_bytes} bytes at most)'))
    return data
