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

"""The report command with worker processes: the order the workers finish in changes nothing."""

import json
import re

from aeq_ros import report

# Measured times in the text: "1.234 ms", "[0.5, 0.7]" intervals, "12.3 s", ratios to AEQ.
TIME_FIGURE = re.compile(r'-?\d+\.\d+')


def without_times(document):
    """Drop the measured times from a results.json document."""
    for doc in document['documents']:
        for run in doc['runs']:
            run.pop('run_time_s')
            run.pop('setup_s', None)
            run.pop('convergence_time_s')
    return document


def test_two_reports_differ_only_in_time_figures(tmp_path):
    # Two workers, so that blocks finish in either order.
    outs = [tmp_path / 'first', tmp_path / 'second']
    for out in outs:
        assert report.main(['--seeds', '2', '--out', str(out), '--no-scaling', '--no-tuning',
                            '--no-real-maps', '--no-benchmark', '--jobs', '2']) == 0
    documents = []
    for out in outs:
        with open(out / 'results.json', encoding='utf-8') as source:
            documents.append(without_times(json.load(source)))
    assert documents[0] == documents[1]
    tables = [(out / 'table.md').read_text().splitlines() for out in outs]
    assert len(tables[0]) == len(tables[1])
    for first, second in zip(*tables):
        assert TIME_FIGURE.sub('T', first) == TIME_FIGURE.sub('T', second)
    # Lines with no time in them are the same to the character: verdicts and counts.
    verdicts = [line for line in tables[0] if line.startswith(('1. **', '2. **', '4. **'))]
    assert len(verdicts) == 3 and all(line in tables[1] for line in verdicts)
