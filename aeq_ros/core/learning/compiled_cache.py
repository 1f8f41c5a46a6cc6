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
Where numba keeps the compiled kernel: a folder named by a hash of the core's sources.

numba keys a compiled function by its own file's time stamp only, and the kernel calls
functions of other core modules: a change in one of those would leave an old compiled kernel
in force. Named by the hash of every core source, the folder changes with any of them, however
the code is run (make, pytest, colcon, a console script). ``aeq_ros/core/__init__.py`` sets it,
so that it is in force before any core module is compiled.
"""

import hashlib
import os
import sys
import tempfile

# The core: this module lives in its learning room.
CORE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def sources_digest(folder: str = CORE) -> str:
    """Return a short hash of the paths and contents of the Python files under ``folder``."""
    digest = hashlib.sha256()
    for name in python_sources(folder):
        digest.update(name.encode() + b'\0')
        with open(os.path.join(folder, name), 'rb') as source:
            digest.update(source.read() + b'\0')
    return digest.hexdigest()[:16]


def python_sources(folder: str = CORE) -> list:
    """Return the Python files under ``folder`` and its rooms, relative to it, sorted."""
    found = []
    for here, dirs, files in os.walk(folder):
        dirs[:] = [name for name in dirs if name != '__pycache__']
        found += [os.path.relpath(os.path.join(here, name), folder)
                  for name in files if name.endswith('.py')]
    return sorted(found)


def cache_folder(environ=os.environ, folder: str = CORE) -> str:
    """
    Return the compiled cache's folder for the sources in ``folder``.

    Under ``AEQ_ROS_CACHE_DIR`` if set, else the user's cache (``XDG_CACHE_HOME`` or
    ``~/.cache``) in ``aeq_ros/numba``; where that cannot be written, the temporary folder.
    """
    base = environ.get('AEQ_ROS_CACHE_DIR') or os.path.join(
        environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache'),
        'aeq_ros')
    path = os.path.join(base, 'numba', sources_digest(folder))
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        path = os.path.join(tempfile.gettempdir(), f'aeq_ros-{os.getuid()}', 'numba',
                            sources_digest(folder))
    return path


def use_cache_folder() -> str:
    """Point numba (this process's and its children's) at :func:`cache_folder`; return it."""
    path = cache_folder()
    os.environ['NUMBA_CACHE_DIR'] = path
    numba = sys.modules.get('numba')
    if numba is not None:  # imported already: its configuration was read at that import
        numba.config.CACHE_DIR = path
    return path


# What a run says before it compiles (``learners.warm_up``), once per change of the core.
COMPILING_NOTICE = 'compiling the learners, about a minute, once (numba keeps them in {folder})'
# Written in the folder once every compiled function is in it.
WARM_MARKER = 'warm'


def current_folder() -> str:
    """Return the folder numba uses in this process (set by :func:`use_cache_folder`)."""
    return os.environ.get('NUMBA_CACHE_DIR') or cache_folder()


def is_warm(folder: str = '') -> bool:
    """Whether the compiled functions for these sources are cached (:func:`mark_warm`)."""
    return os.path.exists(os.path.join(folder or current_folder(), WARM_MARKER))


def mark_warm(folder: str = '') -> None:
    """Record that every compiled function is cached (a folder not writable stays cold)."""
    try:
        with open(os.path.join(folder or current_folder(), WARM_MARKER), 'w') as marker:
            marker.write('numba cached every compiled function of these sources\n')
    except OSError:
        pass
