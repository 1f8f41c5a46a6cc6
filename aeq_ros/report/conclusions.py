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
The report's conclusions: sentences whose every verdict is computed from the numbers.

Verdicts come from :mod:`aeq_ros.report.verdicts` and so from numbers that repeat exactly; the
measured times appear as figures beside them, with how noisy they are.
"""

from typing import Any, Dict, List

from aeq_ros.report.stats import mann_whitney
from aeq_ros.report.tables import number_text, p_text, present_specs, reconvergence_rows, share
from aeq_ros.report.variants import SCALING_KINDS, SCALING_VARIANTS, SCENES, spec_size, VARIANTS
from aeq_ros.report.verdicts import (aim_met, claim_verdict, compare, largest_good,
                                     planning_effect, timing_noise, warm_effect)
import numpy as np

BASELINES = ('qlearning', 'sarsa')


def shortest_claim(rows) -> str:
    """Claim 1: AEQ's final greedy path is a shortest one."""
    aeq = [rows[scene]['aeq'] for scene in SCENES]
    if all(row.optimal == row.n for row in aeq):
        verdict = 'holds'
    elif any(row.optimal for row in aeq):
        verdict = 'holds only in part'
    else:
        verdict = 'does not hold'
    found = '; '.join(f'{scene} {row.optimal}/{row.n} seeds (optimum {row.optimum} moves)'
                      for scene, row in zip(SCENES, aeq))
    sarsa = rows['scene1']['sarsa']
    return (f'1. **AEQ finds the shortest path**: {verdict} here: its final greedy path is a '
            f'shortest one on {found}. (The paper has SARSA at 24 moves on scene 1; here SARSA '
            f'ends on the optimum in {sarsa.optimal}/{sarsa.n} seeds.)')


def episodes_claim(rows, tests) -> str:
    """Claim 2: AEQ converges in fewer episodes than the baselines."""
    parts = []
    for scene in SCENES:
        for name in BASELINES:
            ours = rows[scene]['aeq'].median_censored()
            theirs = rows[scene][name].median_censored()
            test = tests[scene, name]
            parts.append(f'{scene} vs {VARIANTS[name].label}: '
                         f'{claim_verdict(test, ours, theirs)} (median {number_text(ours)} vs '
                         f'{number_text(theirs)} episodes, {p_text(test.p)})')
    return ('2. **AEQ converges in fewer episodes than Q-learning and SARSA**: ' +
            '; '.join(parts) + '.')


def time_claim(rows) -> str:
    """
    Claim 3: AEQ takes less time, judged by the work (environment steps), times shown beside.

    The compiled kernel's time follows its steps; the steps repeat exactly, the seconds do not.
    """
    parts = []
    for scene in SCENES:
        aeq = rows[scene]['aeq']
        for name in BASELINES:
            other = rows[scene][name]
            words = []
            for what, until_convergence in (('to convergence', True), ('whole run', False)):
                verdict, test, ours, theirs = compare(aeq.work(until_convergence),
                                                      other.work(until_convergence))
                seconds = [float(np.median(row.seconds(until_convergence)))
                           for row in (aeq, other)]
                words.append(f'{what} {verdict} (median {number_text(ours)} vs '
                             f'{number_text(theirs)} environment steps, {p_text(test.p)}; '
                             f'measured {seconds[0] * 1e3:.3f} vs {seconds[1] * 1e3:.3f} ms)')
            parts.append(f'{scene} vs {VARIANTS[name].label}: ' + ', '.join(words))
    every = [rows[scene][name] for scene in SCENES for name in ('aeq',) + BASELINES]
    noise = [timing_noise(every, until) for until in (True, False)]
    noise_text = ' and '.join('-' if value is None else f'{value * 100:.1f} %' for value in noise)
    return ('3. **AEQ takes less time**: judged by the environment steps, which the compiled '
            "kernel's time follows and which repeat exactly: " + '; '.join(parts) + '. (A run '
            'that did not converge counts with its whole run.) How noisy the measured times '
            f'are: seconds per environment step vary by {noise_text} (to convergence and whole '
            'runs; interquartile range over the median, over these runs), so a difference of '
            'times smaller than that is load, caches and per-episode overhead, not the '
            'algorithm.')


def turns_claim(rows) -> str:
    """Claim 4: AEQ's path has fewer turns on scene 2."""
    parts = []
    aeq_turns = [run['turns'] for run in rows['scene2']['aeq'].runs if run['turns'] is not None]
    for name in BASELINES:
        other = [run['turns'] for run in rows['scene2'][name].runs if run['turns'] is not None]
        test = mann_whitney(aeq_turns, other)
        ours, theirs = float(np.mean(aeq_turns)), float(np.mean(other))
        parts.append(f'vs {VARIANTS[name].label}: {claim_verdict(test, ours, theirs)} '
                     f'(mean {ours:.2f} vs {theirs:.2f} turns, {p_text(test.p)})')
    return '4. **AEQ has fewer turns on scene 2**: ' + '; '.join(parts) + '.'


def claims_lines(rows, tests) -> List[str]:
    """One sentence per claim of the paper, with the numbers."""
    return [shortest_claim(rows), episodes_claim(rows, tests), time_claim(rows),
            turns_claim(rows)]


def aim_sentence(rows) -> str:
    """Say whether the fast learner meets the aim, and what planning and the defaults do."""
    fast = {scene: rows[scene]['dyna_fast'] for scene in SCENES}
    met = all(aim_met(fast[scene], rows[scene]['aeq']) for scene in SCENES)
    parts = [f'{scene}: {row.optimal}/{row.n} optimal, median '
             f'{number_text(row.median_censored())} episodes against a target of at most '
             f'{rows[scene]["aeq"].median_censored() / 3:.1f}' for scene, row in fast.items()]
    effects = {scene: planning_effect(fast[scene], rows[scene]['aeq_optimistic'])
               for scene in SCENES}
    ablation = [f'{scene}: planning {effect} (median {number_text(fast[scene].median_censored())}'
                f' with, {number_text(rows[scene]["aeq_optimistic"].median_censored())} '
                f'without; {rows[scene]["aeq_optimistic"].optimal}/{fast[scene].n} optimal '
                f'without, {p_text(test.p)})' for scene, (effect, test) in effects.items()]
    kinds = {effect for effect, _ in effects.values()}
    if kinds == {'adds little'}:
        ablation_end = ('on these scenes the optimistic start and the short stages do the '
                        'work, and planning adds little')
    elif kinds == {'speeds it up'}:
        ablation_end = 'planning speeds convergence up beyond the optimistic start'
    else:
        ablation_end = 'what planning adds differs between the scenes'
    defaults, verdicts = [], []
    for scene in SCENES:
        verdict, test, ours, theirs = compare(rows[scene]['dyna_aeq'].episodes_censored(),
                                              rows[scene]['aeq'].episodes_censored())
        verdicts.append(verdict)
        defaults.append(f'{scene} {verdict} (median {number_text(ours)} against '
                        f'{number_text(theirs)}, {p_text(test.p)})')
    defaults_end = ('planning shortens the run even under the three stages'
                    if 'holds' in verdicts else
                    'the three-stage schedule, not the learning, sets the pace there')
    return (f'**The aim is {"met" if met else "not met"}** by Dyna-AEQ fast '
            f'({"; ".join(parts)}). Against the same learner without planning (AEQ with the '
            f'same q_init and stages): {"; ".join(ablation)}: {ablation_end}. That Dyna-AEQ '
            "with its defaults (q_init 0, the paper's stages) needs fewer episodes than AEQ: "
            f'{"; ".join(defaults)}: {defaults_end}.')


def reconvergence_sentence(results: List[Dict[str, Any]]) -> str:
    """Say what the warm starts bought, in episodes to re-convergence, from the numbers."""
    parts, warm_faster, greedy_faster = [], 0, 0
    for result in results:
        rows = reconvergence_rows(result)
        cold = rows['cold']
        effects = {start: warm_effect(rows[start], cold) for start in ('warm', 'warm_greedy')}
        warm_faster += effects['warm'][0] == 'faster than cold'
        greedy_faster += effects['warm_greedy'][0] == 'faster than cold'
        parts.append(
            f'{VARIANTS[result["variant"]].label} on {result["scene"]} '
            f'({share(result["blocked"], cold.n)} old paths blocked): cold '
            f'{number_text(cold.median_censored())}; warm '
            f'{number_text(rows["warm"].median_censored())}, {effects["warm"][0]} '
            f'({p_text(effects["warm"][1].p)}); warm and greedy '
            f'{number_text(rows["warm_greedy"].median_censored())}, '
            f'{effects["warm_greedy"][0]} ({p_text(effects["warm_greedy"][1].p)})')
    return ('Median episodes to re-convergence (non-converged runs as the budget): ' +
            '; '.join(parts) + f'. Of these {len(results)} cases, a warm start that starts the '
            f"paper's schedule again is faster than cold in {warm_faster}, and a warm start "
            f'kept greedy in {greedy_faster}.')


def stops_converging_lines(rows) -> List[str]:
    """Per algorithm and kind of map: the largest size where at least 90 % end optimal."""
    lines = []
    for name in SCALING_VARIANTS:
        parts = []
        for kind in SCALING_KINDS:
            specs = [spec for spec in present_specs(rows) if spec.startswith(kind)]
            if not specs:
                continue
            good, first_bad = largest_good([(spec, rows[spec][name]) for spec in specs])
            if first_bad is None:
                parts.append(f'{kind} maps: optimal in at least 90 % of seeds up to the largest '
                             f'({spec_size(specs[-1])})')
                continue
            spec, row = first_bad
            if good:
                parts.append(f'{kind} maps: up to {spec_size(good)}, stops at {spec_size(spec)} '
                             f'({share(row.optimal, row.n)} optimal)')
            else:
                parts.append(f'{kind} maps: below 90 % already at {spec_size(spec)} '
                             f'({share(row.optimal, row.n)} optimal)')
        lines.append(f'- {VARIANTS[name].label}: ' + '; '.join(parts) + '.')
    return lines
