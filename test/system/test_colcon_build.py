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
colcon builds the package and lays it out where ros2 run and ament_index look.

The package source is copied into a workspace under tmp_path and built there by the colcon of the
interpreter that runs the tests. colcon needs no sourced ROS install for an ament_python package,
so the build runs with the underlay variables (AMENT_PREFIX_PATH, COLCON_PREFIX_PATH,
CMAKE_PREFIX_PATH) and the user's colcon settings (COLCON_*, ~/.colcon) taken out of its
environment: an aeq_ros already built in an underlay or a defaults.yaml cannot change the result.
"""

import os
import shutil
import subprocess
import sys

from conftest import REPO as ROOT
import pytest

PACKAGE = 'aeq_ros'
EXECUTABLES = ('gridmap', 'learner', 'planner', 'monitor', 'recorder', 'bringup', 'experiment')
# top-level entries of the source tree that are no part of the package's source
NOT_SOURCE = {'build', 'install', 'log', 'fresh-clone'}
UNDERLAY_VARIABLES = {'AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH', 'CMAKE_PREFIX_PATH'}


def find_colcon():
    """Return the colcon beside the running interpreter, or else the one on PATH, or None."""
    beside = os.path.join(os.path.dirname(sys.executable), 'colcon')
    if os.path.isfile(beside) and os.access(beside, os.X_OK):
        return beside
    return shutil.which('colcon')


def ignore_non_source(directory, names):
    """Leave out the venv, VCS and colcon spaces, nested packages, caches and egg-info."""
    ignored = {
        name for name in names
        if name == '__pycache__' or name.endswith(('.egg-info', '.pyc'))}
    if os.path.samefile(directory, ROOT):
        ignored.update(
            name for name in names
            if name[0] == '.' or name in NOT_SOURCE or
            os.path.isfile(os.path.join(directory, name, 'package.xml')))
    return ignored


def tail(text, lines=40):
    """Return the last lines of a text."""
    return '\n'.join(text.splitlines()[-lines:])


def test_colcon_build(tmp_path):
    colcon = find_colcon()
    if colcon is None:
        pytest.skip('colcon is not installed (pip install colcon-core colcon-ros '
                    'colcon-python-setup-py)')
    workspace = tmp_path / 'ws'
    shutil.copytree(ROOT, workspace / 'src' / PACKAGE, ignore=ignore_non_source)
    env = {
        name: value for name, value in os.environ.items()
        if name not in UNDERLAY_VARIABLES and not name.startswith('COLCON_')}
    env['COLCON_HOME'] = str(tmp_path / 'colcon_home')
    result = subprocess.run(
        [colcon, 'build', '--base-paths', 'src'], cwd=workspace, env=env,
        stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, 'colcon build failed:\n%s\n%s' % (
        tail(result.stdout), tail(result.stderr))

    prefix = workspace / 'install' / PACKAGE
    assert prefix.is_dir(), 'colcon built no package %s:\n%s\n%s' % (
        PACKAGE, tail(result.stdout), tail(result.stderr))
    lib = prefix / 'lib' / PACKAGE
    missing = [
        name for name in EXECUTABLES
        if not ((lib / name).is_file() and os.access(lib / name, os.X_OK))]
    assert not missing, 'no executable %s in %s (it has %s)' % (
        ', '.join(missing), lib, sorted(os.listdir(lib)) if lib.is_dir() else 'no such directory')
    for relative in (
            'share/ament_index/resource_index/packages/' + PACKAGE,
            'share/%s/package.xml' % PACKAGE,
            'share/%s/msg_configs/scenes/scene1.txt' % PACKAGE):
        assert (prefix / relative).is_file(), '%s is not installed' % relative
    assert (prefix / 'share' / PACKAGE / 'hook' / 'ament_prefix_path.dsv').is_file(), \
        'colcon did not build %s as an ament_python package (is colcon-ros installed?)' % PACKAGE
