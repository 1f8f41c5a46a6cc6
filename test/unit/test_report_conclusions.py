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

"""The report's conclusions on made-up rows: each verdict follows the numbers."""

from aeq_ros.report import conclusions
from aeq_ros.report.variants import scaling_specs, SCALING_VARIANTS
from test_report_verdicts import made_row


def scenes_of(**by_name):
    """Rows for both scenes from ``name=(episodes, optimal)``."""
    return {scene: {name: made_row(episodes, optimal) for name, (episodes, optimal)
                    in by_name.items()} for scene in ('scene1', 'scene2')}


def test_shortest_claim_follows_the_optimal_counts():
    every = scenes_of(aeq=([100] * 4, 4), sarsa=([100] * 4, 3))
    assert 'holds here' in conclusions.shortest_claim(every)
    assert 'SARSA ends on the optimum in 3/4' in conclusions.shortest_claim(every)
    part = scenes_of(aeq=([100] * 4, 1), sarsa=([100] * 4, 3))
    assert 'holds only in part' in conclusions.shortest_claim(part)
    none = scenes_of(aeq=([100] * 4, 0), sarsa=([100] * 4, 3))
    assert 'does not hold' in conclusions.shortest_claim(none)


def test_aim_sentence_is_computed():
    fast, slow = [5, 6, 7, 8, 9, 10], [50, 60, 70, 80, 90, 100]
    rows = scenes_of(aeq=(slow, 6), dyna_fast=(fast, 6), aeq_optimistic=(fast, 6),
                     dyna_aeq=(slow, 6))
    text = conclusions.aim_sentence(rows)
    assert text.startswith('**The aim is met**')
    assert 'planning adds little' in text and 'the three-stage schedule' in text
    rows = scenes_of(aeq=([300] * 6, 6), dyna_fast=(fast, 6), aeq_optimistic=(slow, 6),
                     dyna_aeq=(slow, 6))
    text = conclusions.aim_sentence(rows)
    assert 'planning speeds it up' in text and 'beyond the optimistic start' in text
    assert 'planning shortens the run even under the three stages' in text
    rows = scenes_of(aeq=(slow, 6), dyna_fast=(fast, 5), aeq_optimistic=(fast, 6),
                     dyna_aeq=(slow, 6))
    assert conclusions.aim_sentence(rows).startswith('**The aim is not met**')


def test_stops_converging_lines_name_the_sizes():
    specs = scaling_specs()
    rows = {spec: {name: made_row([5] * 10, optimal=10 if '100x100' not in spec else 3)
                   for name in SCALING_VARIANTS} for spec in specs}
    lines = conclusions.stops_converging_lines(rows)
    assert len(lines) == len(SCALING_VARIANTS)
    assert 'random maps: up to 50x50, stops at 100x100 (3/10 optimal)' in lines[0]
    assert 'maze maps: up to 50x50, stops at 100x100 (3/10 optimal)' in lines[0]
    good = {spec: {name: made_row([5] * 10) for name in SCALING_VARIANTS} for spec in specs}
    assert 'up to the largest (100x100)' in conclusions.stops_converging_lines(good)[0]
