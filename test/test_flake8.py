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

"""flake8 with the configuration of ament_flake8 (the ament_python package template's test)."""

import multiprocessing
import os

from ament_flake8.main import main_with_errors
import flake8.checker
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# colcon's build, install and log spaces (and a nested clone) hold copies of the sources or code
# that is not ours; ament_flake8 already skips folders starting with '.' or '_' (.venv, .git).
EXCLUDES = [os.path.join(ROOT, name) for name in ('build', 'install', 'log', 'fresh-clone')]


@pytest.mark.flake8
@pytest.mark.linter
def in_fresh_processes(jobs, argv):
    """
    Return flake8's pool of workers started by a fresh server, not forked from this process.

    After the node and system tests this process runs DDS threads, and a child forked from it
    can crash in any of them (a segfault in a worker, seen once).
    """
    return multiprocessing.get_context('forkserver').Pool(jobs, flake8.checker._mp_init,
                                                          initargs=(argv,))


def test_flake8(monkeypatch):
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(flake8.checker, '_try_initialize_processpool', in_fresh_processes)
    rc, errors = main_with_errors(argv=['.', '--exclude', *EXCLUDES])
    assert rc == 0, \
        'Found %d code style errors / warnings:\n' % len(errors) + \
        '\n'.join(errors)


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8_configuration(monkeypatch, tmp_path):
    """Lines up to 99 columns and single quotes, with every plugin the configuration expects."""
    probe = [
        '"""Probe."""',
        '',
        'import sys',
        'import os',
        '',
        "NARROW = '%s'" % ('n' * (99 - len("NARROW = ''"))),
        "WIDE = '%s'" % ('w' * (100 - len("WIDE = ''"))),
        'NAME = "double"',
        'TUPLE = tuple([sys.argv])',
        'list = [os.sep]',
        '',
        '',
        'def f():',
        '    """returns."""',
    ]
    assert (len(probe[5]), len(probe[6])) == (99, 100)
    (tmp_path / 'probe.py').write_text('\n'.join(probe) + '\n')
    monkeypatch.chdir(tmp_path)
    rc, errors = main_with_errors(argv=['probe.py'])
    found = {(int(error.split(':')[1]), error.split()[1]) for error in errors}
    expected = {
        (4, 'I100'),  # flake8-import-order, google style
        (7, 'E501'),  # max-line-length = 99
        (8, 'Q000'),  # flake8-quotes, single quotes
        (9, 'C409'),  # flake8-comprehensions
        (10, 'A001'),  # flake8-builtins
        (14, 'D401'),  # flake8-docstrings (pep257)
    }
    assert rc == 1
    assert expected <= found, 'ament_flake8 misses %s; it reports:\n%s' % (
        sorted(expected - found), '\n'.join(errors))
    assert (6, 'E501') not in found
