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

"""Scene files: malformed ones named with their line, endpoints checked, text round trips."""

from aeq_ros.core.maps.grid import Grid, SceneError
from aeq_ros.core.maps.scenes import check_endpoints, load_scene, parse_scene, scene_text
from conftest import examples
from hypothesis import given, settings, strategies
import numpy as np
import pytest


@pytest.mark.parametrize('text, line, words', [
    ('', None, 'empty'),
    ('S..\n..\n..G\n', None, 'ragged'),
    ('...\n..G\n', None, 'no start'),
    ('S..\n...\n', None, 'no goal'),
    ('S.S\n..G\n', None, 'more than one start'),
    ('S.G\n..G\n', None, 'more than one goal'),
    ('S.x\n..G\n', None, 'this holds other characters'),
    ('S#.\n#.G\n', 2, 'NO_VALID_PATH'),
])
def test_malformed_scenes_name_the_problem_and_line(text, line, words):
    with pytest.raises(SceneError) as raised:
        parse_scene(text, 'bad.txt')
    assert words in str(raised.value)
    assert raised.value.line == line
    if line is not None:
        assert str(raised.value).startswith(f'bad.txt:{line}:')


def test_a_refusal_of_a_named_file_reveals_nothing_of_it(tmp_path):
    secret = tmp_path / 'secret'
    secret.write_text('DB_PASSWORD=' + 'x' * 63 + '\n')
    (tmp_path / 'folder').mkdir()
    reasons = {}
    for name in ('secret', 'absent', 'folder'):
        with pytest.raises(SceneError) as raised:
            load_scene(str(tmp_path / name))
        reasons[name] = str(raised.value).replace(str(tmp_path / name), 'PATH')
    assert reasons['absent'] == reasons['folder']  # whether a file is there: not said
    for reason in reasons.values():
        assert 'cannot be read as a scene' in reason or 'only # . S G' in reason
        assert not any(word in reason for word in ("'D'", 'column', '75', 'length', ':1:'))


def test_endpoints_on_obstacles_are_refused():
    blocked = np.zeros((2, 2), dtype=bool)
    blocked[1, 1] = True
    with pytest.raises(SceneError, match='GOAL_OCCUPIED: the goal .* is on an obstacle'):
        check_endpoints(Grid(blocked, (0, 0), (1, 1)))
    with pytest.raises(SceneError, match='START_OUTSIDE_MAP: the start .* not on the 2 x 2 map'):
        check_endpoints(Grid(blocked, (5, 0), (0, 1)))


def test_scene_text_round_trips():
    grid = load_scene('scene2')
    again = parse_scene(scene_text(grid))
    assert np.array_equal(again.blocked, grid.blocked)
    assert (again.start, again.goal) == (grid.start, grid.goal)


def test_unknown_scene_name():
    with pytest.raises(SceneError, match='built-in: scene1, scene2'):
        load_scene('scene9')


@settings(max_examples=examples(700), deadline=None)
@given(strategies.text(alphabet='#.SGx \n\t\r', max_size=80))
def test_generated_scene_files_parse_or_are_refused_with_a_reason(text):
    try:
        grid = parse_scene(text, 'generated.txt')
    except SceneError as error:
        assert error.reason
        return
    assert grid.blocked[grid.start] == grid.blocked[grid.goal] == False  # noqa: E712
