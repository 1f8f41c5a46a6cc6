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
The learning room: the algorithms' registry, the kernel and the learners.

The registry (``algorithms``), the update rules and the compiled kernel, the learners
(``trainer.Trainer`` and the loops of the learners that have their own), their runs, paths
and values, and numba's cache folder (``compiled_cache``). It imports ``maps`` and the
hall's ``core.config``, never ``serving`` or ``storage``.
"""
