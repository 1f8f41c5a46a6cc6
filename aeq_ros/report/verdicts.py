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

"""
The report's rules: verdicts on the paper's claims, and which setting or algorithm to pick.

Every rule here reads numbers that repeat exactly from run to run (counts of optimal runs,
episodes and environment steps to convergence, all seeded), never a measured time: a verdict
must not flip with the load of the machine. Times are shown beside the verdicts with a measure
of their noise (:func:`timing_noise`).
"""

from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

from aeq_ros.report.stats import mann_whitney, median, quartiles, RankTest
from aeq_ros.report.variants import SCALING_VARIANTS

SIGNIFICANCE = 0.05
GOOD_SHARE = 0.9  # an algorithm still "converges" on a map while this share ends optimal


@dataclass
class Row:
    """One algorithm on one map: its runs (run_once's dictionaries) and what they are judged by."""

    variant: str
    runs: List[Dict[str, Any]]
    optimum: int
    budget: int
    extra: Dict[str, Any] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Return the number of runs."""
        return len(self.runs)

    @property
    def optimal(self) -> int:
        """Return the number of runs whose final greedy path is a shortest path."""
        return sum(1 for run in self.runs if run['path_length'] == self.optimum)

    @property
    def converged(self) -> List[Dict[str, Any]]:
        """Return the converged runs (READING 8)."""
        return [run for run in self.runs if run['converged']]

    def episodes_censored(self) -> List[float]:
        """Episodes to convergence, a run that never converged counting as the budget."""
        return [run['convergence_episode'] if run['converged'] else self.budget
                for run in self.runs]

    def median_episodes(self) -> Optional[float]:
        """Return the median episodes to convergence over the converged runs."""
        return median(run['convergence_episode'] for run in self.converged)

    def median_censored(self) -> float:
        """Return the median episodes to convergence, non-converged runs as the budget."""
        return median(self.episodes_censored())

    def work(self, until_convergence: bool) -> List[int]:
        """
        Environment steps of each run: to convergence, or for the whole run.

        A run that did not converge counts with its whole run (as its time does).
        """
        if not until_convergence:
            return [run['env_steps'] for run in self.runs]
        return [run['convergence_env_steps'] if run.get('convergence_env_steps') is not None
                else run['env_steps'] for run in self.runs]

    def seconds(self, until_convergence: bool) -> List[float]:
        """Measured seconds of each run, to convergence or whole (non-converged: whole)."""
        if not until_convergence:
            return [run['run_time_s'] for run in self.runs]
        return [run['convergence_time_s'] if run['convergence_time_s'] is not None
                else run['run_time_s'] for run in self.runs]


def claim_verdict(test: RankTest, ours: float, theirs: float,
                  fewer_is_better: bool = True) -> str:
    """Say whether 'ours is smaller' holds at the 5 % level, by a two-sided rank test."""
    better = ours < theirs if fewer_is_better else ours > theirs
    if test.p >= SIGNIFICANCE:
        return 'not shown (no significant difference)'
    return 'holds' if better else 'does not hold (the opposite is significant)'


def compare(ours: Sequence[float], theirs: Sequence[float]) -> Tuple[str, RankTest, float, float]:
    """Rank-test 'ours needs less' on two samples: (verdict, test, our median, their median)."""
    test = mann_whitney(ours, theirs)
    ours_median, theirs_median = median(ours), median(theirs)
    return claim_verdict(test, ours_median, theirs_median), test, ours_median, theirs_median


def timing_noise(rows: Sequence[Row], until_convergence: bool) -> Optional[float]:
    """
    Return how far measured time strays from the work done: the spread of seconds per step.

    If time followed the environment steps exactly, every run would take the same seconds per
    step; the interquartile range of that ratio over its median (over every run of the rows) is
    the share of a time difference that load, caches and per-episode overhead can explain.
    """
    ratios = []
    for row in rows:
        for seconds, steps in zip(row.seconds(until_convergence), row.work(until_convergence)):
            if steps > 0:
                ratios.append(seconds / steps)
    if len(ratios) < 4:
        return None
    low, high = quartiles(ratios)
    middle = median(ratios)
    return None if not middle else (high - low) / middle


def aim_met(candidate: Row, aeq: Row) -> bool:
    """Issue 4's aim: every run optimal, in at most a third of AEQ's median episodes."""
    return candidate.optimal == candidate.n and candidate.median_censored() <= \
        aeq.median_censored() / 3


def tuning_scores(results: List[Dict[str, Any]], scenes: Sequence[str],
                  budget: int) -> List[Dict[str, Any]]:
    """
    Rank the tuning settings by the tuning rule, best first.

    The rule: the most optimal runs on the worse scene, then the smaller worse-scene median of
    episodes to convergence (non-converged runs as the budget), then fewer planning steps, then
    the smaller q_init and stage length (so that equal scores keep one order).
    """
    by_setting: Dict[Tuple, Dict[str, Dict]] = {}
    for result in results:
        by_setting.setdefault(tuple(result['setting']), {})[result['scene']] = result
    scored = []
    for setting, per_scene in by_setting.items():
        medians = [median(budget if episodes is None else episodes
                          for episodes in per_scene[scene]['episodes']) for scene in scenes]
        scored.append({'setting': setting, 'per_scene': per_scene, 'medians': medians,
                       'worst_optimal': min(per_scene[scene]['optimal'] for scene in scenes),
                       'worst_median': max(medians)})
    scored.sort(key=lambda item: (-item['worst_optimal'], item['worst_median'],
                                  *item['setting']))
    return scored


def tuning_pick(scored: List[Dict[str, Any]]) -> Optional[Tuple]:
    """Return the best setting with planning (planning_steps at least 1), or None."""
    return next((item['setting'] for item in scored if item['setting'][0] >= 1), None)


def rank_for_map(rows: Dict[str, Row], names: Sequence[str] = SCALING_VARIANTS) -> List[str]:
    """Order algorithms on a map: most optimal runs, then fewest median episodes, then listing."""
    return sorted(names, key=lambda name: (-rows[name].optimal, rows[name].median_censored(),
                                           names.index(name)))


GoodAndBad = Tuple[Optional[str], Optional[Tuple[str, Row]]]


def largest_good(rows_by_map: Sequence[Tuple[str, Row]]) -> GoodAndBad:
    """
    Return (the last map of the run of maps where it stays optimal, the first map where not).

    ``rows_by_map`` lists (map, row) from small to large; "optimal" means at least 90 % of the
    seeds end on a shortest path. Either part is None when there is none.
    """
    good = None
    for spec, row in rows_by_map:
        if row.optimal < GOOD_SHARE * row.n:
            return good, (spec, row)
        good = spec
    return good, None


def planning_effect(with_planning: Row, without: Row) -> Tuple[str, RankTest]:
    """Say what planning adds, on episodes to convergence: 'speeds up', 'slows', 'adds little'."""
    test = mann_whitney(with_planning.episodes_censored(), without.episodes_censored())
    if test.p >= SIGNIFICANCE or with_planning.optimal < without.optimal:
        if with_planning.optimal < without.optimal:
            return 'costs optimal runs', test
        return 'adds little', test
    if with_planning.median_censored() < without.median_censored():
        return 'speeds it up', test
    return 'slows it down', test


def warm_effect(warm: Row, cold: Row) -> Tuple[str, RankTest]:
    """Say how a warm start compares with a cold one on episodes to re-convergence."""
    test = mann_whitney(warm.episodes_censored(), cold.episodes_censored())
    if test.p >= SIGNIFICANCE:
        return 'about as fast as cold (no significant difference)', test
    if warm.median_censored() < cold.median_censored():
        return 'faster than cold', test
    return 'slower than cold', test
