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
Benchmark sets of the project's own maps, written in the Moving AI format.

Each generator spec (``random:``, ``maze:``, ``office:``, ``aisles:``) becomes a ``.map`` and a
``.scen`` of start/goal pairs drawn by a seeded numpy Generator among the free cells (up to
GOALS_PER_START goals a start, among the cells it reaches), each with its octile optimal length
(the project's least-cost search on 8 moves) and, as the benchmark does, bucket = optimal
length // 4. Used by the report's benchmark section and the benchmark
script; a researcher runs the same sweep on the published files.
"""

import os
import re
from typing import List, Sequence

from aeq_ros.core.maps.generators import generate
from aeq_ros.core.maps.movingai import write_map, write_scen
from aeq_ros.core.maps.search import least_costs_from
import numpy as np

BUCKET_WIDTH = 4  # the benchmark's: a bucket holds optimal lengths [4 b, 4 b + 4)
# Goals drawn per start: one search from the start gives the optimum of every goal.
GOALS_PER_START = 20
MAX_STARTS_PER_SCENARIO = 5


def file_stem(spec: str) -> str:
    """Return a spec's file name, no suffix: ``random:64x64:0.2:1`` -> ``random_64x64_0.2_1``."""
    return re.sub(r'[^A-Za-z0-9.]+', '_', spec)


def write_set(folder: str, specs: Sequence[str], scenarios: int, seed: int) -> List[str]:
    """Write each spec's .map and .scen (``scenarios`` pairs each) in ``folder``; their .scen."""
    os.makedirs(folder, exist_ok=True)
    rng = np.random.default_rng(seed)
    written = []
    for spec in specs:
        blocked = generate(spec).blocked
        free = np.argwhere(~blocked)
        pairs = []
        for _ in range(scenarios * MAX_STARTS_PER_SCENARIO):
            if len(pairs) >= scenarios:
                break
            start = tuple(int(value) for value in free[rng.integers(len(free))])
            costs = least_costs_from(blocked, start, 8)
            reached = np.argwhere(np.isfinite(costs) & (costs > 0))
            count = min(GOALS_PER_START, scenarios - len(pairs), len(reached))
            for index in rng.choice(len(reached), size=count, replace=False):
                goal = (int(reached[index][0]), int(reached[index][1]))
                pairs.append((int(costs[goal] // BUCKET_WIDTH), start, goal, float(costs[goal])))
        pairs.sort(key=lambda pair: pair[0])  # the benchmark's files go bucket by bucket
        stem = file_stem(spec)
        write_map(os.path.join(folder, stem + '.map'), blocked)
        write_scen(os.path.join(folder, stem + '.scen'), stem + '.map', blocked.shape, pairs)
        written.append(os.path.join(folder, stem + '.scen'))
    return written
