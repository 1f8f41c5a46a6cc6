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

"""What a command writes for the user: only into what it made, never over the user's files."""

import os

from aeq_ros.core.files import (claim_folder, MARKER, NotOurs, outside_folder_problem,
                                owned_file_problem, seal_folder, start_up_folder,
                                write_owned_file)
import pytest

SIGNATURE = b'{"written_by": "test",'


def test_a_new_folder_is_made_and_marked_and_replaced_the_next_time(tmp_path):
    out = tmp_path / 'results'
    claim_folder(str(out), 'report')
    (out / 'old.png').write_bytes(b'picture')
    seal_folder(str(out), 'report')
    assert 'old.png' in (out / MARKER).read_text()
    claim_folder(str(out), 'report')  # the next run: what the last one wrote goes
    assert os.listdir(out) == [MARKER]
    (out / 'half.png').write_bytes(b'cut short')  # a run that ended before its seal
    claim_folder(str(out), 'report')
    assert os.listdir(out) == [MARKER]


def test_a_folder_the_command_did_not_make_is_refused_and_left_as_it_is(tmp_path):
    (tmp_path / 'README.md').write_text('my notes')
    with pytest.raises(NotOurs, match='did not make .*README.md.*nothing is written'):
        claim_folder(str(tmp_path), 'report')
    assert (tmp_path / 'README.md').read_text() == 'my notes'


def test_a_file_slipped_into_a_marked_folder_is_refused_and_kept(tmp_path):
    out = tmp_path / 'results'
    claim_folder(str(out), 'report')
    (out / 'results.json').write_text('{}')
    seal_folder(str(out), 'report')
    outside = tmp_path / 'outside.md'
    outside.write_text('mine')
    os.symlink(outside, out / 'table.md')
    os.unlink(out / 'results.json')
    os.symlink(outside, out / 'results.json')  # a listed name, now a link
    with pytest.raises(NotOurs, match='results.json, table.md, which report did not write'):
        claim_folder(str(out), 'report')
    assert outside.read_text() == 'mine' and os.path.islink(out / 'table.md')


def test_a_link_to_a_folder_is_refused(tmp_path):
    (tmp_path / 'real').mkdir()
    os.symlink(tmp_path / 'real', tmp_path / 'link')
    with pytest.raises(NotOurs, match='symbolic link'):
        claim_folder(str(tmp_path / 'link'), 'report')


def test_a_file_is_replaced_only_when_it_begins_with_the_signature(tmp_path):
    path = tmp_path / 'runs.json'
    write_owned_file(str(path), SIGNATURE.decode() + ' "a": 1}', SIGNATURE)
    write_owned_file(str(path), SIGNATURE.decode() + ' "a": 2}', SIGNATURE)
    assert path.read_text().endswith('2}')
    users = tmp_path / 'mine.json'
    users.write_text('{"my": "data"}')
    assert 'was not written by this command' in owned_file_problem(str(users), SIGNATURE)
    with pytest.raises(NotOurs):
        write_owned_file(str(users), SIGNATURE.decode() + '}', SIGNATURE)
    assert users.read_text() == '{"my": "data"}'
    assert sorted(os.listdir(tmp_path)) == ['mine.json', 'runs.json']  # no temporary left


def test_a_link_is_replaced_never_written_through(tmp_path):
    outside = tmp_path / 'outside.json'
    outside.write_text(SIGNATURE.decode() + '}')
    os.symlink(outside, tmp_path / 'runs.json')
    assert 'symbolic link' in owned_file_problem(str(tmp_path / 'runs.json'), SIGNATURE)


def test_the_start_up_folder_is_the_given_else_the_first_named_files_else_the_cwd(
        tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / 'maps').mkdir()
    os.symlink(tmp_path / 'maps', tmp_path / 'link')
    assert start_up_folder(str(tmp_path / 'link'), ['/elsewhere/a.yaml']) == str(tmp_path / 'maps')
    assert start_up_folder('', [None, 'maps/a.yaml', '/b.yaml']) == str(tmp_path / 'maps')
    assert start_up_folder('', [None, '']) == str(tmp_path)


def test_a_file_named_at_run_time_must_lie_in_the_folder_links_and_dots_resolved(tmp_path):
    folder = tmp_path / 'maps'
    folder.mkdir()
    (folder / 'sub').mkdir()
    os.symlink('/etc/passwd', folder / 'passwd.yaml')
    root = str(folder)
    for inside in ('a.yaml', 'sub/b.yaml', 'sub/../c.yaml'):
        assert outside_folder_problem(str(folder / inside), root, 'map_yaml') is None
    for outside in (str(folder / 'passwd.yaml'), str(folder / '../x.yaml'), '/etc/passwd',
                    str(tmp_path / 'maps2' / 'a.yaml')):
        problem = outside_folder_problem(outside, root, 'map_yaml')
        assert problem.startswith(f'map_yaml {outside!r} is outside {root!r}'), problem
