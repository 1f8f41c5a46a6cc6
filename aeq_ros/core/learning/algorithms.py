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
The learning algorithms, one registry entry each: the one seam a new algorithm goes through.

The settings (choices, default schedules), the Trainer (which arrays it allocates, which kernel
it drives, the initial values), the session (warm starts), checkpoints (which learners resume)
and the views (which cells count as learned) read what they need from the entry; none of them
names an algorithm. docs/layout.md says how to add one.
"""

from dataclasses import dataclass
from enum import IntEnum
import importlib
from typing import Any, Callable, Dict, List, Optional, Tuple

from aeq_ros.core.learning.learned_state import PairsState, SearchState, SweepState, TableState


class Algorithm(IntEnum):
    """The learning algorithms; the parameter is the lower-case name."""

    AEQ = 0
    QLEARNING = 1
    SARSA = 2
    DYNA_AEQ = 3
    PRIORITIZED_SWEEPING = 4
    GO_EXPLORE = 5
    GOAL_TREE = 6

    @property
    def label(self) -> str:
        """Return the name a parameter or a command line uses."""
        return self.name.lower()


class Rule(IntEnum):
    """The update rules of the episodes kernel (``updates``); the kernel reads int()."""

    Q_LEARNING = 0  # eq. 1: bootstrap on the best value of the next state
    ON_POLICY = 1  # bootstrap on the action taken next
    SWEEPING = 2  # a full backup through a model of tried moves, then a sweep (``sweeping``)


# Which training loop runs an algorithm, and the class that drives it (module, class): imported
# when a run is made, so that reading the settings compiles nothing.
KERNEL_EPISODES = 'episodes'  # kernel.train_chunk: episodes from the start (the paper's)
KERNEL_RETURNS = 'returns'  # go_explore.explore_chunk: returns to reached cells
# goal_tree.GoalTree: costs-to-goal kept across requests
KERNEL_TREE = 'tree'
TRAINERS = {KERNEL_EPISODES: ('aeq_ros.core.learning.trainer', 'Trainer'),
            KERNEL_RETURNS: ('aeq_ros.core.learning.go_explore_trainer', 'ExploreTrainer'),
            KERNEL_TREE: ('aeq_ros.core.learning.tree_trainer', 'TreeTrainer')}


def no_problems(config: Any) -> List[str]:
    """Refuse nothing beyond what every algorithm refuses (``LearnerConfig.problems``)."""
    return []


def _needs_gamma_inside(config: Any) -> List[str]:
    """Optimistic values need a discount strictly between 0 and 1 (prioritized sweeping)."""
    if 0.0 < config.gamma < 1.0:
        return []
    return [f'{config.algorithm} needs gamma above 0 and below 1, got {config.gamma}: at 0 no '
            'value reaches back from the goal, at 1 its optimistic values never fall, and it '
            'never finds a path']


@dataclass(frozen=True)
class AlgorithmSpec:
    """What the rest of the project needs to know of one algorithm."""

    algorithm: Algorithm
    schedule: str  # its own exploration schedule (READING 7)
    kernel: str = KERNEL_EPISODES  # its training loop (``TRAINERS``)
    rule: Rule = Rule.Q_LEARNING  # the episodes kernel's update after each real step
    # What it learns, one array a field (``learned_state``); None: a lasting learner's state,
    # which its session keeps (``lasting``), not its run.
    state: Optional[type] = TableState
    optimistic: bool = False  # starts from obstacle-free values, not q_init
    warm_startable: bool = True  # a new map of the same shape may start from the old values
    resumable: bool = True  # a run resumes from a checkpoint
    stops_when_certain: bool = False  # ends once its path is certain to be shortest
    lasting: bool = False  # what it learned of a map and goal outlives the run (TreeMemory)
    costs: bool = False  # plans 8-connected and on inflation costs when asked (issue 16)
    # Its refusals beyond every algorithm's, one sentence each (config: a LearnerConfig).
    problems: Callable[[Any], List[str]] = no_problems
    planning_steps: str = ''  # what the planning_steps setting means for it ('' nothing)
    paper: bool = False  # one of the paper's learners: what `experiment` compares by default

    def __post_init__(self):
        """Refuse an entry whose flags need arrays it does not keep."""
        # The tree kernel's certainty is its tree's (costs-to-goal it has proved), not a model's.
        if self.stops_when_certain and not self.model and self.kernel != KERNEL_TREE:
            raise ValueError(f'{self.name}: certainty is read from a model of tried moves')
        if self.rule == Rule.SWEEPING and not (self.model and self.heap):
            raise ValueError(f'{self.name}: the sweeping rule needs a model and a heap')
        if self.kernel not in TRAINERS:
            raise ValueError(f'{self.name}: no training loop is called {self.kernel!r}')
        if (self.state is None) != self.lasting:
            raise ValueError(f'{self.name}: a run keeps a state unless its session does')

    def _keeps(self, field: str) -> bool:
        return self.state is not None and field in self.state._fields

    @property
    def model(self) -> bool:
        """Whether it keeps a model of the moves it tried (model_next, ...)."""
        return self._keeps('model_terminal')

    @property
    def pairs(self) -> bool:
        """Whether it draws remembered pairs for planning updates (Dyna)."""
        return self._keeps('seen_pairs')

    @property
    def heap(self) -> bool:
        """Whether it keeps a priority queue over the cells."""
        return self._keeps('heap')

    @property
    def search(self) -> bool:
        """Whether it keeps a known cost and a predecessor per reached cell."""
        return self._keeps('cost_to_come')

    def trainer_class(self) -> type:
        """Return the class that runs it (importing its loop, which compiles on first use)."""
        module, name = TRAINERS[self.kernel]
        return getattr(importlib.import_module(module), name)

    @property
    def name(self) -> str:
        """Return the parameter's value for this algorithm."""
        return self.algorithm.label

    @property
    def state_fields(self) -> Tuple[str, ...]:
        """Return the arrays that hold what it learned (a checkpoint's), its state's fields."""
        return () if self.state is None else self.state._fields


REGISTRY: Dict[str, AlgorithmSpec] = {spec.name: spec for spec in (
    AlgorithmSpec(Algorithm.AEQ, 'aeq', paper=True),
    AlgorithmSpec(Algorithm.QLEARNING, 'linear', paper=True),
    AlgorithmSpec(Algorithm.SARSA, 'linear', rule=Rule.ON_POLICY, paper=True),
    AlgorithmSpec(Algorithm.DYNA_AEQ, 'aeq', state=PairsState,
                  planning_steps='simulated updates from remembered transitions after each '
                                 'real step'),
    # Explores through its optimistic values alone; its values come with a model of the old map,
    # so a new map restarts it cold.
    AlgorithmSpec(Algorithm.PRIORITIZED_SWEEPING, 'greedy', rule=Rule.SWEEPING,
                  state=SweepState, optimistic=True, warm_startable=False, stops_when_certain=True,
                  problems=_needs_gamma_inside,
                  planning_steps='states backed up after each real step, 0 until no value '
                                 'changes'),
    # A run takes about as long as a classical search: it starts over rather than resume.
    AlgorithmSpec(Algorithm.GO_EXPLORE, 'greedy', kernel=KERNEL_RETURNS, state=SearchState,
                  warm_startable=False, resumable=False,
                  stops_when_certain=True, costs=True),
    # Its certain costs-to-goal outlive a request: kept per map and goal, repaired on a change.
    AlgorithmSpec(Algorithm.GOAL_TREE, 'greedy', kernel=KERNEL_TREE, state=None, lasting=True,
                  warm_startable=False, resumable=False, stops_when_certain=True, costs=True),
)}
ALGORITHMS: Tuple[str, ...] = tuple(REGISTRY)


PAPER_ALGORITHMS: Tuple[str, ...] = tuple(name for name, spec in REGISTRY.items() if spec.paper)


def spec_of(name: str) -> AlgorithmSpec:
    """Return the registry entry of an algorithm's parameter value (KeyError if unknown)."""
    return REGISTRY[name]


def names_where(flag: str) -> str:
    """Return the algorithms whose entry has ``flag`` set, as words ('a, b and c')."""
    names = [name for name, spec in REGISTRY.items() if getattr(spec, flag)]
    return ' and '.join([', '.join(names[:-1]), names[-1]] if len(names) > 1 else names)
