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

"""Parameters files: node keys, wildcards and namespaces as rcl reads them; bad files named."""

from aeq_ros.core.params_file import (key_matches, node_parameters, node_parameters_of,
                                      ParamsFileError, read_params_file, under_namespace)
import pytest

LAYERED = ('/**:\n  ros__parameters:\n    seed: 1\n    episodes: 10\n'
           'learner:\n  ros__parameters:\n    episodes: 20\n'
           '/r1/learner:\n  ros__parameters:\n    gamma: 0.5\n'
           'monitor:\n  ros__parameters:\n    window: 3\n')


@pytest.mark.parametrize('key, matches', [
    ('learner', True), ('/r1/learner', True), ('/**', True), ('*', True), ('/**/learner', True),
    ('monitor', False), ('/r1/monitor', False), ('learner_x', False)])
def test_which_keys_give_the_learner_its_parameters(key, matches):
    assert key_matches(key, 'learner') is matches


def test_every_matching_key_counts_and_later_ones_win(tmp_path):
    path = tmp_path / 'params.yaml'
    path.write_text(LAYERED)
    assert node_parameters(read_params_file(str(path)), 'learner') == {
        'seed': 1, 'episodes': 20, 'gamma': 0.5}
    assert node_parameters_of(str(path), 'monitor') == {'seed': 1, 'episodes': 10, 'window': 3}
    assert node_parameters_of(None, 'learner') == {}


def test_a_file_for_other_nodes_only_is_refused_when_the_node_needs_it(tmp_path):
    path = tmp_path / 'monitor.yaml'
    path.write_text('monitor:\n  ros__parameters:\n    window: 3\n')
    assert node_parameters(read_params_file(str(path)), 'learner') == {}
    with pytest.raises(ParamsFileError, match="gives the node 'learner' no parameters"):
        node_parameters_of(str(path), 'learner')


@pytest.mark.parametrize('text, words', [
    ('- a list\n', 'top level is not a mapping'),
    ('learner: [unclosed\n', 'cannot be read as a parameters file: it is not valid YAML$'),
])
def test_unreadable_files_are_named(tmp_path, text, words):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ParamsFileError, match=words) as raised:
        read_params_file(str(path))
    assert str(path) in str(raised.value)
    # Missing, a folder, not UTF-8: one reason, which says nothing of what is (or is not) there.
    (tmp_path / 'latin.yaml').write_bytes(b'learner: \xe9\n')
    reasons = set()
    for name in ('absent.yaml', '', 'latin.yaml'):
        with pytest.raises(ParamsFileError) as raised:
            read_params_file(str(tmp_path / name))
        reasons.add(str(raised.value).replace(str(tmp_path / name), 'PATH'))
    assert reasons == {'PATH cannot be read as a parameters file: there is no readable regular '
                       'file there (UTF-8 text)'}


def test_relative_keys_move_under_the_namespace_and_the_rest_stay():
    document = {'learner': 1, '/**': 2, '/other/monitor': 3, '*': 4}
    assert under_namespace(document, '/r1') == {'/r1/learner': 1, '/**': 2,
                                                '/other/monitor': 3, '*': 4}
