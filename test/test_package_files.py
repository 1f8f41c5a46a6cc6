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
The files that colcon and ros2 run rely on: setup.cfg, the resource marker, data_files, depends.

setup.py is read by distutils' run_setup(stop_after='init') in a child process, which evaluates
setup() without running any command.
"""

import ast
import configparser
import json
import os
import subprocess
import sys

from catkin_pkg.package import parse_package

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGE = 'aeq_ros'

# Python modules whose rosdep key is not python3-<module in lower case>
ROSDEP_KEYS = {
    'PIL': 'python3-pil',
    'cv2': 'python3-opencv',
    'rosbags': 'python3-rosbags-pip',
    'serial': 'python3-serial',
    'skimage': 'python3-skimage',
    'sklearn': 'python3-sklearn',
    'yaml': 'python3-yaml',
}
# ROS packages that are imported as Python modules of their own name (besides message packages)
ROS_MODULES = {
    'ament_index_python', 'builtin_interfaces', 'launch', 'launch_ros', 'message_filters',
    'rclpy', 'rosbag2_py', 'rosidl_runtime_py', 'tf2_ros',
}

SETUP_DATA_SCRIPT = """
import json
import setuptools  # noqa: F401 (before distutils: setuptools' own distutils)
from distutils.core import run_setup
distribution = run_setup('setup.py', stop_after='init')
print(json.dumps({
    'version': distribution.get_version(),
    'data_files': distribution.data_files or [],
}))
"""


def setup_data():
    """Return setup()'s version and data_files, as setup.py declares them."""
    result = subprocess.run(
        [sys.executable, '-c', SETUP_DATA_SCRIPT], cwd=ROOT, capture_output=True, text=True,
        timeout=120)
    assert result.returncode == 0, 'cannot read setup.py:\n' + result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1])


def installed_data_files():
    """Return the set of (install directory, source file) pairs of setup.py's data_files."""
    pairs = set()
    for entry in setup_data()['data_files']:
        assert isinstance(entry, list) and len(entry) == 2, 'data_files entry %r' % (entry,)
        directory, sources = entry
        pairs.update((directory, source) for source in sources)
    return pairs


def test_setup_cfg_installs_executables_where_ros2_run_looks():
    config = configparser.ConfigParser(interpolation=None)
    assert config.read(os.path.join(ROOT, 'setup.cfg')), 'no setup.cfg'
    assert config.get('develop', 'script_dir', fallback=None) == '$base/lib/' + PACKAGE
    assert config.get('install', 'install_scripts', fallback=None) == '$base/lib/' + PACKAGE


def test_resource_marker_is_an_empty_file():
    marker = os.path.join(ROOT, 'resource', PACKAGE)
    assert os.path.isfile(marker), 'resource/%s is missing' % PACKAGE
    assert os.path.getsize(marker) == 0, 'resource/%s is not empty' % PACKAGE


def test_data_files_install_marker_manifest_and_msg_configs():
    pairs = installed_data_files()
    expected = {
        ('share/ament_index/resource_index/packages', 'resource/' + PACKAGE),
        ('share/' + PACKAGE, 'package.xml'),
    }
    for dirpath, dirnames, filenames in os.walk(os.path.join(ROOT, 'msg_configs')):
        dirnames[:] = [d for d in dirnames if d[0] not in '._']
        relative = os.path.relpath(dirpath, ROOT).replace(os.sep, '/')
        expected.update(
            ('share/%s/%s' % (PACKAGE, relative), '%s/%s' % (relative, name))
            for name in filenames if name[0] not in '._')
    assert ('share/%s/msg_configs/scenes' % PACKAGE, 'msg_configs/scenes/scene1.txt') in expected
    missing = sorted(expected - pairs)
    assert not missing, 'setup.py data_files do not install:\n' + '\n'.join(
        '%s -> %s' % (source, directory) for directory, source in missing)


def imported_modules(path):
    """Return the top-level names of the modules a Python file imports absolutely."""
    with open(path, encoding='utf-8') as f:
        tree = ast.parse(f.read(), path)
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split('.')[0])
    return names


def is_ros_package(module):
    """Tell whether a module is a ROS package: in an ament index, or named like one."""
    prefixes = [sys.prefix] + os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
    return (
        module in ROS_MODULES or module.endswith(('_msgs', '_srvs', '_interfaces')) or
        any(
            os.path.isfile(os.path.join(
                prefix, 'share', 'ament_index', 'resource_index', 'packages', module))
            for prefix in prefixes if prefix))


def rosdep_key(module):
    """Return the rosdep key that provides a Python module."""
    if module in ROSDEP_KEYS:
        return ROSDEP_KEYS[module]
    if is_ros_package(module):
        return module
    return 'python3-' + module.lower().replace('_', '-')


def test_every_imported_third_party_module_is_an_exec_depend():
    package = parse_package(os.path.join(ROOT, 'package.xml'))
    declared = {dependency.name for dependency in package.exec_depends}
    missing = {}
    for dirpath, dirnames, filenames in os.walk(os.path.join(ROOT, PACKAGE)):
        dirnames[:] = sorted(d for d in dirnames if d[0] not in '._')
        for name in sorted(filenames):
            if not name.endswith('.py'):
                continue
            path = os.path.join(dirpath, name)
            for module in imported_modules(path):
                if module == PACKAGE or module in sys.stdlib_module_names:
                    continue
                key = rosdep_key(module)
                if key not in declared:
                    missing.setdefault(key, []).append(
                        '%s (import %s)' % (os.path.relpath(path, ROOT), module))
    assert not missing, 'package.xml lacks these exec_depend keys:\n' + '\n'.join(
        '<exec_depend>%s</exec_depend> for %s' % (key, ', '.join(users))
        for key, users in sorted(missing.items()))
