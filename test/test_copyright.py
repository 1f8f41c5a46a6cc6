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
Copyright and license headers (ament_copyright, or the same check without it).

ament_copyright is not on PyPI, so in the venv the test checks by itself that every source file
starts, after an optional shebang (and coding) line, with the Apache-2.0 header of
scripts/license_header.txt. With a ROS 2 install that has ament_copyright, ament_copyright checks
the same files.
"""

import os
import re
import subprocess

import pytest

try:
    from ament_copyright.main import main as ament_copyright_main
except ImportError:  # not on PyPI: only a ROS 2 install has it
    ament_copyright_main = None

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HEADER_FILE = os.path.join(ROOT, 'scripts', 'license_header.txt')
SOURCE_PATHS = ('aeq_ros', 'test', 'scripts', 'setup.py')
YEARS = r'\d{4}(?:-\d{4})?(?:, \d{4}(?:-\d{4})?)*'


def source_files():
    """Return the .py files under SOURCE_PATHS that git tracks or would track (not ignored)."""
    try:
        listed = subprocess.run(
            ['git', 'ls-files', '-z', '--cached', '--others', '--exclude-standard', '--',
             *SOURCE_PATHS],
            cwd=ROOT, capture_output=True, check=True, text=True).stdout.split('\0')
    except (OSError, subprocess.CalledProcessError):  # no git, or not a checkout: walk the tree
        listed = ['setup.py']
        for top in SOURCE_PATHS[:-1]:
            for dirpath, dirnames, filenames in os.walk(os.path.join(ROOT, top)):
                dirnames[:] = [d for d in dirnames if d[0] not in '._']
                listed += [
                    os.path.relpath(os.path.join(dirpath, name), ROOT) for name in filenames]
    return sorted({
        path for path in listed
        if path.endswith('.py') and os.path.isfile(os.path.join(ROOT, path))})


def header_regex():
    """Return a regex for a file that starts with the license header, in any copyright years."""
    with open(HEADER_FILE, encoding='utf-8') as f:
        header = f.read()
    assert 'Licensed under the Apache License, Version 2.0' in header, HEADER_FILE
    first_line, rest = header.split('\n', 1)
    first_line = re.sub(YEARS, '\0', first_line, count=1)
    return re.compile(
        r'\A(?:#![^\n]*\n)?(?:#[^\n]*coding[:=][^\n]*\n)?\n*' +
        re.escape(first_line).replace('\0', YEARS) + r'\n' + re.escape(rest))


def has_header(path, regex):
    """Tell whether a file is empty (as ament_copyright allows) or starts with the header."""
    with open(os.path.join(ROOT, path), encoding='utf-8') as f:
        content = f.read()
    return not content or regex.match(content) is not None


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    files = source_files()
    assert 'setup.py' in files
    if ament_copyright_main is not None:
        rc = ament_copyright_main(argv=files)
        assert rc == 0, 'Found errors:\n' + capsys.readouterr().err
        return
    regex = header_regex()
    offenders = [path for path in files if not has_header(path, regex)]
    assert not offenders, (
        '%d of %d files do not start (after an optional shebang line) with the license header '
        'of scripts/license_header.txt:\n' % (len(offenders), len(files)) +
        '\n'.join(offenders))
