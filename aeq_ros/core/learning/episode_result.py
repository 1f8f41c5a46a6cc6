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

"""What one training episode did: the record every learner's run gives of each episode."""

from dataclasses import dataclass
from typing import Optional


@dataclass
class EpisodeResult:
    """What one training episode did, and the greedy path after it."""

    episode: int
    success: bool
    steps: int
    episode_return: float
    epsilon: float
    alpha: float
    path_length: Optional[int]
    converged: bool
    elapsed_s: float
