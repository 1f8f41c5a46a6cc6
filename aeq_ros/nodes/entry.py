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
The one entry point of every node: init, construct, spin, and a clean end on any signal.

SIGINT or SIGTERM at any moment ends a node with exit code 0 and no traceback. rclpy's own
handlers are never installed: they shut the context down from another thread at once, which
races a node still being built (``RCLError: ... context is invalid``, ``failed to create
guard_condition``) and leaves a node that is spinning no context to do its last work in (a
lifecycle node's dead bond status, a goal's result, ``wait_for_all_acked``). Here a signal is
noted by a Python handler: during start-up the node ends as soon as it is built (an exception
raised at an arbitrary point of the start-up could leave a lock held, a hang at shutdown, or
come out of an import as another exception; only a second signal, for a start-up that takes
too long, raises KeyboardInterrupt); during the spin, which wakes every SIGNAL_POLL_S to let
the handler run, the spin ends, after the node's ``stop_while_spinning`` if it has one (the
planner's goals in flight are aborted while their results can still go out). The node's
``destroy_node`` then does its last work with the context still up, and the context goes down
after it.

Once a node is built, two mistakes that would otherwise pass in silence are said: parameters it
was given but does not declare (``-p episode:=5`` for ``episodes``) are a warning naming them,
and with ``use_sim_time`` but no time on ``/clock`` a WARN on ``diagnostics`` (every second, on
the steady clock) says that the node's timers wait for it.
"""

import os
import signal
import sys
import threading
from typing import Callable, Optional

from aeq_ros.messages.diagnostics import state_array
from aeq_ros.parameters import SettingsError, undeclared_parameters
from aeq_ros.topics import publish_while_up
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidHandle, NameValidationException
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

# A node whose end hangs past this (seen now and then on a loaded machine, in DDS's teardown
# or a spin that a signal did not wake) is ended by os._exit: its own last work (checkpoint,
# summary, CSV) comes first and takes far less.
# AEQ_ROS_END_WATCHDOG_S sets another limit (a slow disk, or a test).
END_WATCHDOG_S = float(os.environ.get('AEQ_ROS_END_WATCHDOG_S') or 12.0)
CUT_SHORT_EXIT = 1  # the watchdog ended the node before its last work was done
LAST_WORK_DONE = threading.Event()  # set once destroy_node (checkpoint, summary, CSV) returned
STOPPED_BY_SHUTDOWN = (KeyboardInterrupt, ExternalShutdownException)
FAILED_BY_SHUTDOWN = (rclpy_implementation.RCLError, InvalidHandle)
# What a command line that ROS cannot parse raises: in rcl's init (``-p gamma:=[``, a missing
# --params-file, ``-r __ns:=/1abc``), or when the node is named (an invalid namespace).
# UnicodeError: an argument that is no UTF-8 text (a file name in another encoding), which rcl
# cannot take.
BAD_COMMAND_LINE = (rclpy_implementation.RCLError, rclpy_implementation.UnknownROSArgsError,
                    NameValidationException, UnicodeError)
USAGE_ERROR = 2  # as argparse exits on a command line it cannot parse
# Longest wait of the spin between two looks at the signals (Python runs its handlers only
# between bytecodes, not while rcl waits).
SIGNAL_POLL_S = 0.1


class CommandLineError(Exception):
    """A command line that ROS cannot parse; the message is rcl's reason, without its source."""

    def __init__(self, error: Exception):
        if isinstance(error, UnicodeError):
            super().__init__('an argument is not UTF-8 text, the only text ROS takes')
            return
        super().__init__(str(error).split(', at /')[0].removeprefix('failed to initialize rcl: '))


class _Signals:
    """Python-level SIGINT and SIGTERM handling across a node's life."""

    def __init__(self):
        self.received: Optional[int] = None
        self.starting = True

    def __call__(self, signum, frame) -> None:
        first = self.received is None
        self.received = self.received or signum
        if self.starting and not first:  # a start-up that takes too long: cut it short, once
            self.starting = False
            raise KeyboardInterrupt
        # Otherwise: noted; the spin ends at its next look (spin_until_signal).
        if first:
            end_within(END_WATCHDOG_S, 0)

    def install(self) -> None:
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, self)


def run_node(node_class: Callable[[], Node], args=None,
             make_executor: Callable[[], Executor] = SingleThreadedExecutor) -> int:
    """
    Run one node until a signal or its own shutdown; return the process's exit code.

    The node's ``destroy_node`` does its last work (the learner saves its checkpoint); its
    ``exit_code`` attribute, if any, is the result. A SettingsError while it is built is logged
    as fatal and gives 1; a command line ROS cannot parse gives 2 and rcl's reason, never a
    traceback. ``make_executor`` makes the executor it spins in.
    """
    signals = _Signals()
    signals.install()
    node = None
    try:
        try:
            rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
            node = node_class()
        except BAD_COMMAND_LINE as error:
            if signals.received is None:
                raise CommandLineError(error) from None
            raise
        say_start_up_mistakes(node)
        executor = make_executor()
        signals.starting = False
        if signals.received is None:  # else a signal came while the node was being built
            spin_until_signal(node, executor, signals)
    except CommandLineError as error:
        rclpy.logging.get_logger(node_class.__name__.lower()).fatal(
            f'refusing to start: ROS cannot use the command line: {error}')
        return USAGE_ERROR
    except SettingsError as error:  # a bad parameter at start-up: say why, exit non-zero
        rclpy.logging.get_logger(node_class.__name__.lower()).fatal(
            f'refusing to start: {error}')
        return 1
    except STOPPED_BY_SHUTDOWN:
        pass
    except FAILED_BY_SHUTDOWN:
        if rclpy.ok() and signals.received is None:
            raise
    except Exception:  # noqa: B902 the second signal's KeyboardInterrupt, raised inside an
        if signals.received is None:  # import, can come out as another (RuntimeError)
            raise
    finally:
        signals.starting = False  # a second signal must not cut the last work short
        end_within(END_WATCHDOG_S, getattr(node, 'exit_code', 0))
        if node is not None:
            node.destroy_node()
        LAST_WORK_DONE.set()  # what remains is DDS's teardown
        rclpy.try_shutdown()
    return getattr(node, 'exit_code', 0)


def spin_until_signal(node: Node, executor: Executor, signals: _Signals) -> None:
    """
    Spin ``node`` until a signal is noted or the context goes down.

    After a signal, a node's ``stop_while_spinning()``, if it has one, runs in the executor,
    which spins on until it has returned and what it queued has run: its last work that needs
    callbacks (a goal's result goes out through the executor).
    """
    executor.add_node(node)
    try:
        while executor.context.ok() and signals.received is None:
            executor.spin_once(timeout_sec=SIGNAL_POLL_S)
        stop = getattr(node, 'stop_while_spinning', None)
        if stop is not None and executor.context.ok():
            spin_until_done(executor, executor.create_task(stop))
            # Tasks run in the order they were made: the callbacks the stop queued come first.
            spin_until_done(executor, executor.create_task(lambda: None))
    finally:
        executor.remove_node(node)


def spin_until_done(executor: Executor, task) -> None:
    """Spin until ``task`` is done or the context goes down (the watchdog bounds the wait)."""
    while executor.context.ok() and not task.done():
        executor.spin_once(timeout_sec=SIGNAL_POLL_S)


def end_within(seconds: float, code: int) -> None:
    """
    End the process with ``code`` if it is still running ``seconds`` from now.

    Before the node's last work is done (LAST_WORK_DONE), that end cuts it short: it is said on
    stderr and the code is non-zero (CUT_SHORT_EXIT unless ``code`` is). A checkpoint being
    written then stays whole or absent: only its temporary is left, named in the lock file,
    and the next learner on the path removes it.
    """
    def end() -> None:
        if LAST_WORK_DONE.is_set():
            os._exit(code)
        os.write(2, f'[FATAL] [{os.path.basename(sys.argv[0])}]: ended by the shutdown '
                    f'watchdog: the end took more than {seconds:g} s and its last work '
                    '(checkpoint, summary, CSV) was cut short\n'.encode())
        os._exit(code or CUT_SHORT_EXIT)
    watchdog = threading.Timer(seconds, end)
    watchdog.daemon = True  # a process that ends in time does not wait for it
    watchdog.start()


def say_start_up_mistakes(node: Node) -> None:
    """Warn about undeclared parameters; watch for a /clock that never comes."""
    ignored = undeclared_parameters(node)
    if ignored:
        node.get_logger().warn(
            f'ignoring parameters this node does not have: {", ".join(ignored)} (mistyped? '
            f'`ros2 param list {node.get_fully_qualified_name()}` lists those it has)')
    if not node.get_parameter('use_sim_time').value:
        return
    publisher = node.create_publisher(DiagnosticArray, 'diagnostics', 10)
    message = ('waiting for /clock: use_sim_time is true and no time has come on /clock; the '
               'timers of this node (training, restarts, its state) run on that clock')

    def check_clock() -> None:
        if node.get_clock().now().nanoseconds:
            return watch.cancel()  # the time has come
        node.get_logger().warn(message, once=True)
        publish_while_up(node, publisher, state_array(
            node.get_name(), DiagnosticStatus.WARN, message, {},
            Clock(clock_type=ClockType.SYSTEM_TIME).now().to_msg()))

    watch = node.create_timer(1.0, check_clock, clock=Clock(clock_type=ClockType.STEADY_TIME))


def main_of(node_class: Callable[[], Node],
            make_executor: Callable[[], Executor] = SingleThreadedExecutor) -> Callable[..., None]:
    """Return the ``main(args=None)`` of a node's module, as the console scripts call it."""
    def main(args=None) -> None:
        code = run_node(node_class, args, make_executor)
        if code:
            raise SystemExit(code)
    return main
