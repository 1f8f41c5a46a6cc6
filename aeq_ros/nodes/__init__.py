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
The ROS 2 nodes: thin wiring of parameters, topics and timers around the core.

Start one with its console script (``ros2 run aeq_ros gridmap``) or ``python -m aeq_ros.nodes
NAME``; both end quietly on a signal during start-up (``aeq_ros.nodes.console``). Importing the
package sets no signal handler. Every node takes ``Node``'s keyword arguments (``context``,
``parameter_overrides``, ``namespace``), so tests build them in-process.
"""
