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

"""Documents that are generated from the code must match what the code generates today."""

import os
import re
import runpy
import sys

from conftest import REPO


def test_parameter_page_is_current(monkeypatch):
    monkeypatch.setattr(sys, 'argv', ['parameter_tables.py', '--check'])
    runpy.run_path(os.path.join(REPO, 'scripts', 'parameter_tables.py'), run_name='__main__')


def test_shipped_parameter_files_hold_only_declared_parameters():
    import yaml

    from aeq_ros.core.config import (GridmapConfig, LearnerConfig, LearnerNodeConfig,
                                     MonitorConfig, settings)
    declared = {
        'learner': {name for cls in (LearnerConfig, LearnerNodeConfig)
                    for name, _, _ in settings(cls)},
        'gridmap': {name for name, _, _ in settings(GridmapConfig)},
        'monitor': {name for name, _, _ in settings(MonitorConfig)},
    }
    for node, names in declared.items():
        with open(os.path.join(REPO, 'msg_configs', f'{node}.yaml')) as params_file:
            document = yaml.safe_load(params_file)
        assert list(document) == [node]
        assert set(document[node]['ros__parameters']) <= names, node


# A test file as the docs and the code's words name it: test/..., lower case (test_NAME.py is a
# placeholder, not a file).
TEST_PATH = re.compile(r'\btest/(?:[a-z_]+/)*test_[a-z0-9_]+\.py')


def documents():
    """Yield the README, every doc and every source file of the package, as repository paths."""
    yield 'README.md'
    for top in ('docs', 'aeq_ros', 'scripts'):
        for folder, _, names in os.walk(os.path.join(REPO, top)):
            for name in names:
                if name.endswith(('.md', '.py')):
                    yield os.path.relpath(os.path.join(folder, name), REPO)


def test_every_test_file_a_doc_names_exists():
    missing = []
    for document in documents():
        with open(os.path.join(REPO, document), encoding='utf-8') as text:
            for number, line in enumerate(text, 1):
                missing += [f'{document}:{number} names {path}'
                            for path in TEST_PATH.findall(line)
                            if not os.path.isfile(os.path.join(REPO, path))]
    assert missing == []
