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

"""pydocstyle with ament's convention (the ament_python package template's test)."""

import os

from ament_pep257.main import main
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# colcon's build, install and log spaces (and a nested clone) hold copies of the sources or code
# that is not ours; ament_pep257 already skips folders starting with '.' or '_' (.venv, .git).
EXCLUDES = [os.path.join(ROOT, name) for name in ('build', 'install', 'log', 'fresh-clone')]


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    rc = main(argv=['.', 'test', '--exclude', *EXCLUDES])
    assert rc == 0, 'Found code style errors / warnings:\n' + capsys.readouterr().err
