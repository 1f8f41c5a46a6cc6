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
package.xml is valid (ament_xmllint, or the same checks without it).

ament_xmllint is not on PyPI, so in the venv the test checks by itself that package.xml is
well-formed, that catkin_pkg reads it as a format 3 manifest of an ament_python package without
warnings, and that its version is setup.py's. xmllint (libxml2-utils) checks it too where it is
on PATH.
"""

import ast
import os
import shutil
import subprocess
import xml.etree.ElementTree as ElementTree

from catkin_pkg.package import parse_package
import pytest

try:
    from ament_xmllint.main import main as ament_xmllint_main
except ImportError:  # not on PyPI: only a ROS 2 install has it
    ament_xmllint_main = None

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGE_XML = os.path.join(ROOT, 'package.xml')
SETUP_PY = os.path.join(ROOT, 'setup.py')


def setup_py_version():
    """Return the version= string of the setup() call in setup.py, read without running it."""
    with open(SETUP_PY, encoding='utf-8') as f:
        tree = ast.parse(f.read(), SETUP_PY)
    versions = [
        keyword.value for node in ast.walk(tree)
        if isinstance(node, ast.Call) and getattr(node.func, 'id', None) == 'setup'
        for keyword in node.keywords if keyword.arg == 'version']
    assert len(versions) == 1, 'setup.py has no single setup(version=...)'
    assert isinstance(versions[0], ast.Constant) and isinstance(versions[0].value, str), \
        'setup.py: version= is not a string literal'
    return versions[0].value


@pytest.mark.linter
@pytest.mark.xmllint
def test_xmllint(monkeypatch, capsys):
    if ament_xmllint_main is not None:
        monkeypatch.chdir(ROOT)
        rc = ament_xmllint_main(argv=['package.xml'])
        assert rc == 0, 'Found errors:\n' + capsys.readouterr().err
    ElementTree.parse(PACKAGE_XML)  # well-formed, or ParseError names the line
    warnings = []
    package = parse_package(PACKAGE_XML, warnings=warnings)
    assert not warnings, 'catkin_pkg warns about package.xml:\n' + '\n'.join(warnings)
    assert package.package_format == 3
    assert package.name == 'aeq_ros'
    assert package.get_build_type() == 'ament_python'
    assert package.version == setup_py_version(), \
        'package.xml has version %s, setup.py %s' % (package.version, setup_py_version())


@pytest.mark.linter
@pytest.mark.xmllint
def test_xmllint_command():
    xmllint = shutil.which('xmllint')
    if xmllint is None:
        pytest.skip('xmllint (Debian libxml2-utils) is not on PATH')
    result = subprocess.run(
        [xmllint, '--noout', PACKAGE_XML], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
