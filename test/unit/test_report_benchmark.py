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


"""The report's benchmark section: a sweep of generated maps in the Moving AI format."""

import json
import os

from aeq_ros.report import benchmark


def test_the_section_sweeps_generated_maps_and_draws_them(tmp_path):
    records = benchmark.run(str(tmp_path), specs=('random:16x16:0.2:1', 'maze:15x15:1'),
                            scenarios=3, seeds=range(1))
    assert len(records) == 2 * 3 * len(benchmark.ALGORITHMS)
    with open(tmp_path / benchmark.RESULTS, encoding='utf-8') as stream:
        assert sorted(json.loads(line)['key'] for line in stream) == \
            sorted(record['key'] for record in records)
    # go_explore plans on the benchmark's own moves: optimal on every scenario.
    assert all(record['optimal'] for record in records if record['algorithm'] == 'go_explore')
    name = benchmark.figure(records, str(tmp_path))
    assert os.path.getsize(tmp_path / name) > 0
    lines = benchmark.section_lines(records, name, 1.0)
    rows = [line for line in lines if line.startswith('| go_explore |')]
    assert rows and all('| 0.00 % |' in row for row in rows)
    assert f'![Suboptimality and time per bucket]({name})' in lines
