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
What the report runs: the algorithms with their settings (variants), the scenes and the maps.

Every table and figure of the report names its rows by these variants, in the orders fixed here,
so that two runs of the report write the same rows in the same order.
"""

from dataclasses import dataclass
from typing import Any, Dict, List, Optional

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.maps.grid import Grid

SCENES = ('scene1', 'scene2')
# Table 1 of the paper: average computing time in seconds (Windows 7, Python 3.6, i5-4200U).
PAPER_TABLE1 = {'scene1': {'qlearning': 13.98, 'sarsa': 13.86, 'aeq': 13.08},
                'scene2': {'qlearning': 14.20, 'sarsa': 13.72, 'aeq': 12.53}}
PAPER_PATHS = {'scene1': 'AEQ and Q-learning 22 steps, SARSA 24',
               'scene2': 'all three 23 steps, AEQ with fewer turns'}
TUNING_SEEDS = range(1000, 1200)  # never the reported seeds 0..N-1
MAIN_WINDOW = 10  # episodes in the windowed success rate of the learning curves


@dataclass(frozen=True)
class Variant:
    """An algorithm with settings: what one row of a table reports."""

    name: str
    label: str
    overrides: Dict[str, Any]
    scale_stages: bool = True  # T1 = T2 = T3 = episodes / 3 when the budget is scaled
    note: str = ''

    def config(self, seed: int, episodes: Optional[int] = None) -> LearnerConfig:
        """Return the LearnerConfig of one run; ``episodes`` scales the budget (and stages)."""
        settings = dict(self.overrides)
        if episodes is not None and episodes != LearnerConfig.episodes:
            settings['episodes'] = episodes
            if self.scale_stages:
                third = max(1, episodes // 3)
                settings.update(T1=third, T2=third, T3=third)
        return LearnerConfig(seed=seed, **settings)

    def settings_text(self) -> str:
        """Say how this variant differs from the defaults."""
        return self.note or ', '.join(f'{key} {value}' for key, value in self.overrides.items()
                                      if key != 'algorithm') or 'the defaults'


# Chosen by the tuning sweep's rule on seeds 1000..1199 (table.md, "Tuning"; the report checks
# that its own sweep still picks it).
FAST = {'planning_steps': 2, 'q_init': 0.75, 'T1': 1, 'T2': 1, 'T3': 1}
SHORT_STAGES = {'T1': 2, 'T2': 2, 'T3': 2}
VARIANTS = {variant.name: variant for variant in (
    Variant('aeq', 'AEQ', {'algorithm': 'aeq'}),
    Variant('qlearning', 'Q-learning', {'algorithm': 'qlearning'}),
    Variant('sarsa', 'SARSA', {'algorithm': 'sarsa'}),
    Variant('dyna_aeq', 'Dyna-AEQ (defaults)', {'algorithm': 'dyna_aeq'},
            note='planning_steps 10, q_init 0, T1 = T2 = T3 = 100'),
    Variant('dyna_fast', 'Dyna-AEQ fast', dict(algorithm='dyna_aeq', **FAST),
            scale_stages=False, note=f'planning_steps {FAST["planning_steps"]}, q_init '
            f'{FAST["q_init"]}, T1 = T2 = T3 = {FAST["T1"]}'),
    Variant('aeq_optimistic', f'AEQ, q_init {FAST["q_init"]}, T {FAST["T1"]} (no planning)',
            {'algorithm': 'aeq', 'q_init': FAST['q_init'], 'T1': FAST['T1'],
             'T2': FAST['T2'], 'T3': FAST['T3']}, scale_stages=False,
            note='ablation of Dyna-AEQ fast: the same without planning'),
    # q_init = 2 = 0.2 / (1 - gamma) bounds every return of eq. 6 (READING 5) from above, so
    # every untried action looks at least as good as it can be; alpha 1 because moves are
    # deterministic, so the remembered transition is exact.
    Variant('dyna_admissible', 'Dyna-AEQ admissible',
            dict(algorithm='dyna_aeq', planning_steps=10, q_init=2.0, alpha_start=1.0,
                 alpha_end=1.0, **SHORT_STAGES), scale_stages=False,
            note='planning_steps 10, q_init 2 (the bound 0.2 / (1 - gamma)), alpha 1, '
                 'T1 = T2 = T3 = 2'),
    Variant('dyna_admissible_g99', 'Dyna-AEQ admissible, gamma 0.99',
            dict(algorithm='dyna_aeq', planning_steps=10, q_init=20.0, alpha_start=1.0,
                 alpha_end=1.0, gamma=0.99, **SHORT_STAGES), scale_stages=False,
            note='as Dyna-AEQ admissible with gamma 0.99 and q_init 20 = 0.2 / (1 - 0.99)'),
)}
MAIN_VARIANTS = ('aeq', 'qlearning', 'sarsa', 'dyna_aeq', 'dyna_fast', 'aeq_optimistic',
                 'dyna_admissible')
PAPER_VARIANTS = ('aeq', 'qlearning', 'sarsa')
AIM_VARIANTS = ('dyna_aeq', 'dyna_fast', 'aeq_optimistic', 'dyna_admissible')
CURVE_VARIANTS = ('aeq', 'qlearning', 'sarsa', 'dyna_aeq', 'dyna_fast', 'dyna_admissible')
PATH_VARIANTS = ('qlearning', 'sarsa', 'aeq', 'dyna_aeq', 'dyna_fast', 'dyna_admissible')
SCALING_VARIANTS = ('aeq', 'qlearning', 'sarsa', 'dyna_aeq', 'dyna_fast', 'dyna_admissible',
                    'dyna_admissible_g99')

SCALING_SIZES = (12, 25, 50, 100)
SCALING_KINDS = ('random', 'maze')
# Learner seeds per size: fewer on large maps, for the time budget.
SCALING_SEEDS = {'random': (20, 20, 10, 4), 'maze': (20, 20, 5, 3)}
SCALING_MAP_SEED = 1
ENV_STEPS_PER_CELL = 600  # a scaling run also stops after 600 * cells environment steps

RECONVERGENCE_VARIANTS = ('aeq', 'dyna_fast')
RECONVERGENCE_RANDOM = 'random:12x12:0.2:1'
RECONVERGENCE_MAPS = ('scene1', RECONVERGENCE_RANDOM)
STARTS = ('cold', 'warm', 'warm_greedy')
START_LABELS = {'cold': 'cold (from q_init)', 'warm': 'warm (schedule from episode 0)',
                'warm_greedy': 'warm, greedy (constant epsilon 0.9)'}
# The warm start that keeps exploiting: a constant schedule, greedy with probability 0.9.
WARM_GREEDY = {'schedule': 'constant', 'epsilon': 0.9}

TUNED = 'dyna_aeq'  # the learner the tuning section tunes, over the settings below
TUNING_PLANNING = (0, 1, 2, 5)  # 0 is AEQ with an optimistic start: shown, never picked
TUNING_Q_INIT = (0.5, 0.75, 1.0)
TUNING_STAGES = (1, 2)


def scaling_specs() -> List[str]:
    """Return the scaling maps: random at density 0.2 and mazes, from 12 x 12 to 100 x 100."""
    return [f'random:{size}x{size}:0.2:{SCALING_MAP_SEED}' if kind == 'random'
            else f'maze:{size}x{size}:{SCALING_MAP_SEED}'
            for kind in SCALING_KINDS for size in SCALING_SIZES]


def spec_size(spec: str) -> str:
    """Return the size part of a generated map's spec, ``WxH`` (columns x rows)."""
    return spec.split(':')[1]


def spec_cells(spec: str) -> int:
    """Return the number of cells of a generated map, from its spec."""
    width, height = spec_size(spec).split('x')
    return int(width) * int(height)


def scaling_seed_count(spec: str) -> int:
    """Return how many learner seeds the scaling runs use on this map."""
    size = int(spec_size(spec).split('x')[0])
    return SCALING_SEEDS[spec.split(':')[0]][SCALING_SIZES.index(size)]


def scaling_episodes(grid: Grid) -> int:
    """Return the scaling budget: 300 episodes per 144 cells (the paper's 300 on 12 x 12)."""
    return int(round(LearnerConfig.episodes * grid.rows * grid.cols / 144))
