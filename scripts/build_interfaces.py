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
Build the interface packages the planner needs (nav2_msgs, bond, tf2_msgs) into a venv of wheels.

    .venv/bin/python scripts/build_interfaces.py [--build-dir DIR]

The packages in interfaces/ hold only what the planner uses: nav2_msgs' actions
ComputePathToPose and ComputePathThroughPoses, its costmap services and messages (Jazzy's
definitions, so the same type hashes as nav2's), bond's Constants and Status, and tf2_msgs'
TFMessage. Each is configured, built and installed with CMake into the prefix of the
interpreter that runs this script (the venv, where the wheels put ament_cmake and rosidl), all
side by side. Exit status 0: built; 1: it failed, and the log's end is shown; 2: something
needed is missing, and what is said. A real Jazzy install needs none of this: its nav2_msgs,
bond and tf2_msgs are used (package.xml depends on them).

Two builds at once (two ``make interfaces``) take turns: each holds an exclusive lock on a file
in the venv (fcntl) while it builds; the packages are installed into a temporary folder first
(CMake's DESTDIR) and moved into the venv file by file once all are built, and a hash of
interfaces/ is written beside them last. A build that finds that hash current, after waiting
for the lock, says so and exits 0 without building again.
"""

import argparse
import fcntl
import hashlib
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INTERFACES = os.path.join(ROOT, 'interfaces')
PACKAGES = ('nav2_msgs', 'bond', 'tf2_msgs')
CMAKE_MINIMUM = (3, 21)
# What the wheels of requirements.txt install, by the CMake package that shows it is there.
NEEDED_CMAKE_PACKAGES = ('ament_cmake', 'rosidl_cmake', 'rosidl_generator_py',
                         'rosidl_typesupport_fastrtps_c', 'python_cmake_module',
                         'nav_msgs', 'action_msgs')


def cmake_version(cmake: str):
    """Return CMake's version as a tuple of ints, or None when it cannot say."""
    try:
        text = subprocess.run([cmake, '--version'], capture_output=True, text=True,
                              timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    found = re.search(r'(\d+)\.(\d+)', text)
    return tuple(int(part) for part in found.groups()) if found else None


def missing_tools(prefix: str):
    """List what the build needs and this machine lacks, each with how to get it."""
    problems = []
    cmake = shutil.which('cmake')
    version = cmake and cmake_version(cmake)
    if cmake is None:
        problems.append('cmake is not installed (apt-get install cmake)')
    elif version is None or version < CMAKE_MINIMUM:
        problems.append(f'cmake {".".join(map(str, CMAKE_MINIMUM))} or newer is needed, '
                        f'{cmake} is {".".join(map(str, version or ())) or "unknown"}')
    for compiler, package in (('cc', 'gcc'), ('c++', 'g++')):
        if shutil.which(compiler) is None and shutil.which(package) is None:
            problems.append(f'no {compiler} compiler (apt-get install {package})')
    include = sysconfig.get_paths()['include']
    if not os.path.isfile(os.path.join(include, 'Python.h')):
        problems.append(f"Python's headers are not in {include} (apt-get install python3-dev)")
    absent = [name for name in NEEDED_CMAKE_PACKAGES
              if not os.path.isfile(os.path.join(prefix, 'share', name, 'cmake',
                                                 f'{name}Config.cmake'))]
    if absent:
        problems.append(f'the ROS build wheels are not in {prefix} ({", ".join(absent)} '
                        'missing): pip install -r requirements.txt')
    return problems


def build_env(prefix: str):
    """Return the environment for CMake: the prefix as the only ament and CMake prefix."""
    env = dict(os.environ, AMENT_PREFIX_PATH=prefix, CMAKE_PREFIX_PATH=prefix,
               PATH=os.pathsep.join([os.path.join(prefix, 'bin'), os.environ.get('PATH', '')]))
    env.pop('COLCON_PREFIX_PATH', None)
    return env


def sources_hash() -> str:
    """Return a hash of every file under interfaces/ (names and contents)."""
    digest = hashlib.sha256()
    for folder, dirs, files in sorted(os.walk(INTERFACES)):
        dirs.sort()
        for name in sorted(files):
            path = os.path.join(folder, name)
            digest.update(os.path.relpath(path, INTERFACES).encode() + b'\0')
            with open(path, 'rb') as source:
                digest.update(source.read() + b'\0')
    return digest.hexdigest()


def built_hash_path(prefix: str) -> str:
    """Where the hash of the interfaces built into ``prefix`` is kept."""
    return os.path.join(prefix, '.aeq_ros-interfaces.sha256')


def is_built(prefix: str, wanted: str) -> bool:
    """Whether ``prefix`` holds a finished build of the interfaces of hash ``wanted``."""
    try:
        with open(built_hash_path(prefix)) as kept:
            return kept.read().strip() == wanted
    except OSError:
        return False


def move_into(staged_prefix: str, prefix: str) -> None:
    """Move every file of a staged install into ``prefix``, each replaced at once."""
    for folder, _, files in os.walk(staged_prefix):
        target = os.path.join(prefix, os.path.relpath(folder, staged_prefix))
        os.makedirs(target, exist_ok=True)
        for name in files:
            os.replace(os.path.join(folder, name), os.path.join(target, name))


def start_build(package: str, build_dir: str, prefix: str, env):
    """Start configuring, building and installing one package; return (process, log path)."""
    source, binary = os.path.join(INTERFACES, package), os.path.join(build_dir, package)
    os.makedirs(binary, exist_ok=True)
    log_path = os.path.join(build_dir, f'{package}.log')
    steps = [
        ['cmake', '-S', source, '-B', binary, f'-DCMAKE_INSTALL_PREFIX={prefix}',
         f'-DPython3_EXECUTABLE={sys.executable}', '-DBUILD_TESTING=OFF',
         '-DCMAKE_BUILD_TYPE=Release'],
        ['cmake', '--build', binary, '--parallel', str(os.cpu_count() or 1)],
        ['cmake', '--install', binary]]  # under env's DESTDIR
    script = ' && '.join(' '.join(_quoted(word) for word in step) for step in steps)
    log = open(log_path, 'w')
    process = subprocess.Popen(['sh', '-c', script], stdout=log, stderr=subprocess.STDOUT,
                               stdin=subprocess.DEVNULL, env=env)
    log.close()
    return process, log_path


def _quoted(word: str) -> str:
    return "'" + word.replace("'", "'\\''") + "'"


def main(argv=None) -> int:
    """Build the PACKAGES into sys.prefix; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--build-dir', default=os.path.join(ROOT, 'build', 'interfaces'),
                        help='where CMake builds (default: build/interfaces)')
    args = parser.parse_args(argv)
    prefix = sys.prefix
    problems = missing_tools(prefix)
    if problems:
        print(f'build_interfaces: cannot build {", ".join(PACKAGES)}, so the planner and its '
              'tests cannot run: ' + '; '.join(problems), file=sys.stderr)
        return 2
    os.makedirs(args.build_dir, exist_ok=True)
    with open(os.path.join(prefix, '.aeq_ros-interfaces.lock'), 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # a second build waits here for the first
        wanted = sources_hash()
        if is_built(prefix, wanted):
            print(f'build_interfaces: nav2_msgs and bond are already built into {prefix}')
            return 0
        staging = tempfile.mkdtemp(prefix='install-', dir=args.build_dir)
        try:
            code = build(args.build_dir, prefix, staging)
            if code == 0:
                move_into(os.path.join(staging, prefix.lstrip(os.sep)), prefix)
                with open(built_hash_path(prefix), 'w') as kept:
                    kept.write(wanted + '\n')
            return code
        finally:
            shutil.rmtree(staging, ignore_errors=True)


def build(build_dir: str, prefix: str, staging: str) -> int:
    """Build both packages for ``prefix``, installed under ``staging``; return the status."""
    began = time.monotonic()
    env = dict(build_env(prefix), DESTDIR=staging)
    builds = {package: start_build(package, build_dir, prefix, env) for package in PACKAGES}
    failed = []
    for package, (process, log_path) in builds.items():
        if process.wait() != 0:
            failed.append(package)
            with open(log_path) as log:
                tail = log.read().splitlines()[-30:]
            print(f'build_interfaces: {package} failed; the end of {log_path}:\n' +
                  '\n'.join(tail), file=sys.stderr)
    if failed:
        return 1
    print(f'build_interfaces: {", ".join(PACKAGES)} built into {prefix} in '
          f'{time.monotonic() - began:.0f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
