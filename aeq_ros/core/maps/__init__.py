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
The maps room: grids and their moves, searches, map files and planning grids.

Grids, the moves and their costs (the environment), the one heap and the searches,
scenes and generated maps, map files (map_server YAML and PGM, Moving AI), planning
grids and their updates, the presets' map problems, what a map, start and goal arrive
as, and the endpoints check with nav2's codes. It imports numpy and numba and, of the
core, only this room and the hall (``core.config``, ``core.files``, ...): the other
rooms build on it, never the other way.
"""
