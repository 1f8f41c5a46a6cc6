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
The console scripts of the nodes, and ``python -m aeq_ros.nodes NAME [--ros-args ...]``.

Each makes SIGINT and SIGTERM end the process with exit code 0 and no traceback before it
imports its node's module (the second or so of imports of numba, NumPy and rclpy), until the
node's entry point (``aeq_ros.nodes.entry``, or the recorder's own) takes over; a process that
has chosen its own handlers keeps them. Importing this module or the node package changes no
handler: inside pytest, Ctrl-C still ends the run with its report.
"""

import importlib
import os
import signal
import sys
from typing import List, Optional

# Each node's name (its console script's too) and the module of aeq_ros.nodes that holds it.
NODE_MODULES = {'gridmap': 'gridmap', 'learner': 'learner', 'planner': 'planner',
                'monitor': 'monitor', 'recorder': 'bag_recorder'}
NODES = tuple(NODE_MODULES)


def _stop_while_importing(signum, frame):
    # Nothing has started yet: nothing to save, nothing to say. Not an exception: raised inside
    # an import (numba's), it can come out as another one (RuntimeError from __set_name__).
    os._exit(0)


def stop_quietly_while_importing() -> None:
    """Make SIGINT and SIGTERM end the process at once, unless their handlers were changed."""
    for signum, default in ((signal.SIGINT, signal.default_int_handler),
                            (signal.SIGTERM, signal.SIG_DFL)):
        if signal.getsignal(signum) is default:
            signal.signal(signum, _stop_while_importing)


def run(name: str) -> None:
    """Run the node ``name`` (one of NODES) as its console script does."""
    stop_quietly_while_importing()
    importlib.import_module(f'aeq_ros.nodes.{NODE_MODULES[name]}').main()


def gridmap() -> None:
    """Run the gridmap node (console script ``gridmap``)."""
    run('gridmap')


def learner() -> None:
    """Run the learner node (console script ``learner``)."""
    run('learner')


def planner() -> None:
    """Run the nav2 planner node (console script ``planner``)."""
    run('planner')


def monitor() -> None:
    """Run the monitor node (console script ``monitor``)."""
    run('monitor')


def recorder() -> None:
    """Run the recorder node (console script ``recorder``)."""
    run('recorder')


def bringup() -> None:
    """Start the nodes as the console script ``bringup`` does, quiet while importing."""
    stop_quietly_while_importing()
    sys.exit(importlib.import_module('aeq_ros.bringup').main())


def main(argv: Optional[List[str]] = None) -> None:
    """``python -m aeq_ros.nodes NAME [ROS arguments]``: run the node NAME."""
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] not in NODES:
        raise SystemExit(f'usage: python -m aeq_ros.nodes {{{",".join(NODES)}}} '
                         '[--ros-args ...]')
    run(argv[0])  # rclpy reads the ROS arguments from sys.argv, after the name
