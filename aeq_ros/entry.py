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

"""The nodes' entry point in the Jazzy shape, written once: init, spin, and a clean end."""

import signal
from typing import Callable, Optional

from aeq_ros.parameters import SettingsError
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node


def spin_node(make_node: Callable[[], Node], name: str, args=None,
              on_exit: Optional[Callable[[Node], None]] = None) -> None:
    """
    Run one node until Ctrl-C, SIGTERM or a shutdown, then destroy it and shut rclpy down.

    A node that refuses its parameters (SettingsError) ends the process with status 1 and the
    reason in the log; ``on_exit`` runs on the node before it is destroyed.
    """
    rclpy.init(args=args)
    try:
        node = make_node()
    except SettingsError as error:
        rclpy.logging.get_logger(name).fatal(f'refusing to start: {error}')
        rclpy.try_shutdown()
        raise SystemExit(1)
    except (KeyboardInterrupt, ExternalShutdownException):  # stopped while starting up
        rclpy.try_shutdown()
        return
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not cut this short
        if on_exit is not None:
            on_exit(node)
        node.destroy_node()
        rclpy.try_shutdown()
