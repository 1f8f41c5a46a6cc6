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

"""The report's documents: table.md (every table and verdict) and README.md (the summary)."""

import os
import platform
from typing import Any, Dict, List, Optional, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.report import conclusions, tables
from aeq_ros.report.tables import number_text
from aeq_ros.report.variants import (ENV_STEPS_PER_CELL, FAST, MAIN_VARIANTS, PAPER_PATHS,
                                     RECONVERGENCE_RANDOM, SCALING_MAP_SEED, SCALING_SEEDS,
                                     SCALING_SIZES, SCENES, SHORT_STAGES, TUNING_PLANNING,
                                     TUNING_Q_INIT, TUNING_SEEDS, TUNING_STAGES, VARIANTS)
from aeq_ros.report.verdicts import tuning_pick, tuning_scores


def header_lines(seeds: int, jobs: int, total_s: float, machine: str, code: str) -> List[str]:
    """Open table.md: the command, the machine, the settings of every variant."""
    config = LearnerConfig()
    lines = ["# Results: the paper's experiments, with statistics, and beyond them", '',
             f'Written by `report{"" if seeds == 100 else f" --seeds {seeds}"}` (from the '
             'repository root: `.venv/bin/report`, or `.venv/bin/python -m aeq_ros.report`), '
             f'which took {total_s:.1f} s of wall time on {jobs} worker process(es) ({machine}, '
             f'Python {platform.python_version()}); code: {code}. Seeds 0..{seeds - 1} per '
             'algorithm and scene; every run is seeded, so everything but the timings repeats '
             'exactly.', '',
             "Settings: the defaults of `LearnerConfig` (the paper's constants, READING 6: "
             f'gamma {config.gamma}, {config.episodes} episodes, T1 = T2 = T3 = {config.T1}, '
             f'step1/2/3 {config.step1}/{config.step2}/{config.step3}, rate {config.rate}; '
             f'learning rate {config.alpha_start} -> {config.alpha_end}, docs/learning_rate.md;'
             f' convergence window K = {config.convergence_window}, READING 8), except where a '
             'row says otherwise:', '']
    for name in MAIN_VARIANTS + ('dyna_admissible_g99',):
        lines.append(f'- **{VARIANTS[name].label}** (`{VARIANTS[name].overrides["algorithm"]}`'
                     f'): {VARIANTS[name].settings_text()}.')
    lines += ['', "Scenes 1 and 2 are reconstructions from the paper's text (READING 10). A run "
              'is *optimal* when its greedy path after the last episode is a shortest path '
              '(BFS, READING 9). Episodes to convergence: the first episode of the stretch of K '
              'episodes with the same greedy path (READING 8); means and medians over the runs '
              'that converged, unless a column says otherwise. Times are of the compiled kernel '
              'on this machine; the time to convergence replays the same seed up to the '
              'convergence episode, as `aeq_ros.core.learning.runs.run_once` does. Verdicts read '
              'only numbers that repeat exactly (counts, episodes, environment steps); times are '
              'shown beside them with how noisy they are.', '']
    return lines


def tuning_section(results: List[Dict[str, Any]]) -> List[str]:
    """Describe the tuning sweep: the rule, what it picks, and every setting."""
    scored = tuning_scores(results, SCENES, LearnerConfig.episodes)
    best = tuning_pick(scored)
    fast = VARIANTS['dyna_fast'].overrides
    chosen = (fast['planning_steps'], float(fast['q_init']), fast['T1'])
    if best is None:
        outcome = f'No setting with planning was run; the report uses {chosen}.'
    else:
        best = (best[0], float(best[1]), best[2])
        outcome = (f'The rule picks planning_steps {best[0]}, q_init {best[1]:g}, T {best[2]}' +
                   (', the setting the report uses.' if best == chosen
                    else f'; the report uses {chosen}.'))
    lines = ['### Tuning', '',
             f'Dyna-AEQ fast was chosen on seeds {TUNING_SEEDS.start}..{TUNING_SEEDS.stop - 1}, '
             f'never on the reported ones, by a sweep over planning_steps in {TUNING_PLANNING}, '
             f'q_init in {TUNING_Q_INIT} and T1 = T2 = T3 in {TUNING_STAGES} (every other '
             'setting the default). Rule: among the settings with planning (planning_steps at '
             'least 1), the most optimal runs on the worse scene, then the smaller worse-scene '
             'median of episodes to convergence (non-converged runs count as the budget), then '
             'fewer planning steps, then the smaller q_init and T. planning_steps 0 is plain '
             'AEQ with an optimistic start and short stages: it is in the table to show what '
             f'the planning adds. {outcome}', '',
             '<details><summary>Every setting of the sweep, best first</summary>', '']
    return lines + tables.tuning_table_lines(scored) + ['', '</details>', '']


def scaling_section(rows, qstar) -> List[str]:
    """Compose the scaling section of table.md."""
    sizes = '; '.join(f'{kind} ' + ', '.join(f'{size} x {size}: {count}' for size, count in
                                             zip(SCALING_SIZES, SCALING_SEEDS[kind]))
                      for kind in SCALING_SEEDS)
    budgets = ', '.join(f'{number_text(round(LearnerConfig.episodes * size * size / 144))} on '
                        f'{size} x {size}' for size in SCALING_SIZES[1:])
    lines = ['## Larger maps: how cost grows', '',
             f'One map per kind and size, map seed {SCALING_MAP_SEED}: `random:WxH:0.2:'
             f'{SCALING_MAP_SEED}` (20 % obstacles, start top-left, goal bottom-right) and '
             f'`maze:WxH:{SCALING_MAP_SEED}` (a perfect maze; see README.md for the syntax); '
             'sizes are columns x rows. '
             f"Budget: **{LearnerConfig.episodes} episodes per 144 cells** (the paper's "
             f'{LearnerConfig.episodes} on 12 x 12, growing with the number of states a tabular '
             f"learner must visit: {budgets}); the variants with the paper's stages scale them "
             'with it (T1 = T2 = T3 = budget / 3, the linear baseline over the whole budget, '
             'the learning rate decays over the whole budget); the fast and admissible '
             f'variants keep their short stages (T1 = T2 = T3 = {FAST["T1"]} and '
             f'{SHORT_STAGES["T1"]}). The step cap of an episode stays the number of cells. '
             f'A run also stops after {ENV_STEPS_PER_CELL} x cells environment steps (the '
             'last column says how many did), to keep the report under a minute; such a run '
             'counts with the path it had then. Learner seeds per map size (fewer on large '
             f'maps, for the time budget): {sizes}.', '',
             '*Q\\* path*: the greedy path of the exact optimal Q-table of eq. 6 on the map '
             '(value iteration, reading the whole map as BFS does): its length at gamma 0.9 '
             'and 0.99, or "loops" when it never reaches the goal. Where it is longer than the '
             "shortest path or loops, the paper's reward itself prefers something else, and a "
             'learner whose Q-table converges to Q* cannot end on the shortest path.', '',
             'Summary: optimal seeds (median episodes to convergence of the converged runs):',
             '']
    lines += tables.scaling_pivot_lines(rows)
    lines += ['', 'Which algorithm to pick, per map (the most seeds on a shortest path, then the '
              'fewest median episodes; non-converged runs count as the budget):', '']
    lines += tables.pick_lines(rows)
    lines += ['', 'Where each algorithm stops converging (at least 90 % of seeds ending on a '
              'shortest path):', '']
    lines += conclusions.stops_converging_lines(rows)
    lines += ['', '<details open><summary>The scaling table</summary>', '']
    lines += tables.scaling_table_lines(rows, qstar)
    lines += ['', '</details>', '']
    return lines


def report_text(seeds: int, jobs: int, rows, results, scale_rows, qstar, figures: List[str],
                times: Tuple[float, float, Dict[str, float]], machine: str, code: str,
                real_maps_lines: Optional[List[str]] = None) -> str:
    """Compose table.md; ``times`` is (compute seconds, total seconds, CPU seconds per part)."""
    compute_s, total_s, cpu_s = times
    episodes = LearnerConfig.episodes
    lines = header_lines(seeds, jobs, total_s, machine, code)
    lines += ["## The paper's Table 1 beside ours", '',
              'The paper reports one "average computing time" per scene and algorithm, without '
              'defining convergence or giving a spread (READING 8, 11). Its seconds are of '
              'Python 3.6 on an i5-4200U; ours are milliseconds of a compiled kernel, so only '
              'the ratios to AEQ compare.', '']
    lines += tables.table1_lines(rows)
    for scene in SCENES:
        lines += ['', f'## {scene}: every algorithm, {seeds} seeds (optimum '
                  f'{rows[scene]["aeq"].optimum} moves; paper: {PAPER_PATHS[scene]})', '']
        lines += tables.main_table_lines(rows, scene)
    tests = tables.rank_tests(rows)
    lines += ['', '## Rank tests on episodes to convergence', '',
              'Two-sided Mann-Whitney U of AEQ against each other algorithm (scipy.stats.'
              f'mannwhitneyu); a run that did not converge counts as {episodes} episodes '
              "(the budget), so it ranks after every converged run. U is AEQ's statistic; "
              'U / (n1 n2) estimates the probability that an AEQ run needs more episodes than '
              "the other's (ties half).", '']
    lines += tables.rank_test_lines(rows, tests)
    lines += ['', "## The paper's claims, here", '']
    lines += conclusions.claims_lines(rows, tests)
    lines += ['', '## Beyond the paper: a learner that converges much faster', '',
              'The aim of issue 4: the optimal path in 100 of 100 seeds on both scenes, in at '
              "most a third of AEQ's median episodes to convergence. Dyna-AEQ is AEQ plus "
              'Dyna-Q planning: after each real step, `planning_steps` Q-learning updates on '
              '(state, action) pairs drawn from those the agent itself has tried, with the '
              "next state and reward it saw (the kernel's model stores only experienced "
              'transitions; test/unit/test_algorithms_contract.py checks that a map differing '
              'only in cells the agent never tried gives bit-identical Q-tables). Optimistic '
              'initial values '
              '(`q_init`) make untried actions look good, so the greedy policy explores them '
              'on purpose instead of by chance, and short stages (T1 = T2 = T3 = T) let it act '
              "greedily (epsilon 1) from episode 3 T on. Medians here, AEQ's included, count a "
              f'run that did not converge as {episodes} episodes.', '']
    lines += tables.aim_lines(rows)
    lines += ['', conclusions.aim_sentence(rows), '']
    if results['tune']:
        lines += tuning_section(results['tune'])
    if scale_rows:
        lines += scaling_section(scale_rows, qstar)
    lines += ['## Warm against cold re-convergence after obstacles move', '',
              'Train to the end of the budget, move three obstacles (the shortest path still '
              'exists), then train again on the new map for the same budget with the same seed: '
              '*cold* from q_init; *warm* from the learned Q-table '
              '(`new_trainer(new_grid, config, initial_q=old.q)`) with the exploration schedule '
              'starting again from episode 0; '
              '*warm, greedy* from the learned Q-table with a constant schedule, greedy with '
              "probability 0.9 (`schedule='constant', epsilon=0.9`), which is what the learner "
              'node does with warm_start after a map change. On scene1 the moves are fixed; on '
              f'{RECONVERGENCE_RANDOM} three random obstacles move onto random cells of its old '
              'shortest path (numpy seed 0). *Old path blocked*: seeds whose learned path '
              'crosses a moved obstacle. p: two-sided Mann-Whitney U against cold, on episodes '
              'to re-convergence (non-converged runs as the budget, also in the median).', '']
    lines += tables.reconvergence_lines(results['reconverge'])
    lines += ['', conclusions.reconvergence_sentence(results['reconverge'])]
    lines += [''] + (real_maps_lines or [])
    lines += ['## Figures', '']
    lines += [f'- [{name}]({name})' for name in figures]
    lines += ['', '## Cost', '',
              f'Compute {compute_s:.1f} s of wall time; worker CPU seconds per part: ' +
              ', '.join(f'{kind} {value:.1f}' for kind, value in cpu_s.items() if value) +
              f'. The whole report took {total_s:.1f} s.', '']
    return '\n'.join(lines)


def readme_text(rows, figures: List[str], total_s: float, scale_rows: Optional[Dict]) -> str:
    """Compose README.md: the command, the pictures and the main table."""
    lines = ['# Results', '',
             'Everything in this folder is written by one command, from the repository root:',
             '', '```', '.venv/bin/report    # the same as: .venv/bin/python -m aeq_ros.report '
             f'--seeds 100 --out {os.path.join("docs", "results")}', '```', '',
             'Options: `--seeds N` (default 100), `--out DIR` (default docs/results), '
             '`--jobs J` (worker processes, default one per CPU), `--no-scaling`, '
             '`--no-tuning` and `--no-real-maps` (skip the three slow parts), `--no-benchmark` '
             '(the benchmark sweep on generated maps in the Moving AI format).', '',
             f'It took {total_s:.1f} s here. [table.md](table.md) has every table, the '
             'rank tests, the verdict on each claim of the paper, the faster learner, the '
             'scaling table, warm restarts and real robot maps, and the plans a robot would '
             "drive: the preset's cost-aware 8-connected plan beside the 4-connected shortest "
             "one on nav2's maps and a drawn office and warehouse, with their length, cost and "
             'clearance (a picture of each map: `real_map_*.png`); [results.json](results.json) '
             'has every run.', '',
             '## Generated maps', '',
             'Any command that takes a scene (`experiment --scene ...`) also takes a generated '
             'map; sizes are columns x rows:', '',
             '- `random:WxH:DENSITY:SEED`, e.g. `random:50x50:0.2:7`: W columns, H rows, '
             "round(DENSITY x W x H) obstacles placed by numpy's default_rng(SEED) on cells "
             'other than the start (top-left cell, row 0 column 0) and the goal (bottom-right '
             'cell, row H-1 column W-1); drawn again (up to 100 times) until the goal can be '
             'reached, else repaired by moving the obstacles off a fewest-obstacle path, so the '
             'count stays exact.',
             '- `maze:WxH:SEED`, e.g. `maze:25x25:3`: a perfect maze carved by the recursive '
             'backtracker on a W x H grid; rooms are the cells with even row and column '
             '(ceil(W/2) x ceil(H/2) of them), walls between them are opened by the carving, '
             'the map border is the outer wall (an even W or H leaves a solid last column or '
             'row). Start: room (0, 0); goal: the bottom-right room.', '',
             '## Main results', '']
    for scene in SCENES:
        lines += [f'### {scene}', '']
        lines += tables.main_table_lines(rows, scene)
        lines += ['']
    if scale_rows:
        lines += ['## Which algorithm for which map', '',
                  'From the scaling table in [table.md](table.md) (one map per kind and size, '
                  'few seeds on the large ones):', '']
        lines += tables.pick_lines(scale_rows)
        lines += ['']
    for name in figures:
        lines += [f'![{name}]({name})', '']
    return '\n'.join(lines)
