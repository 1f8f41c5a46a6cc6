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

"""Map sources by name: scenes, generator specs and map files told apart and loaded."""

import os

from aeq_ros.core.config import GridmapConfig
from aeq_ros.core.maps.grid import SceneError
from aeq_ros.core.maps.map_source import (changed_map_problems, GENERATED, load_source, MAP_FILE,
                                          named_file, run_time_map_problem, SCENE,
                                          SOURCE_ERRORS, source_kind)
from aeq_ros.core.maps.mapfile import MapFileError
from aeq_ros.core.maps.scenes import load_scene
from conftest import TEST_DATA
import numpy as np
import pytest

WARD = os.path.join(TEST_DATA, 'ward.yaml')


@pytest.mark.parametrize('name, kind', [
    ('scene1', SCENE), ('msg_configs/scenes/scene2.txt', SCENE), ('random:20x20:0.2:1', GENERATED),
    ('maze:11x11:3', GENERATED), ('office:420x300:1', GENERATED), ('aisles:300x200:2', GENERATED),
    ('maps/depot.yaml', MAP_FILE), ('MAP.YML', MAP_FILE)])
def test_the_name_says_the_kind(name, kind):
    assert source_kind(name) == kind


def test_each_kind_loads_what_it_is():
    scene = load_source('scene1')
    assert scene.kind == SCENE and scene.data is None
    assert np.array_equal(scene.grid.blocked, load_scene('scene1').blocked)
    maze = load_source('maze:11x11:3')
    assert maze.kind == GENERATED and maze.grid.blocked.shape == (11, 11)
    ward = load_source(WARD)
    assert ward.kind == MAP_FILE and ward.grid is None and ward.data.resolution > 0


def test_a_map_yaml_setting_is_a_map_file_whatever_its_name(tmp_path):
    renamed = tmp_path / 'ward.map'
    renamed.write_text(open(WARD, encoding='utf-8').read().replace(
        'image: ', f'image: {TEST_DATA}/'))
    assert load_source(str(renamed), kind=MAP_FILE).data.values.shape == \
        load_source(WARD).data.values.shape
    with pytest.raises(SceneError):  # by its name a scene file, which it is not
        load_source(str(renamed))


@pytest.mark.parametrize('name, error', [
    ('scene9', SceneError), ('maze:11x11', SceneError), ('absent.yaml', MapFileError)])
def test_a_bad_name_raises_one_of_the_source_errors(name, error):
    with pytest.raises(error) as raised:
        load_source(name)
    assert isinstance(raised.value, SOURCE_ERRORS) and name in str(raised.value)


def test_only_a_file_named_at_run_time_outside_the_folder_is_refused(tmp_path):
    folder = str(tmp_path)
    assert named_file('scene1') is None and named_file('maze:11x11:3') is None  # no file named
    assert named_file('msg_configs/scenes/scene2.txt') == 'msg_configs/scenes/scene2.txt'
    assert named_file('scene1', MAP_FILE) == 'scene1'  # map_yaml always names a file
    for name, kind in (('scene1', None), ('random:20x20:0.2:1', None),
                       (str(tmp_path / 'a.yaml'), MAP_FILE)):
        assert run_time_map_problem(name, kind, folder, 'scene') is None
    assert 'outside' in run_time_map_problem(WARD, MAP_FILE, folder, 'map_yaml')
    # A change is checked, what the node was started with is not.
    old, new = GridmapConfig(map_yaml=WARD), GridmapConfig(map_yaml=WARD, scene=WARD)
    assert changed_map_problems(old, old, folder) == []
    problems = changed_map_problems(old, new, folder)
    assert len(problems) == 1 and problems[0].startswith(f'scene {WARD!r} is outside')
