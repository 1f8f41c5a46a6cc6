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
The results report: the paper's experiments with statistics and pictures, then beyond them.

    report [--seeds N] [--out DIR] [--jobs J] [--no-scaling] [--no-tuning] [--no-real-maps]

Writes into DIR (default docs/results/): table.md (every table, the verdict on each claim of the
paper, the real-maps section), README.md (the pictures and the main table), results.json (every
run) and PNG figures. No ROS graph is needed. Every run is seeded, so the files repeat exactly
except for the time figures; the work is spread over J worker processes (default: one per CPU).

The modules, one concern each: variants (what is run), runs (the one run function and the
blocks of work), value_iteration (Q*), map_editing (obstacles that move), verdicts (the rules),
tables, conclusions (sentences computed from the numbers), figures, real_maps and
real_maps_figures (the section on nav2's and large generated maps), text (the two documents)
and command (the command line).
"""

from aeq_ros.report.command import main

__all__ = ['main']
