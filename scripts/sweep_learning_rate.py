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
Choose the learning rate's start and end values by a measured sweep (READING 6).

The paper says only that the learning rate "was decreased linearly with time". This script trains
every algorithm on both scenes for a grid of (alpha_start, alpha_end) pairs and many seeds, picks
the pair by a fixed rule and writes the measurement as a markdown page:

    python scripts/sweep_learning_rate.py [--seeds N] [--first-seed S] [--check-seeds N]
                                          [--bootstrap B] [--workers W] [--out PATH]

The seeds default to 1000.. so that the chosen values are not tuned on the seeds 0..99 that the
experiment reports. Every other setting keeps its default (the paper's constants). A second,
disjoint set of seeds and a bootstrap over the first show how much the choice owes to the seeds.
"""

import argparse
import glob
import hashlib
import multiprocessing
import os
import platform
import statistics
import subprocess
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import shortest_path_length
import numpy as np

ALPHA_STARTS = (0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0)
ALPHA_ENDS = (0.01, 0.05, 0.1, 0.2, 0.5)  # and alpha_end == alpha_start (a constant rate)
SCENES = ('scene1', 'scene2')
PAPER_ALGORITHMS = ('aeq', 'qlearning', 'sarsa')
ALGORITHMS = PAPER_ALGORITHMS + ('dyna_aeq',)  # dyna_aeq is shown, not used to choose
LABELS = {'aeq': 'AEQ', 'qlearning': 'Q-learning', 'sarsa': 'SARSA', 'dyna_aeq': 'Dyna-AEQ'}
TOP_ROWS = 15
REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

Pair = Tuple[float, float]
# (algorithm, scene, alpha_start, alpha_end)
Task = Tuple[str, str, float, float]
# per seed: moves of the final greedy path (-1: it misses the goal), convergence episode (-1: none)
RunResult = Tuple[int, int]

_GRIDS: Dict[str, Grid] = {}
_SEEDS: Sequence[int] = ()


def alpha_pairs() -> List[Pair]:
    """Every (alpha_start, alpha_end) of the sweep, alpha_end <= alpha_start, without repeats."""
    pairs = set()
    for start in ALPHA_STARTS:
        for end in ALPHA_ENDS + (start,):
            if end <= start:
                pairs.add((start, end))
    return sorted(pairs)


def _init_worker(seeds: Sequence[int]) -> None:
    """Load the scenes and make sure the numba kernel is compiled (or loaded from its cache)."""
    global _SEEDS
    _SEEDS = tuple(seeds)
    for scene in SCENES:
        if scene not in _GRIDS:
            _GRIDS[scene] = load_scene(scene)
    new_trainer(_GRIDS[SCENES[0]], LearnerConfig(episodes=2)).train()


def run_task(task: Task) -> Tuple[Task, List[RunResult]]:
    """Train one algorithm on one scene with one alpha pair, for every seed."""
    algorithm, scene, alpha_start, alpha_end = task
    grid = _GRIDS[scene]
    results = []
    for seed in _SEEDS:
        trainer = new_trainer(grid, LearnerConfig(algorithm=algorithm, seed=seed,
                                                  alpha_start=alpha_start, alpha_end=alpha_end))
        trainer.train()
        path = trainer.greedy_path()
        episode = trainer.convergence_episode
        results.append((-1 if path is None else len(path) - 1, -1 if episode is None else episode))
    return task, results


class Cell:
    """What one (algorithm, scene, alpha pair) did over a set of seeds."""

    def __init__(self, runs: Sequence[RunResult], optimal_length: int):
        """Summarise the runs of one cell against the scene's optimum."""
        self.moves = np.array([moves for moves, _ in runs], dtype=np.int64)
        self.episodes = np.array([episode for _, episode in runs], dtype=np.int64)
        self.seeds = len(runs)
        self.is_optimal = self.moves == optimal_length
        self.n_optimal = int(self.is_optimal.sum())
        self.optimal = self.n_optimal / self.seeds
        self.no_path = float(np.mean(self.moves < 0))
        self.longer = 1.0 - self.optimal - self.no_path
        converged = self.episodes[self.episodes >= 0]
        self.converged = converged.size / self.seeds
        self.median_convergence = float(np.median(converged)) if converged.size else None
        self.longer_lengths = sorted(int(m) for m in self.moves if m > optimal_length)


class Row:
    """One alpha pair: its cells and its sort key under the rule of choice."""

    def __init__(self, pair: Pair, cells: Dict[Tuple[str, str], Cell]):
        """Gather the cells of one pair and compute the rule's criteria."""
        self.pair = pair
        self.cells = cells
        seeds = cells['aeq', SCENES[0]].seeds
        # Counts, not fractions, so that equal criteria compare equal exactly.
        self.aeq_min_count = min(cells['aeq', scene].n_optimal for scene in SCENES)
        self.paper_count = sum(cells[algorithm, scene].n_optimal
                               for algorithm in PAPER_ALGORITHMS for scene in SCENES)
        self.aeq_min = self.aeq_min_count / seeds
        self.paper_mean = self.paper_count / (seeds * len(PAPER_ALGORITHMS) * len(SCENES))
        medians = [cells['aeq', scene].median_convergence for scene in SCENES]
        self.aeq_convergence = (statistics.mean(medians) if None not in medians
                                else float('inf'))

    def key(self) -> Tuple[float, float, float, float, float]:
        """Sort key: best first under the rule of choice, then by the pair itself."""
        return (-self.aeq_min_count, -self.paper_count, self.aeq_convergence, self.pair[0],
                self.pair[1])


def build_rows(results: Dict[Task, List[RunResult]], pairs: List[Pair], positions: range,
               optimal_lengths: Dict[str, int]) -> List[Row]:
    """Summarise the runs of the seeds at ``positions`` and sort the pairs by the rule."""
    rows = []
    for pair in pairs:
        cells = {(algorithm, scene): Cell(
            [results[(algorithm, scene) + pair][k] for k in positions], optimal_lengths[scene])
            for algorithm in ALGORITHMS for scene in SCENES}
        rows.append(Row(pair, cells))
    rows.sort(key=Row.key)
    return rows


def choose_with_tolerance(rows: List[Row], tolerance: float) -> Row:
    """Not the rule: count AEQ minima within ``tolerance`` of the best as tied, then as usual."""
    best = max(row.aeq_min for row in rows)
    close = [row for row in rows if row.aeq_min >= best - tolerance - 1e-12]
    return min(close, key=lambda row: (-row.paper_count, row.aeq_convergence, row.pair))


def bootstrap_choices(rows: List[Row], resamples: int, seed: int = 0) -> Dict[Pair, int]:
    """
    Count how often each pair is chosen by the rule when the seeds are resampled with replacement.

    One resample of seed positions is applied to every cell at once (seed k is the same seed in
    every cell), and the whole rule, tie-breaks included, is applied to it.
    """
    rng = np.random.default_rng(seed)
    seeds = rows[0].cells['aeq', SCENES[0]].seeds
    picks = rng.integers(0, seeds, size=(resamples, seeds))
    n_rows = len(rows)
    aeq_min = np.zeros((n_rows, resamples), dtype=np.int64)
    paper = np.zeros((n_rows, resamples), dtype=np.int64)
    convergence = np.zeros((n_rows, resamples))
    for index, row in enumerate(rows):
        aeq_min[index] = np.min([row.cells['aeq', scene].is_optimal[picks].sum(axis=1)
                                 for scene in SCENES], axis=0)
        paper[index] = np.sum([row.cells[algorithm, scene].is_optimal[picks].sum(axis=1)
                               for algorithm in PAPER_ALGORITHMS for scene in SCENES], axis=0)
        medians = []
        for scene in SCENES:
            episodes = row.cells['aeq', scene].episodes[picks].astype(np.float64)
            episodes[episodes < 0] = np.nan
            all_missing = np.all(np.isnan(episodes), axis=1)
            episodes[all_missing] = np.inf
            medians.append(np.nanmedian(episodes, axis=1))
        convergence[index] = np.mean(medians, axis=0)
    order = np.arange(n_rows)  # rows are sorted already, so the position breaks the last ties
    counts: Dict[Pair, int] = {}
    for sample in range(resamples):
        best = np.lexsort((order, convergence[:, sample], -paper[:, sample],
                           -aeq_min[:, sample]))[0]
        counts[rows[best].pair] = counts.get(rows[best].pair, 0) + 1
    return counts


def _percent(value: float) -> str:
    return f'{100.0 * value:.1f}'


def _episode(value: Optional[float]) -> str:
    return '-' if value is None else f'{value:g}'


def _pair_label(pair: Pair) -> Tuple[str, str]:
    start, end = pair
    return f'{start:g}', f'{end:g}' + (' (constant)' if end == start else '')


def main_table(rows: List[Row], ranks: Dict[Pair, int]) -> List[str]:
    """Optimal fraction of every algorithm on both scenes and AEQ's median convergence episode."""
    header = ['rank', 'alpha_start', 'alpha_end', 'AEQ min over scenes', 'mean of paper 3']
    for algorithm in ALGORITHMS:
        header += [f'{LABELS[algorithm]} {scene}' for scene in SCENES]
    header += [f'AEQ median conv. ep. {scene}' for scene in SCENES]
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    for row in rows:
        cells = [str(ranks[row.pair]), *_pair_label(row.pair), _percent(row.aeq_min),
                 _percent(row.paper_mean)]
        for algorithm in ALGORITHMS:
            cells += [_percent(row.cells[algorithm, scene].optimal) for scene in SCENES]
        cells += [_episode(row.cells['aeq', scene].median_convergence) for scene in SCENES]
        lines.append('| ' + ' | '.join(cells) + ' |')
    return lines


def convergence_table(rows: List[Row], ranks: Dict[Pair, int]) -> List[str]:
    """Converged fraction and median convergence episode of every algorithm on both scenes."""
    header = ['rank', 'alpha_start', 'alpha_end']
    for algorithm in ALGORITHMS:
        header += [f'{LABELS[algorithm]} {scene}' for scene in SCENES]
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '---|' * len(header)]
    for row in rows:
        cells = [str(ranks[row.pair]), *_pair_label(row.pair)]
        for algorithm in ALGORITHMS:
            for scene in SCENES:
                cell = row.cells[algorithm, scene]
                cells.append(f'{_percent(cell.converged)} / {_episode(cell.median_convergence)}')
        lines.append('| ' + ' | '.join(cells) + ' |')
    return lines


def outcome_table(row: Row, optimal_lengths: Dict[str, int]) -> List[str]:
    """For one pair: how the final greedy paths that are not optimal fail."""
    lines = ['| algorithm | scene | optimal | longer path | no path to the goal | '
             'longer paths (moves: seeds) | converged | median conv. ep. |', '|' + '---|' * 8]
    for algorithm in ALGORITHMS:
        for scene in SCENES:
            cell = row.cells[algorithm, scene]
            counts: Dict[int, int] = {}
            for moves in cell.longer_lengths:
                counts[moves] = counts.get(moves, 0) + 1
            longer = ', '.join(f'{moves}: {count}' for moves, count in sorted(counts.items()))
            lines.append(
                f'| {LABELS[algorithm]} | {scene} (optimum {optimal_lengths[scene]}) | '
                f'{_percent(cell.optimal)} | {_percent(cell.longer)} | '
                f'{_percent(cell.no_path)} | {longer or "-"} | {_percent(cell.converged)} | '
                f'{_episode(cell.median_convergence)} |')
    return lines


def _git(*args: str) -> str:
    try:
        return subprocess.run(['git', *args], cwd=REPO_ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ''


def core_fingerprint() -> str:
    """Return a short hash of the learning core's source: which code produced the numbers."""
    digest = hashlib.sha256()
    for name in sorted(glob.glob(os.path.join(REPO_ROOT, 'aeq_ros', 'core', '**', '*.py'),
                                 recursive=True)):
        with open(name, 'rb') as source:
            digest.update(os.path.basename(name).encode() + b'\0' + source.read())
    return digest.hexdigest()[:12]


def _standard_error(fraction: float, seeds: int) -> float:
    return (fraction * (1.0 - fraction) / seeds) ** 0.5


def _tolerance(fraction: float, seeds: int) -> float:
    # Two standard errors, and never less than one seed's worth.
    return max(2.0 * _standard_error(fraction, seeds), 1.0 / seeds)


def stability_lines(rows: List[Row], check_rows: Optional[List[Row]],
                    check_seeds: Sequence[int], resamples: int) -> List[str]:
    """Return the section on how much the choice owes to the particular seeds."""
    chosen = rows[0]
    seeds = chosen.cells['aeq', SCENES[0]].seeds
    tolerance = _tolerance(chosen.aeq_min, seeds)
    ranks = {row.pair: rank for rank, row in enumerate(rows, 1)}
    at_least_95 = sum(1 for row in rows if row.aeq_min >= 0.95)
    lines = [
        '## How stable the choice is',
        '',
        f"AEQ's optimal fraction on the worse scene is at least 95 % for {at_least_95} of the "
        f'{len(rows)} pairs and ranges from {_percent(rows[-1].aeq_min)} to '
        f'{_percent(chosen.aeq_min)} %. With {seeds} seeds a fraction near '
        f'{_percent(chosen.aeq_min)} % has a standard error of about '
        f'{100.0 * _standard_error(chosen.aeq_min, seeds):.1f} percentage points, so the top '
        'ranks are not told apart by this measurement: the rule still picks one, reproducibly, '
        'but another set of seeds may pick another.',
        '',
    ]
    if resamples > 0:
        counts = bootstrap_choices(rows, resamples)
        ordered = sorted(counts.items(), key=lambda item: (-item[1], ranks[item[0]]))
        lines += [
            f'- **Bootstrap**: resampling the {seeds} seeds with replacement {resamples} times '
            f'and applying the whole rule to each resample, the chosen pair '
            f'({chosen.pair[0]:g} / {chosen.pair[1]:g}) wins '
            f'{100.0 * counts.get(chosen.pair, 0) / resamples:.0f} % of the resamples. Pairs '
            'that win at least 2 %: ' + ', '.join(
                f'{start:g} / {end:g} ({100.0 * count / resamples:.0f} %)'
                for (start, end), count in ordered if count >= 0.02 * resamples) + '.',
        ]
    if check_rows:
        check_ranks = {row.pair: rank for rank, row in enumerate(check_rows, 1)}
        other = check_rows[0]
        lines += [
            f'- **Other seeds**: the same sweep on seeds {check_seeds[0]}..{check_seeds[-1]} '
            f'(not used for the choice) picks {other.pair[0]:g} / {other.pair[1]:g} (rank '
            f'{ranks[other.pair]} here); the chosen pair ranks {check_ranks[chosen.pair]} there. '
            'Its top five:',
            '',
            '| rank there | alpha_start | alpha_end | AEQ min over scenes | mean of paper 3 | '
            'SARSA scene1 | SARSA scene2 | rank here |',
            '|' + '---|' * 8,
        ]
        for rank, row in enumerate(check_rows[:5], 1):
            lines.append(
                f'| {rank} | {" | ".join(_pair_label(row.pair))} | {_percent(row.aeq_min)} | '
                f'{_percent(row.paper_mean)} | '
                f'{_percent(row.cells["sarsa", SCENES[0]].optimal)} | '
                f'{_percent(row.cells["sarsa", SCENES[1]].optimal)} | {ranks[row.pair]} |')
        lines.append('')
    tolerant = choose_with_tolerance(rows, tolerance)
    line = (f'- **A tolerant variant (not the rule)**: counting AEQ minima within two standard '
            f'errors ({100.0 * tolerance:.1f} points, at least one seed) of the best as tied, '
            f'and then applying tie-breaks 2 and 3, would pick {tolerant.pair[0]:g} / '
            f'{tolerant.pair[1]:g} '
            f"(mean of the paper's three {_percent(tolerant.paper_mean)} % against "
            f'{_percent(chosen.paper_mean)} % for the chosen pair)')
    if check_rows:
        check_tolerant = choose_with_tolerance(check_rows, _tolerance(
            check_rows[0].aeq_min, check_rows[0].cells['aeq', SCENES[0]].seeds))
        line += (f'; on the other seeds it would pick {check_tolerant.pair[0]:g} / '
                 f'{check_tolerant.pair[1]:g}')
    lines += [line + '.', '']
    return lines


def write_report(path: str, command: str, rows: List[Row], check_rows: Optional[List[Row]],
                 seeds: Sequence[int], check_seeds: Sequence[int],
                 optimal_lengths: Dict[str, int], elapsed_s: float, workers: int,
                 fingerprint: str, resamples: int) -> None:
    """Write the markdown page of the sweep."""
    ranks = {row.pair: rank for rank, row in enumerate(rows, 1)}
    chosen = rows[0]
    defaults = LearnerConfig()
    default_pair = (defaults.alpha_start, defaults.alpha_end)
    top = rows[:TOP_ROWS]
    if default_pair in ranks and ranks[default_pair] > TOP_ROWS:
        top = top + [row for row in rows if row.pair == default_pair]
    commit = _git('rev-parse', '--short', 'HEAD') or 'unknown'
    dirty = _git('status', '--porcelain', '--', 'aeq_ros/core')
    n_seeds = len(seeds)
    total_runs = len(rows) * len(SCENES) * len(ALGORITHMS) * (n_seeds + len(check_seeds))
    start, end = chosen.pair
    lines = [
        '# The learning rate: start and end values, chosen by a sweep',
        '',
        'The paper says only that the learning rate "was decreased linearly with time" '
        '(READING 6). The project decreases it linearly per episode,',
        '`alpha_i = alpha_start + (alpha_end - alpha_start) * i / (episodes - 1)`, and uses the '
        'same alpha for every algorithm (READING 7). This page is the measurement that chose the '
        'two values; the script `scripts/sweep_learning_rate.py` wrote it.',
        '',
        f'**Chosen by the rule: alpha_start = {start:g}, alpha_end = {end:g}.** '
        f'With it, on seeds {seeds[0]}..{seeds[-1]}:',
        '',
        '| algorithm | scene | optimal final path | converged | median convergence episode |',
        '|---|---|---|---|---|',
    ]
    for algorithm in PAPER_ALGORITHMS:
        for scene in SCENES:
            cell = chosen.cells[algorithm, scene]
            lines.append(f'| {LABELS[algorithm]} | {scene} | {_percent(cell.optimal)} % | '
                         f'{_percent(cell.converged)} % | '
                         f'{_episode(cell.median_convergence)} |')
    lines += [
        '',
        '## How it was measured',
        '',
        f'- Command: `{command}` (from the repository root).',
        f'- Code: commit `{commit}`'
        + (' with uncommitted changes under `aeq_ros/core/`' if dirty else '')
        + f'; sha256 of `aeq_ros/core/*.py` begins `{fingerprint}` (the function '
        '`core_fingerprint` of the script computes it).',
        f'- Seeds {seeds[0]}..{seeds[-1]} ({n_seeds} per algorithm, scene and pair), kept apart '
        'from the seeds 0..99 the experiment reports, so the choice is not tuned on them.'
        + (f' Seeds {check_seeds[0]}..{check_seeds[-1]} are run as well, only to show how '
           'stable the choice is.' if check_seeds else ''),
        f'- Scenes: {", ".join(f"{s} (optimum {optimal_lengths[s]} moves)" for s in SCENES)}; '
        'both are reconstructions (READING 10).',
        f'- Pairs: alpha_start in {{{", ".join(f"{a:g}" for a in ALPHA_STARTS)}}}, alpha_end in '
        f'{{{", ".join(f"{a:g}" for a in ALPHA_ENDS)}, alpha_start}} with '
        f'0 < alpha_end <= alpha_start: {len(rows)} pairs.',
        "- Algorithms: AEQ, Q-learning, SARSA (the paper's three) and Dyna-AEQ (shown for "
        "information only, not used to choose). Every other setting is the default, the paper's "
        'constants (gamma 0.9, 300 episodes, T1 = T2 = T3 = 100, step1/2/3 = 0.4/0.2/0.4, '
        'rate 0.4).',
        '- A run is *optimal* when the greedy path after the last episode reaches the goal in the '
        'optimum number of moves; *converged* as READING 8 defines it (the greedy path reaches '
        'the goal and stays the same for 20 more episodes); the convergence episode is the first '
        'episode of that stable stretch; medians are over the converged runs.',
        f'- {total_runs} training runs took {elapsed_s:.0f} s of wall time with {workers} worker '
        f'process(es) on {os.cpu_count()} CPU(s) ({platform.python_implementation()} '
        f'{platform.python_version()}).',
        '',
        '## The rule of choice',
        '',
        "1. Maximise the **minimum over the two scenes of AEQ's optimal fraction** (AEQ is the "
        "paper's algorithm; the minimum keeps one scene from carrying the other).",
        '2. Ties: maximise the **mean optimal fraction of AEQ, Q-learning and SARSA** over both '
        'scenes (the rate is shared, READING 7, so it should not starve the baselines).',
        "3. Ties: minimise **AEQ's median convergence episode**, averaged over the two scenes "
        '(a pair where AEQ does not converge at all on a scene sorts last).',
        '4. Still tied: the smaller alpha_start, then the smaller alpha_end (only to make the '
        'order total).',
        '',
        '## Result',
        '',
        f'Top {TOP_ROWS} pairs by the rule'
        + (f', and the current default of `LearnerConfig` ({default_pair[0]:g} / '
           f'{default_pair[1]:g}) at its rank' if len(top) > TOP_ROWS else '')
        + ". Columns are the percentage of seeds whose final greedy path is optimal, and AEQ's "
        'median convergence episode.',
        '',
    ]
    lines += main_table(top, ranks)
    lines += [
        '',
        f'### The chosen pair ({start:g} / {end:g}): how the runs that are not optimal fail',
        '',
    ]
    lines += outcome_table(chosen, optimal_lengths)
    lines.append('')
    lines += stability_lines(rows, check_rows, check_seeds, resamples)
    lines += [
        '## Every pair',
        '',
        '<details><summary>Optimal fraction, all pairs (sorted by the rule)</summary>',
        '',
    ]
    lines += main_table(rows, ranks)
    lines += [
        '',
        '</details>',
        '',
        '<details><summary>Converged fraction (%) / median convergence episode, all pairs and '
        'algorithms</summary>',
        '',
    ]
    lines += convergence_table(rows, ranks)
    lines += ['', '</details>', '']
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, 'w', encoding='utf-8') as out:
        out.write('\n'.join(lines))


def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    """Read the command line."""
    parser = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    parser.add_argument('--seeds', type=int, default=200,
                        help='seeds per algorithm, scene and pair (default 200)')
    parser.add_argument('--first-seed', type=int, default=1000,
                        help='first seed (default 1000, away from the reported 0..99)')
    parser.add_argument('--check-seeds', type=int, default=None,
                        help='seeds of a second, disjoint set run only to show how stable the '
                        'choice is; they follow the first set (default: as many as --seeds; '
                        '0: none)')
    parser.add_argument('--bootstrap', type=int, default=1000,
                        help='bootstrap resamples of the seeds (default 1000; 0: none)')
    parser.add_argument('--workers', type=int, default=min(2, os.cpu_count() or 1),
                        help='worker processes (default 2, or 1 on a single CPU)')
    parser.add_argument('--out', default=os.path.join('docs', 'learning_rate.md'),
                        help='markdown file to write (default docs/learning_rate.md)')
    args = parser.parse_args(argv)
    if args.check_seeds is None:
        args.check_seeds = args.seeds
    if args.seeds < 1 or args.first_seed < 0 or args.workers < 1 or args.check_seeds < 0 or \
            args.bootstrap < 0:
        parser.error('--seeds and --workers must be at least 1, --first-seed, --check-seeds '
                     'and --bootstrap at least 0')
    return args


def main(argv: Optional[List[str]] = None) -> int:
    """Run the sweep, print progress, write the page; return the exit status."""
    args = parse_args(argv)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    check_seeds = range(seeds.stop, seeds.stop + args.check_seeds)
    all_seeds = range(seeds.start, check_seeds.stop)
    command = 'python scripts/sweep_learning_rate.py' + ''.join(
        f' {arg}' for arg in (argv if argv is not None else sys.argv[1:]))
    pairs = alpha_pairs()
    tasks = [(algorithm, scene, start, end) for start, end in pairs for scene in SCENES
             for algorithm in ALGORITHMS]
    print(f'{len(pairs)} alpha pairs x {len(SCENES)} scenes x {len(ALGORITHMS)} algorithms x '
          f'{len(all_seeds)} seeds ({len(seeds)} to choose, {len(check_seeds)} to check) = '
          f'{len(tasks) * len(all_seeds)} runs, {args.workers} worker(s)', flush=True)
    fingerprint = core_fingerprint()
    began = time.perf_counter()
    # Compile (or load from numba's cache) in this process first, so that workers forked from it
    # inherit the compiled kernel and no two processes write the cache at once.
    _init_worker(all_seeds)
    print(f'kernel ready after {time.perf_counter() - began:.1f} s', flush=True)
    optimal_lengths = {scene: shortest_path_length(_GRIDS[scene]) for scene in SCENES}
    results: Dict[Task, List[RunResult]] = {}
    if args.workers == 1:
        outcomes = map(run_task, tasks)
        pool = None
    else:
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context('fork' if 'fork' in methods else None)
        pool = context.Pool(args.workers, initializer=_init_worker, initargs=(all_seeds,))
        outcomes = pool.imap_unordered(run_task, tasks)
    try:
        for done, (task, runs) in enumerate(outcomes, 1):
            results[task] = runs
            if done % 8 == 0 or done == len(tasks):
                print(f'  {done}/{len(tasks)} tasks, {time.perf_counter() - began:.0f} s '
                      f'(last: {task[0]} {task[1]} alpha {task[2]:g} -> {task[3]:g})', flush=True)
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    elapsed_s = time.perf_counter() - began
    rows = build_rows(results, pairs, range(len(seeds)), optimal_lengths)
    check_rows = (build_rows(results, pairs, range(len(seeds), len(all_seeds)), optimal_lengths)
                  if check_seeds else None)
    write_report(args.out, command, rows, check_rows, seeds, check_seeds, optimal_lengths,
                 elapsed_s, args.workers, fingerprint, args.bootstrap)
    chosen = rows[0]
    print(f'chosen: alpha_start = {chosen.pair[0]:g}, alpha_end = {chosen.pair[1]:g} '
          f'(AEQ optimal on the worse scene {_percent(chosen.aeq_min)} %); '
          f'{elapsed_s:.0f} s; wrote {args.out}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
