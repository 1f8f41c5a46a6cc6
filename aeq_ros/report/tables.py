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
The report's tables, as Markdown lines: rows grouped from the runs, and every table of table.md.

Rows come out in the fixed orders of :mod:`aeq_ros.report.variants` (scenes, variants, maps),
never in the order the runs finished.
"""

from typing import Any, Dict, List, Optional, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.report.map_editing import moved_grid
from aeq_ros.report.stats import format_p, mann_whitney, mean_ci, median, wilson_ci
from aeq_ros.report.variants import (AIM_VARIANTS, MAIN_VARIANTS, PAPER_TABLE1, PAPER_VARIANTS,
                                     scaling_specs, SCALING_VARIANTS, SCENES, spec_cells,
                                     START_LABELS, STARTS, VARIANTS)
from aeq_ros.report.verdicts import aim_met, rank_for_map, Row


def number_text(value: Optional[float]) -> str:
    """Write a count or a median as it is (180, 180.5, 20833), '-' for none; never rounded."""
    if value is None:
        return '-'
    value = float(value)
    return str(int(value)) if value.is_integer() else f'{value:.10g}'


def fmt(value: Optional[float], pattern: str = '{:.1f}', scale: float = 1.0) -> str:
    """Write a measured value with ``pattern``, '-' for none."""
    return '-' if value is None else pattern.format(value * scale)


def share(count: int, total: int) -> str:
    """Write 'count/total'."""
    return f'{count}/{total}'


def p_text(p: float) -> str:
    """Write 'p = 0.032' or 'p < 1e-10'."""
    text = format_p(p)
    return f'p {text}' if text.startswith('<') else f'p = {text}'


def main_rows(results: List[Dict[str, Any]], optimum: Dict[str, int]) -> Dict[str, Dict]:
    """Group the main runs: rows[scene][variant] -> Row."""
    rows: Dict[str, Dict[str, Row]] = {scene: {} for scene in SCENES}
    for result in results:
        rows[result['scene']][result['variant']] = Row(
            result['variant'], result['runs'], optimum[result['scene']],
            LearnerConfig.episodes, {'success': result['success'], 'steps': result['steps'],
                                     'epsilon': result['epsilon']})
    return rows


def scaling_rows(results: List[Dict[str, Any]]) -> Dict[str, Dict[str, Row]]:
    """Group the scaling runs: rows[spec][variant] -> Row."""
    rows: Dict[str, Dict[str, Row]] = {}
    for result in results:
        grid = load_scene(result['scene'])
        rows.setdefault(result['scene'], {})[result['variant']] = Row(
            result['variant'], result['runs'], shortest_path_length(grid), result['episodes'],
            {'max_env_steps': result['max_env_steps']})
    return rows


def table1_lines(rows) -> List[str]:
    """Put the paper's Table 1 beside ours."""
    lines = ['| scene | algorithm | paper: average computing time (s) | paper: vs AEQ | '
             'ours: whole run (ms), mean [95% CI] | ours: time to convergence (ms), mean '
             '[95% CI] | ours: whole run vs AEQ |', '|---|---|---|---|---|---|---|']
    for scene in SCENES:
        paper = PAPER_TABLE1[scene]
        ours_aeq = mean_ci(run['run_time_s'] for run in rows[scene]['aeq'].runs).mean
        for name in PAPER_VARIANTS:
            row = rows[scene][name]
            whole = mean_ci(run['run_time_s'] for run in row.runs)
            converge = mean_ci(run['convergence_time_s'] for run in row.converged)
            lines.append(
                f'| {scene} | {VARIANTS[name].label} | {paper[name]:.2f} | '
                f'{paper[name] / paper["aeq"]:.3f} | {whole.text("{:.3f}", 1e3)} | '
                f'{converge.text("{:.3f}", 1e3)} | {whole.mean / ours_aeq:.3f} |')
    return lines


def main_table_lines(rows, scene: str) -> List[str]:
    """Tabulate one scene: one row per algorithm."""
    lines = ['| algorithm | optimal final path (95% CI) | converged | episodes to convergence, '
             'mean [95% CI] | median | time to convergence (ms), mean [95% CI] | whole run '
             '(ms), mean [95% CI] | mean path length | mean turns |',
             '|---|---|---|---|---|---|---|---|---|']
    for name in MAIN_VARIANTS:
        row = rows[scene][name]
        interval = wilson_ci(row.optimal, row.n)
        episodes = mean_ci(run['convergence_episode'] for run in row.converged)
        converge = mean_ci(run['convergence_time_s'] for run in row.converged)
        whole = mean_ci(run['run_time_s'] for run in row.runs)
        reached = [run for run in row.runs if run['path_length'] is not None]
        lines.append(
            f'| {VARIANTS[name].label} | {share(row.optimal, row.n)} '
            f'({interval.low * 100:.0f}-{interval.high * 100:.0f} %) | '
            f'{share(len(row.converged), row.n)} | {episodes.text("{:.1f}")} | '
            f'{number_text(row.median_episodes())} | {converge.text("{:.3f}", 1e3)} | '
            f'{whole.text("{:.3f}", 1e3)} | '
            f'{fmt(mean_ci(r["path_length"] for r in reached).mean, "{:.2f}")} | '
            f'{fmt(mean_ci(r["turns"] for r in reached).mean, "{:.2f}")} |')
    return lines


def rank_tests(rows) -> Dict[Tuple[str, str], Any]:
    """Mann-Whitney U of AEQ against every other algorithm, on episodes to convergence."""
    return {(scene, name): mann_whitney(rows[scene]['aeq'].episodes_censored(),
                                        rows[scene][name].episodes_censored())
            for scene in SCENES for name in MAIN_VARIANTS[1:]}


def rank_test_lines(rows, tests) -> List[str]:
    """Tabulate the rank tests of :func:`rank_tests`."""
    lines = ['| scene | AEQ vs | AEQ median episodes | other median | U (AEQ) | '
             'P(AEQ needs more) | p (two-sided) |', '|---|---|---|---|---|---|---|']
    for scene in SCENES:
        aeq = rows[scene]['aeq']
        for name in MAIN_VARIANTS[1:]:
            test = tests[scene, name]
            lines.append(
                f'| {scene} | {VARIANTS[name].label} | {number_text(aeq.median_censored())} | '
                f'{number_text(rows[scene][name].median_censored())} | {number_text(test.u)} | '
                f'{test.effect:.2f} | {format_p(test.p)} |')
    return lines


def aim_lines(rows) -> List[str]:
    """Check the issue's aim for the faster learner on the reported seeds."""
    lines = ['| scene | algorithm | optimal final path | median episodes to convergence | '
             'AEQ median / 3 | aim met |', '|---|---|---|---|---|---|']
    for scene in SCENES:
        aeq = rows[scene]['aeq']
        for name in AIM_VARIANTS:
            row = rows[scene][name]
            lines.append(f'| {scene} | {VARIANTS[name].label} | {share(row.optimal, row.n)} | '
                         f'{number_text(row.median_censored())} | '
                         f'{aeq.median_censored() / 3:.1f} | '
                         f'{"yes" if aim_met(row, aeq) else "no"} |')
    return lines


def tuning_table_lines(scored: List[Dict[str, Any]]) -> List[str]:
    """Tabulate the tuning sweep, ranked as :func:`verdicts.tuning_scores` ranks it."""
    lines = ['| rank | planning_steps | q_init | T1 = T2 = T3 | optimal scene1 | optimal scene2 | '
             'median episodes scene1 | median episodes scene2 |', '|---' * 8 + '|']
    for rank, item in enumerate(scored, 1):
        setting, per_scene, medians = item['setting'], item['per_scene'], item['medians']
        lines.append(f'| {rank} | {setting[0]} | {setting[1]:g} | {setting[2]} | '
                     f'{share(per_scene["scene1"]["optimal"], per_scene["scene1"]["runs"])} | '
                     f'{share(per_scene["scene2"]["optimal"], per_scene["scene2"]["runs"])} | '
                     f'{number_text(medians[0])} | {number_text(medians[1])} |')
    return lines


def qstar_text(star: Dict[str, Optional[int]]) -> str:
    """Write the Q* path lengths at gamma 0.9 and 0.99 ('loops' where it misses the goal)."""
    if not star:
        return '-'
    return ' / '.join('loops' if star[g] is None else str(star[g]) for g in ('0.9', '0.99'))


def present_specs(rows) -> List[str]:
    """Return the scaling maps that have rows, in the fixed order of scaling_specs()."""
    return [spec for spec in scaling_specs() if spec in rows]


def scaling_table_lines(rows, qstar) -> List[str]:
    """Tabulate the scaling runs: every map and algorithm, with the budget and the cost."""
    lines = ['| map | cells | shortest path | Q* path, gamma 0.9 / 0.99 | episode budget | '
             'seeds | algorithm | optimal final path | converged | median episodes to '
             'convergence | median env. steps (whole run) | median time to convergence (ms) | '
             'stopped by the step cap |', '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
    for spec in present_specs(rows):
        for name in SCALING_VARIANTS:
            row = rows[spec][name]
            stopped = sum(1 for run in row.runs if run.get('stopped_early'))
            lines.append(
                f'| {spec} | {spec_cells(spec)} | {row.optimum} | '
                f'{qstar_text(qstar.get(spec, {}))} | {row.budget} | {row.n} | '
                f'{VARIANTS[name].label} | {share(row.optimal, row.n)} | '
                f'{share(len(row.converged), row.n)} | {number_text(row.median_episodes())} | '
                f'{number_text(median(run["env_steps"] for run in row.runs))} | '
                f'{fmt(median(r["convergence_time_s"] for r in row.converged), "{:.3g}", 1e3)} | '
                f'{stopped}/{row.n} |')
    return lines


def scaling_pivot_lines(rows) -> List[str]:
    """One line per algorithm, one column per map: optimal seeds (median episodes)."""
    specs = present_specs(rows)
    lines = ['| algorithm | ' + ' | '.join(specs) + ' |', '|---' * (len(specs) + 1) + '|']
    for name in SCALING_VARIANTS:
        cells = [f'{share(rows[spec][name].optimal, rows[spec][name].n)} '
                 f'({number_text(rows[spec][name].median_episodes())})' for spec in specs]
        lines.append(f'| {VARIANTS[name].label} | ' + ' | '.join(cells) + ' |')
    return lines


def pick_lines(rows) -> List[str]:
    """Per map: the algorithm with the most optimal seeds, then the fewest median episodes."""
    lines = ['| map | pick | optimal final path | median episodes to convergence | median '
             'time to convergence (ms) | runner-up (optimal, median episodes) |',
             '|---|---|---|---|---|---|']
    for spec in present_specs(rows):
        ranked = rank_for_map(rows[spec])
        best, second = rows[spec][ranked[0]], rows[spec][ranked[1]]
        if best.optimal == 0:
            lines.append(f'| {spec} | none reaches the shortest path | 0/{best.n} | - | - | - |')
            continue
        seconds = median(run['convergence_time_s'] for run in best.converged)
        runner_up = 'none other reaches it' if second.optimal == 0 else \
            f'{VARIANTS[ranked[1]].label} ({share(second.optimal, second.n)}, ' \
            f'{number_text(second.median_episodes())})'
        lines.append(f'| {spec} | {VARIANTS[ranked[0]].label} | {share(best.optimal, best.n)} | '
                     f'{number_text(best.median_episodes())} | {fmt(seconds, "{:.3g}", 1e3)} | '
                     f'{runner_up} |')
    return lines


def reconvergence_rows(result: Dict[str, Any]) -> Dict[str, Row]:
    """Return the re-convergence runs of one block as rows by start (cold, warm, warm_greedy)."""
    _, after, _ = moved_grid(result['scene'])
    optimum = shortest_path_length(after)
    return {start: Row(start, result[start], optimum, LearnerConfig.episodes)
            for start in STARTS}


def reconvergence_lines(results: List[Dict[str, Any]]) -> List[str]:
    """Re-convergence after obstacles move: cold, warm, warm and greedy."""
    lines = ['| map | moved obstacles (from -> to, row/col from 0) | optimum before -> after | '
             'algorithm | old path blocked | start | optimal final path | converged | episodes '
             'to re-convergence, mean [95% CI] | median | p against cold |',
             '|---|---|---|---|---|---|---|---|---|---|---|']
    for result in results:
        before, _, _ = moved_grid(result['scene'])
        by_start = reconvergence_rows(result)
        cold = by_start['cold']
        moves = ', '.join(f'({a[0]},{a[1]})->({b[0]},{b[1]})' for a, b in result['moves'])
        for start, row in by_start.items():
            episodes = mean_ci(run['convergence_episode'] for run in row.converged)
            p = '' if start == 'cold' else format_p(
                mann_whitney(row.episodes_censored(), cold.episodes_censored()).p)
            lines.append(
                f'| {result["scene"]} | {moves} | {shortest_path_length(before)} -> '
                f'{row.optimum} | {VARIANTS[result["variant"]].label} | '
                f'{share(result["blocked"], row.n)} | {START_LABELS[start]} | '
                f'{share(row.optimal, row.n)} | {share(len(row.converged), row.n)} | '
                f'{episodes.text("{:.1f}")} | {number_text(row.median_censored())} | {p} |')
    return lines
