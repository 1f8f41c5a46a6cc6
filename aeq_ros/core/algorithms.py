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
from typing import Dict, Tuple


class Algorithm(IntEnum):
    """The learning algorithms; the parameter is the lower-case name, the kernels use int()."""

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


# Which training loop runs an algorithm.
KERNEL_EPISODES = 'episodes'  # kernel.train_chunk: episodes from the start (the paper's)
KERNEL_RETURNS = 'returns'  # go_explore.explore_chunk: returns to reached cells
# goal_tree.GoalTree: costs-to-goal kept across requests (tree_trainer.TreeTrainer runs it)
KERNEL_TREE = 'tree'


@dataclass(frozen=True)
class AlgorithmSpec:
    """What the rest of the project needs to know of one algorithm."""

    algorithm: Algorithm
    schedule: str  # its own exploration schedule (READING 7)
    kernel: str = KERNEL_EPISODES
    model: bool = False  # keeps a model of the moves it tried (model_next, ...)
    pairs: bool = False  # draws remembered pairs for planning updates (Dyna)
    heap: bool = False  # keeps a priority queue over the cells
    optimistic: bool = False  # starts from obstacle-free values, not q_init
    search: bool = False  # keeps a known cost and a predecessor per reached cell
    warm_startable: bool = True  # a new map of the same shape may start from the old values
    resumable: bool = True  # a run resumes from a checkpoint
    stops_when_certain: bool = False  # ends once its path is certain to be shortest
    costs: bool = False  # plans 8-connected and on inflation costs when asked (issue 16)

    @property
    def name(self) -> str:
        """Return the parameter's value for this algorithm."""
        return self.algorithm.label


REGISTRY: Dict[str, AlgorithmSpec] = {spec.name: spec for spec in (
    AlgorithmSpec(Algorithm.AEQ, 'aeq'),
    AlgorithmSpec(Algorithm.QLEARNING, 'linear'),
    AlgorithmSpec(Algorithm.SARSA, 'linear'),
    AlgorithmSpec(Algorithm.DYNA_AEQ, 'aeq', model=True, pairs=True),
    # Explores through its optimistic values alone; its values come with a model of the old map,
    # so a new map restarts it cold.
    AlgorithmSpec(Algorithm.PRIORITIZED_SWEEPING, 'greedy', model=True, heap=True,
                  optimistic=True, warm_startable=False, stops_when_certain=True),
    # A run takes about as long as a classical search: it starts over rather than resume.
    AlgorithmSpec(Algorithm.GO_EXPLORE, 'greedy', kernel=KERNEL_RETURNS, model=True, heap=True,
                  search=True, warm_startable=False, resumable=False,
                  stops_when_certain=True, costs=True),
    # Its certain costs-to-goal outlive a request: kept per map and goal, repaired on a change.
    AlgorithmSpec(Algorithm.GOAL_TREE, 'greedy', kernel=KERNEL_TREE, warm_startable=False,
                  resumable=False, stops_when_certain=True, costs=True),
)}
ALGORITHMS: Tuple[str, ...] = tuple(REGISTRY)


def spec_of(name: str) -> AlgorithmSpec:
    """Return the registry entry of an algorithm's parameter value (KeyError if unknown)."""
    return REGISTRY[name]
