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

"""The learner's settings refuse bad values with reasons."""

from aeq_ros.core.config import LearnerConfig
import pytest


def test_config_refuses_bad_values_with_reasons():
    assert LearnerConfig().problems() == []
    problems = LearnerConfig(step1=0.5, gamma=1.5, algorithm='dqn', episodes=0).problems()
    assert any('step1 must be below 0.5' in p for p in problems)
    assert any('gamma must be at most 1.0' in p for p in problems)
    assert any('algorithm must be one of' in p for p in problems)
    assert any('episodes must be at least 1' in p for p in problems)
    assert LearnerConfig(step1=0.3).problems() == [
        "step1 + step2 + step3 must be 1 (the paper's rule), got 0.3 + 0.2 + 0.4 = 0.9"]


@pytest.mark.parametrize('gamma', [0.0, 1.0])
def test_the_sweeping_learner_refuses_a_gamma_it_cannot_plan_with(gamma):
    sweeping = LearnerConfig(algorithm='prioritized_sweeping', gamma=gamma)
    assert any('prioritized_sweeping needs gamma above 0 and below 1' in problem
               for problem in sweeping.problems()), sweeping.problems()
    with pytest.raises(ValueError, match='gamma above 0 and below 1'):
        sweeping.validated()
    assert LearnerConfig(algorithm='aeq', gamma=gamma).problems() == []
    assert LearnerConfig(algorithm='prioritized_sweeping', gamma=0.99).problems() == []
