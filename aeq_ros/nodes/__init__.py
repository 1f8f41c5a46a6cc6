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

Importing this package (as ``python -m aeq_ros.nodes.NAME`` and the console scripts do, before
the second or so of imports of numba, NumPy and rclpy) makes SIGINT and SIGTERM end the process
with exit code 0 and no traceback until a node's entry point (``aeq_ros.nodes.entry``) takes
over; a process that has chosen its own handlers keeps them.
"""

import os
import signal


def _stop_while_importing(signum, frame):
    # Nothing has started yet: nothing to save, nothing to say. Not an exception: raised inside
    # an import (numba's), it can come out as another one (RuntimeError from __set_name__).
    os._exit(0)


for _signum, _default in ((signal.SIGINT, signal.default_int_handler),
                          (signal.SIGTERM, signal.SIG_DFL)):
    if signal.getsignal(_signum) is _default:
        signal.signal(_signum, _stop_while_importing)
