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
Files the nodes write for the user (checkpoints, CSV): never anything but a regular file.

What the user has at a path stays: a directory, a symbolic link, a FIFO (whose opening would
block for ever), a socket or a device there is refused with a sentence that says which, and is
not opened, renamed or replaced. Opening uses O_NOFOLLOW and O_NONBLOCK and checks the opened
file again, so a path that changes between the check and the open is refused as well.
"""

import errno
import os
import stat
from typing import Optional

_KINDS = ((stat.S_ISDIR, 'a directory'), (stat.S_ISLNK, 'a symbolic link'),
          (stat.S_ISFIFO, 'a FIFO'), (stat.S_ISSOCK, 'a socket'),
          (stat.S_ISCHR, 'a character device'), (stat.S_ISBLK, 'a block device'))


class NotARegularFile(OSError):
    """Something other than a regular file is at the path; the message says what."""


def _kind(mode: int) -> str:
    return next((words for test, words in _KINDS if test(mode)), 'not a regular file')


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
