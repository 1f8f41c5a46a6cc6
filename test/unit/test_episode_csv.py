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

"""The monitor's CSV file of episodes (core/storage/episode_csv.py)."""

import subprocess

from aeq_ros.core.storage.episode_csv import csv_word, EpisodeCsv
import pytest

COLUMNS = ('run_id', 'episode', 'success')


def test_a_new_file_starts_with_the_header_and_rows_are_flushed(tmp_path):
    path = tmp_path / 'episodes.csv'
    written = EpisodeCsv(str(path), COLUMNS)
    written.write(['r1', '0', 'true'])
    assert path.read_bytes() == b'run_id,episode,success\r\nr1,0,true\r\n'  # before close
    written.close()


def test_a_file_of_this_monitor_is_appended_to(tmp_path):
    path = tmp_path / 'episodes.csv'
    EpisodeCsv(str(path), COLUMNS).close()
    again = EpisodeCsv(str(path), COLUMNS)
    again.write(['r2', '1', 'false'])
    again.close()
    assert path.read_text().splitlines() == ['run_id,episode,success', 'r2,1,false']


def test_another_file_is_refused_and_left_as_it_is(tmp_path):
    path = tmp_path / 'notes.csv'
    path.write_text('my own notes\n')
    with pytest.raises(OSError, match='not a CSV file of this monitor'):
        EpisodeCsv(str(path), COLUMNS)
    assert path.read_text() == 'my own notes\n'


def test_a_field_cannot_end_a_line_or_hide_one():
    assert csv_word('a\n$(reboot)\u2028\\') == 'a\\x0a\\x24\\x28reboot\\x29\\u2028\\x5c'
    assert (csv_word(True), csv_word(None), csv_word(3)) == ('true', '', '3')


def test_no_field_runs_in_a_shell_or_a_spreadsheet(tmp_path):
    hostile = ['$(touch pwned)', '`touch pwned`', 'x;touch pwned', 'a|b&c>out<in',
               'PATH=/tmp', "'quoted' \"twice\"", '=HYPERLINK("http://x")', '+1+cmd|x',
               '-2+3', '@SUM(A1)', '\U0001f600']
    words = [csv_word(text) for text in hostile]
    for word in words:
        assert not set(word) & set('$`;|&<>=()\'"') and word[:1] not in '=+-@'
    assert words[0] == '\\x24\\x28touch pwned\\x29' and words[-1] == '\\U0001f600'
    # Numbers, names and run ids stay as they are.
    kept = ['-0.5', '+3', '1e-05', 'suite-run_3', 'Straße 2:a/b', 'x@y.org']
    assert [csv_word(text) for text in kept] == kept
    # Sourced by a shell, the file runs nothing of a field.
    path = tmp_path / 'episodes.csv'
    csv_file = EpisodeCsv(str(path), ('run_id', 'episode'))
    for word in words:
        csv_file.write([word, '1'])
    csv_file.close()
    done = subprocess.run(['sh', str(path)], cwd=tmp_path, capture_output=True, timeout=60)
    assert sorted(item.name for item in tmp_path.iterdir()) == ['episodes.csv'], done.stderr
