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

"""The report's rules on made-up rows: verdicts, the aim, the tuning pick, the map pick."""

from aeq_ros.report.stats import mann_whitney
from aeq_ros.report.verdicts import (aim_met, claim_verdict, compare, largest_good,
                                     planning_effect, rank_for_map, Row, timing_noise,
                                     tuning_pick, tuning_scores, warm_effect)
import pytest

BUDGET = 300


def made_run(episode=None, path_length=22, env_steps=1000, convergence_steps=None,
             run_time_s=0.001, convergence_time_s=None, seed=0):
    """Make a run in run_once's format with only what the rules read."""
    if episode is not None and convergence_time_s is None:
        convergence_time_s = run_time_s / 2
    return {'seed': seed, 'converged': episode is not None, 'convergence_episode': episode,
            'path_length': path_length, 'turns': None if path_length is None else 4,
            'env_steps': env_steps, 'convergence_env_steps': convergence_steps,
            'run_time_s': run_time_s, 'convergence_time_s': convergence_time_s}


def made_row(episodes, optimal=None, optimum=22, name='x'):
    """Make a row of runs converged at ``episodes`` (None: never); ``optimal`` of them optimal."""
    optimal = len(episodes) if optimal is None else optimal
    runs = [made_run(episode, optimum if index < optimal else optimum + 2, seed=index)
            for index, episode in enumerate(episodes)]
    return Row(name, runs, optimum, BUDGET)


def test_row_counts_and_censored_medians():
    row = Row('x', [made_run(10), made_run(None), made_run(30, path_length=24),
                    made_run(21, path_length=None)], 22, BUDGET)
    assert (row.n, row.optimal, len(row.converged)) == (4, 2, 3)
    assert row.episodes_censored() == [10, 300, 30, 21]
    assert row.median_episodes() == 21  # of 10, 21, 30
    assert row.median_censored() == 25.5  # of 10, 21, 30, 300: as it is, not rounded


def test_work_and_seconds_count_a_run_that_did_not_converge_whole():
    row = Row('x', [made_run(5, env_steps=900, convergence_steps=100, run_time_s=0.9,
                             convergence_time_s=0.1),
                    made_run(None, env_steps=700, run_time_s=0.7)], 22, BUDGET)
    assert row.work(True) == [100, 700] and row.work(False) == [900, 700]
    assert row.seconds(True) == [0.1, 0.7] and row.seconds(False) == [0.9, 0.7]


def test_claim_verdict_by_significance_and_direction():
    separated = mann_whitney([1, 2, 3, 4, 5], [6, 7, 8, 9, 10])  # p = 2 / 252
    assert separated.p < 0.05
    assert claim_verdict(separated, 3, 8) == 'holds'
    assert claim_verdict(separated, 8, 3).startswith('does not hold')
    assert claim_verdict(separated, 3, 8, fewer_is_better=False).startswith('does not hold')
    mixed = mann_whitney([1, 5, 9], [2, 6, 8])
    assert claim_verdict(mixed, 5, 6).startswith('not shown')


def test_compare_gives_the_medians_as_they_are():
    verdict, test, ours, theirs = compare([10, 11, 12, 13, 14, 15], [20, 21, 22, 23, 24, 25])
    assert verdict == 'holds' and (ours, theirs) == (12.5, 22.5) and test.p < 0.05


def test_timing_noise_is_the_spread_of_seconds_per_step():
    # Every run exactly 1 microsecond a step: no noise at all.
    steady = Row('x', [made_run(None, env_steps=steps, run_time_s=steps * 1e-6)
                       for steps in (100, 200, 400, 800)], 22, BUDGET)
    assert timing_noise([steady], False) == pytest.approx(0.0)
    # Seconds per step 1, 2, 3, 4 (in microseconds): quartiles 1.75 and 3.25, median 2.5.
    noisy = Row('x', [made_run(None, env_steps=1000, run_time_s=k * 1e-3) for k in (1, 2, 3, 4)],
                22, BUDGET)
    assert timing_noise([noisy], False) == pytest.approx(1.5 / 2.5)
    assert timing_noise([Row('x', [made_run(None)], 22, BUDGET)], False) is None


def test_aim_needs_every_run_optimal_and_a_third_of_aeq():
    aeq = made_row([90, 90, 90])
    assert aim_met(made_row([30, 30, 30]), aeq)  # exactly a third
    assert not aim_met(made_row([31, 31, 31]), aeq)
    assert not aim_met(made_row([1, 1, 1], optimal=2), aeq)
    # AEQ's non-converged runs count as the budget: median 300, a third is 100.
    assert aim_met(made_row([100, 100, 100]), made_row([None, None, 5]))


def tune_result(setting, scene, optimal, episodes):
    return {'setting': setting, 'scene': scene, 'optimal': optimal, 'runs': len(episodes),
            'episodes': episodes}


def test_tuning_rule_on_made_up_settings():
    scenes = ('scene1', 'scene2')
    results = []
    for setting, optimal, episodes in [
            ((0, 0.5, 1), (10, 10), [1, 1]),          # best scores, but no planning: never picked
            ((2, 0.75, 1), (10, 9), [5, 5]),          # worse scene 9 optimal
            ((1, 1.0, 2), (10, 10), [8, None]),       # a non-converged run counts as 300
            ((5, 0.5, 1), (10, 10), [6, 6]),
            ((1, 0.5, 2), (10, 10), [6, 6])]:         # ties (5, 0.5, 1): fewer planning wins
        for scene, count in zip(scenes, optimal):
            results.append(tune_result(setting, scene, count, episodes))
    scored = tuning_scores(results[::-1], scenes, BUDGET)
    assert [item['setting'] for item in scored] == [
        (0, 0.5, 1), (1, 0.5, 2), (5, 0.5, 1), (1, 1.0, 2), (2, 0.75, 1)]
    assert scored[3]['medians'] == [154.0, 154.0] and scored[3]['worst_optimal'] == 10
    assert tuning_pick(scored) == (1, 0.5, 2)
    # The order does not depend on the order the results came in.
    assert [item['setting'] for item in tuning_scores(results, scenes, BUDGET)] == \
        [item['setting'] for item in scored]
    assert tuning_pick(tuning_scores(results[:2], scenes, BUDGET)) is None


def test_map_pick_most_optimal_then_fewest_episodes_then_listing():
    rows = {'a': made_row([50, 50], optimal=1), 'b': made_row([80, 80]),
            'c': made_row([40, 40]), 'd': made_row([40, 40])}
    assert rank_for_map(rows, ('a', 'b', 'c', 'd')) == ['c', 'd', 'b', 'a']
    assert rank_for_map(rows, ('d', 'c', 'b', 'a')) == ['d', 'c', 'b', 'a']


def test_largest_good_map_at_ninety_percent():
    good, bad = made_row([5] * 10, optimal=9), made_row([5] * 10, optimal=8)
    assert largest_good([('12', good), ('25', good), ('50', bad), ('100', good)]) == \
        ('25', ('50', bad))
    assert largest_good([('12', bad)]) == (None, ('12', bad))
    assert largest_good([('12', good), ('25', good)]) == ('25', None)


def test_planning_and_warm_start_effects():
    fast = made_row([5, 6, 7, 8, 9, 10])
    slow = made_row([50, 60, 70, 80, 90, 100])
    assert planning_effect(fast, slow)[0] == 'speeds it up'
    assert planning_effect(slow, fast)[0] == 'slows it down'
    assert planning_effect(fast, made_row([5, 7, 6, 9, 8, 11]))[0] == 'adds little'
    assert planning_effect(made_row([5, 6, 7, 8, 9, 10], optimal=3), slow)[0] == \
        'costs optimal runs'
    assert warm_effect(fast, slow)[0] == 'faster than cold'
    assert warm_effect(slow, fast)[0] == 'slower than cold'
    assert warm_effect(fast, fast)[0].startswith('about as fast as cold')
