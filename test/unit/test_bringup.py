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

"""bringup's checks before any node starts: the map source and the --params-file."""

import os

from aeq_ros.bringup import BringupError, check_map_source, main, parse_args
from conftest import TEST_DATA
import pytest

WARD = os.path.join(TEST_DATA, 'ward.yaml')


def test_a_map_file_needs_start_and_goal_from_the_params_file(tmp_path):
    with pytest.raises(BringupError, match='a map file has no start and goal'):
        check_map_source(parse_args(['--map-yaml', WARD]))
    params = tmp_path / 'params.yaml'
    params.write_text('/**:\n  ros__parameters:\n    start: [0.1, 0.1]\n    goal: [0.3, 0.3]\n'
                      '    algorithm: go_explore\n')
    check_map_source(parse_args(['--map-yaml', WARD, '--params-file', str(params)]))


def test_an_unreadable_params_file_is_named_not_taken_for_an_empty_one(tmp_path):
    params = tmp_path / 'broken.yaml'
    params.write_text('gridmap: [unclosed\n')
    with pytest.raises(BringupError, match=f'{params} cannot be read as a parameters file'):
        check_map_source(parse_args(['--map-yaml', WARD, '--params-file', str(params)]))


def test_an_unknown_scene_is_refused_before_any_node_starts():
    with pytest.raises(BringupError, match='no built-in scene of that name'):
        check_map_source(parse_args(['--scene', 'scene9']))


def test_a_record_name_that_is_not_utf8_is_refused_before_any_node_starts(tmp_path, capsys):
    name = os.fsdecode(os.path.join(os.fsencode(tmp_path), b'bag\xff'))
    assert main(['--record', name]) == 2
    assert '--record: the name is not UTF-8 text' in capsys.readouterr().err
    assert os.listdir(tmp_path) == []
