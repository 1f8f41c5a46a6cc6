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

"""The report's figures: maps with learned paths, learning curves, schedules, scaling."""

import os
from typing import List, Optional

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.schedules import aeq_epsilon, linear_epsilon
from aeq_ros.core.maps.grid import Cell, Grid
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.report.variants import (CURVE_VARIANTS, MAIN_WINDOW, PATH_VARIANTS, SCALING_KINDS,
                                     SCALING_MAP_SEED, SCALING_SIZES, scaling_specs,
                                     SCALING_VARIANTS, SCENES, spec_size, VARIANTS)
from matplotlib.figure import Figure
import numpy as np

COLOURS = {'aeq': '#d62728', 'qlearning': '#1f77b4', 'sarsa': '#2ca02c', 'dyna_aeq': '#9467bd',
           'dyna_fast': '#ff7f0e', 'aeq_optimistic': '#8c564b', 'dyna_admissible': '#17becf',
           'dyna_admissible_g99': '#e377c2'}
DPI = 90


def draw_map(axes, grid: Grid, path: Optional[List[Cell]], title: str,
             colour: str = '#d62728') -> None:
    """Draw a map as the paper's figures do: gray obstacles, green start, yellow goal."""
    image = np.ones((grid.rows, grid.cols, 3))
    image[grid.blocked] = (0.55, 0.55, 0.55)
    image[grid.start] = (0.2, 0.7, 0.2)
    image[grid.goal] = (1.0, 0.85, 0.0)
    axes.imshow(image, interpolation='nearest')
    if grid.rows <= 30 and grid.cols <= 30:
        axes.set_xticks(np.arange(-0.5, grid.cols, 1), minor=True)
        axes.set_yticks(np.arange(-0.5, grid.rows, 1), minor=True)
        axes.grid(which='minor', color='#cccccc', linewidth=0.5)
    axes.tick_params(which='both', length=0, labelbottom=False, labelleft=False)
    if path:
        axes.plot([cell[1] for cell in path], [cell[0] for cell in path], color=colour,
                  linewidth=2, marker='o' if len(path) < 60 else None, markersize=3)
    axes.set_title(title, fontsize=9)


def figure_paths(rows, scene: str, out: str) -> str:
    """Each algorithm's learned path on a scene (seed 0 of the report), one panel each."""
    grid = load_scene(scene)
    figure = Figure(figsize=(11, 7.5))
    for index, name in enumerate(PATH_VARIANTS):
        axes = figure.add_subplot(2, 3, index + 1)
        run = rows[scene][name].runs[0]
        path = None if run['path'] is None else [tuple(cell) for cell in run['path']]
        words = 'no path to the goal' if path is None else \
            f'{run["path_length"]} moves, {run["turns"]} turns'
        draw_map(axes, grid, path, f'{VARIANTS[name].label}, seed {run["seed"]}: {words}',
                 COLOURS[name])
    figure.suptitle(f'{scene} (a reconstruction, READING 10): the greedy path after '
                    f'{LearnerConfig.episodes} episodes; green start, yellow goal, gray obstacles')
    figure.tight_layout()
    name = f'paths_{scene}.png'
    figure.savefig(os.path.join(out, name), dpi=DPI)
    return name


def _band(axes, values: np.ndarray, colour: str, label: str) -> None:
    episodes = np.arange(values.shape[1])
    low, mid, high = np.quantile(values, [0.25, 0.5, 0.75], axis=0)
    axes.plot(episodes, mid, color=colour, label=label, linewidth=1.3)
    axes.fill_between(episodes, low, high, color=colour, alpha=0.18, linewidth=0)


def figure_curves(rows, scene: str, out: str) -> str:
    """Windowed success rate and steps per episode: median and inter-quartile band."""
    figure = Figure(figsize=(11, 7))
    top = figure.add_subplot(2, 1, 1)
    bottom = figure.add_subplot(2, 1, 2)
    kernel = np.ones(MAIN_WINDOW)
    for name in CURVE_VARIANTS:
        row = rows[scene][name]
        success = row.extra['success'].astype(np.float64)
        # Trailing window of up to 10 episodes, the current one included.
        sums = np.apply_along_axis(lambda s: np.convolve(s, kernel)[:s.size], 1, success)
        counts = np.minimum(np.arange(1, success.shape[1] + 1), MAIN_WINDOW)
        _band(top, sums / counts, COLOURS[name], VARIANTS[name].label)
        _band(bottom, row.extra['steps'].astype(np.float64), COLOURS[name],
              VARIANTS[name].label)
    top.set_ylabel(f'success rate, last {MAIN_WINDOW} episodes')
    top.set_ylim(-0.02, 1.02)
    top.legend(fontsize=8, loc='lower right')
    bottom.set_ylabel('steps per episode')
    bottom.set_xlabel('episode')
    top.set_title(f'{scene}: median over {rows[scene]["aeq"].n} seeds, band from the first to '
                  f'the third quartile')
    figure.tight_layout()
    name = f'curves_{scene}.png'
    figure.savefig(os.path.join(out, name), dpi=DPI)
    return name


def figure_schedules(rows, out: str) -> str:
    """Draw AEQ's three stages for a few sRate scenarios, the linear baseline, and the runs."""
    config = LearnerConfig()
    episodes = np.arange(config.episodes)
    figure = Figure(figsize=(11, 4.2))
    left = figure.add_subplot(1, 2, 1)
    for rate, style in ((0.0, ':'), (0.3, '--'), (1.0, '-')):
        values = [aeq_epsilon(int(i), rate, config.T1, config.T2, config.T3, config.step1,
                              config.step2, config.step3, config.rate) for i in episodes]
        left.plot(episodes, values, style, color=COLOURS['aeq'],
                  label=f'AEQ, sRate held at {rate:g}')
    left.plot(episodes, [linear_epsilon(int(i), config.episodes) for i in episodes],
              color=COLOURS['qlearning'], label='linear (Q-learning, SARSA)')
    for edge in (config.T1, config.T1 + config.T2):
        left.axvline(edge, color='#999999', linewidth=0.8)
    left.set_xlabel('episode')
    left.set_ylabel('epsilon (probability of the greedy action)')
    left.set_title('the schedules (READING 1, 2, 7); rate = 0.4', fontsize=10)
    left.legend(fontsize=8)
    right = figure.add_subplot(1, 2, 2)
    for scene, style in zip(SCENES, ('-', '--')):
        for name in ('aeq', 'dyna_fast'):
            values = rows[scene][name].extra['epsilon']
            right.plot(episodes, np.median(values, axis=0), style, color=COLOURS[name],
                       label=f'{VARIANTS[name].label}, {scene}')
    right.set_xlabel('episode')
    right.set_title('epsilon in the runs (median over seeds)', fontsize=10)
    right.legend(fontsize=8)
    figure.tight_layout()
    name = 'schedules.png'
    figure.savefig(os.path.join(out, name), dpi=DPI)
    return name


def figure_scaling(rows, out: str) -> str:
    """Share of seeds ending optimal, and median episodes to convergence, against map size."""
    figure = Figure(figsize=(11, 7))
    for column, kind in enumerate(SCALING_KINDS):
        specs = [spec for spec in scaling_specs() if spec in rows and spec.startswith(kind)]
        sizes = [spec_size(spec) for spec in specs]
        where = list(range(len(sizes)))
        top = figure.add_subplot(2, 2, column + 1)
        bottom = figure.add_subplot(2, 2, column + 3)
        for name in SCALING_VARIANTS:
            shares = [rows[spec][name].optimal / rows[spec][name].n for spec in specs]
            medians = [rows[spec][name].median_episodes() for spec in specs]
            top.plot(where, shares, marker='o', color=COLOURS[name], label=VARIANTS[name].label)
            points = [(x, m) for x, m in zip(where, medians) if m is not None]
            if points:
                bottom.plot(*zip(*points), marker='o', color=COLOURS[name])
        bottom.set_yscale('log')
        for axes in (top, bottom):
            axes.set_xticks(where)
            axes.set_xticklabels(sizes)
        top.set_ylim(-0.03, 1.03)
        top.set_title(f'{kind} maps: share of seeds ending on a shortest path', fontsize=10)
        bottom.set_title('median episodes to convergence (converged runs)', fontsize=10)
        bottom.set_xlabel('map size (columns x rows)')
        if column == 0:
            top.legend(fontsize=7)
    figure.tight_layout()
    name = 'scaling.png'
    figure.savefig(os.path.join(out, name), dpi=DPI)
    return name


def figure_generated(scale_rows, out: str) -> str:
    """Draw the large generated maps with the best algorithm's path (seed 0)."""
    large, medium = SCALING_SIZES[-1], SCALING_SIZES[1]
    specs = [spec for spec in (f'random:{large}x{large}:0.2:{SCALING_MAP_SEED}',
                               f'maze:{medium}x{medium}:{SCALING_MAP_SEED}',
                               f'maze:{large}x{large}:{SCALING_MAP_SEED}') if spec in scale_rows]
    figure = Figure(figsize=(12, 4.8))
    for index, spec in enumerate(specs):
        axes = figure.add_subplot(1, len(specs), index + 1)
        grid = load_scene(spec)
        preference = ('dyna_admissible', 'dyna_admissible_g99', 'dyna_fast', 'sarsa',
                      'qlearning', 'aeq', 'dyna_aeq')
        best = max(preference, key=lambda name: (scale_rows[spec][name].optimal,
                                                 -preference.index(name)))
        run = scale_rows[spec][best].runs[0]
        path = None if run['path'] is None else [tuple(cell) for cell in run['path']]
        words = 'no path to the goal' if path is None else f'{run["path_length"]} moves'
        draw_map(axes, grid, path, f'{spec} (shortest path {shortest_path_length(grid)})\n'
                 f'{VARIANTS[best].label}, seed 0: {words}', COLOURS[best])
    figure.tight_layout(rect=(0, 0, 1, 0.97))
    name = 'generated_maps.png'
    figure.savefig(os.path.join(out, name), dpi=DPI)
    return name
