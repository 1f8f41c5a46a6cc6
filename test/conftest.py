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
Shared fixtures: the network rule, the layers, node processes, nodes in-process, little grids.

Importing this file claims a free ROS domain for the whole test session and keeps discovery on
localhost, before anything initialises ROS, so that no test can forget it.

The folder of a test is its layer, and its marker (``-m unit`` and so on):

- ``unit/``: no processes, no spin: the core, messages, parameters, the session, the
  commands through ``main(argv)``; ``make test-fast`` runs it.
- ``node/``: nodes built in this process (``graph``: one context, one executor), for their
  logic: refusals, error codes, parameters refused at run time.
- ``system/``: what is about processes: signals, bringup, bags, two hosts, ``make run``,
  colcon, compiled against plain Python.
- the lint tests at this folder's top, where ament_python's template puts them: ``linter``.
"""

import importlib
import os
import signal
import subprocess
import sys
import time
from types import SimpleNamespace

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.rosenv import ensure_local_ros_env
import numpy as np
import pytest

DOMAIN_ID = ensure_local_ros_env()
REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Map files made for the tests, in the repository; the real nav2 maps beside it are optional.
TEST_DATA = os.path.join(REPO, 'test', 'data')
SHARED_MAPS = os.path.join(REPO, os.pardir, 'shared', 'maps')
# The actions as the kernel numbers them (aeq_ros.core.maps.grid.ACTIONS).
LEFT, RIGHT, UP, DOWN = range(4)
needs_shared_maps = pytest.mark.skipif(
    not os.path.isdir(SHARED_MAPS),
    reason='../shared/maps is absent: the real nav2 maps (tb3_sandbox, depot, empty_room) sit '
           'beside a development checkout, not in the repository')


LAYERS = ('unit', 'node', 'system')
# The bound of every wait for a node's event: generous, as CI's busy 2-core machine (a full run
# beside another) needs; a test waits for the event, so a fast machine never waits this long.
# AEQ_TEST_WAIT_S sets another. A timeout a test gives is raised to it, never lowered.
WAIT_S = float(os.environ.get('AEQ_TEST_WAIT_S', '180'))


def wait_until(condition, what='the condition', timeout=None, step=None):
    """
    Wait until ``condition()`` is true, calling ``step()`` between looks (a spin, or a pause).

    Fails the test, saying what was awaited, after the larger of ``timeout`` and WAIT_S.
    """
    bound = max(timeout or 0.0, WAIT_S)
    deadline = time.monotonic() + bound
    while not condition():
        if time.monotonic() > deadline:
            pytest.fail(f'timed out after {bound:g} s waiting for {what}')
        if step is None:
            time.sleep(0.1)  # polling a file or a process: there is no message to wait for
        else:
            step()


def pytest_collection_modifyitems(config, items):
    """Mark each test with its layer, the folder it is in; a test at the top is a lint test."""
    here = os.path.dirname(os.path.abspath(__file__))
    for item in items:
        folder = os.path.relpath(os.path.dirname(str(item.path)), here).split(os.sep)[0]
        item.add_marker(folder if folder in LAYERS else 'linter')


def pytest_collection_finish(session):
    """
    Compile the learners once, before any test starts one, saying so when that takes a while.

    numba caches them (``aeq_ros.core.learning.compiled_cache``), so every learner process then
    loads them in seconds; without this the first learners after a change of the core compile them
    each, which takes tens of seconds on a loaded machine, longer than a test waits for a node.
    With the cache cold (the first run after a change of the core) the unit layer compiles them
    here too, after one line that says so, rather than silently inside its first test.
    """
    from aeq_ros.core.learning import compiled_cache
    layers = {marker.name for item in session.items for marker in item.iter_markers()}
    if layers & {'node', 'system'} or ('unit' in layers and not compiled_cache.is_warm()):
        from aeq_ros.core.learning.trainer import warm_up
        reporter = session.config.pluginmanager.get_plugin('terminalreporter')
        warm_up(lambda text: reporter.write_line(f'aeq_ros: {text}') if reporter else None)


# Hypothesis: a fuzzer in the unit layer tries a tenth of its examples (at least 20) under
# `make test-fast`, and all of them under `make test`, which sets AEQ_ROS_FUZZ=full.
FULL_FUZZ = os.environ.get('AEQ_ROS_FUZZ') == 'full'


def examples(full):
    """Return how many examples a fuzzer of ``full`` examples tries in this run."""
    return full if FULL_FUZZ else max(20, full // 10)


# The interface packages the planner needs, which `make interfaces` builds into the venv.
INTERFACE_PACKAGES = ('nav2_msgs', 'bond')
INTERFACES_ABSENT = ('nav2_msgs and bond are not built: `make interfaces` builds them into the '
                     'venv (`make test` does, `make test-fast` does not)')


def import_needing_interfaces(name):
    """Import module ``name``; skip the test, saying why, if it needs interfaces not built."""
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as error:
        if (error.name or '').split('.')[0] in INTERFACE_PACKAGES:
            pytest.skip(INTERFACES_ABSENT)
        raise


SCENE1 = load_scene('scene1')
# Dyna-AEQ with a short run, for checkpoints that hold a model.
DYNA = {'algorithm': 'dyna_aeq', 'episodes': 60, 'T1': 20, 'T2': 20, 'T3': 20, 'seed': 5}


def trained(done=40, **settings):
    """Return a Trainer on scene1 after ``done`` episodes."""
    trainer = new_trainer(SCENE1, LearnerConfig(**settings))
    trainer.train(done)
    return trainer


def corridor(length=3):
    """One row: start at the left end, goal at the right end."""
    return Grid(np.zeros((1, length), dtype=bool), (0, 0), (0, length - 1))


class NodeProcess:
    """A node started as its own process (``python -m aeq_ros.nodes NAME``), output to a file."""

    def __init__(self, name, parameters=None, namespace=None, log_dir='.', module=None,
                 params_file=None):
        arguments = [sys.executable, '-m', *([module] if module else ['aeq_ros.nodes', name]),
                     '--ros-args', *(['--params-file', params_file] if params_file else [])]
        for key, value in (parameters or {}).items():
            arguments += ['-p', f'{key}:={value}']
        if namespace:
            arguments += ['-r', f'__ns:={namespace}']
        self.log_path = os.path.join(log_dir, f'{name}-{(namespace or "").strip("/")}-'
                                     f'{time.monotonic_ns()}.log')
        self.log_file = open(self.log_path, 'w')
        env = dict(os.environ, PYTHONUNBUFFERED='1', RCUTILS_COLORIZED_OUTPUT='0')
        self.process = subprocess.Popen(arguments, stdout=self.log_file,
                                        stderr=subprocess.STDOUT, env=env, cwd=REPO)

    def output(self) -> str:
        """Everything the process printed so far."""
        self.log_file.flush()
        with open(self.log_path) as log:
            return log.read()

    def alive(self) -> bool:
        """Whether the process is still running."""
        return self.process.poll() is None

    def stop(self, timeout=WAIT_S) -> int:
        """Interrupt the node as Ctrl-C would, and return its exit code."""
        if self.alive():
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log_file.close()
        return self.process.returncode


@pytest.fixture
def start_node(request, tmp_path):
    """
    Start nodes: processes, stopped when the test ends; in test/node, built in-process instead.

    ``start_node(name, parameters, namespace)`` either way, with ``output()`` and ``alive()``.
    """
    if request.node.get_closest_marker('node'):
        yield request.getfixturevalue('graph').start
        return
    started = []

    def start(name, parameters=None, namespace=None, module=None, params_file=None):
        node = NodeProcess(name, parameters, namespace, str(tmp_path), module, params_file)
        started.append(node)
        return node

    yield start
    for node in started:
        node.stop()


@pytest.fixture(scope='session')
def ros_context():
    """One rclpy context for the session's test clients."""
    import rclpy
    context = rclpy.context.Context()
    rclpy.init(context=context)
    yield context
    rclpy.try_shutdown(context=context)


class Client:
    """A test client node: subscribe, publish, and spin until a condition holds."""

    def __init__(self, context, name, namespace=None, executor=None):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self.node = rclpy.create_node(name, namespace=namespace or '', context=context)
        self.executor = executor or SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.received = {}

    def subscribe(self, msg_type, topic, qos):
        """Record every message of ``topic`` in ``self.received[topic]``."""
        messages = self.received.setdefault(topic, [])
        self.node.create_subscription(msg_type, topic, messages.append, qos)
        return messages

    def wait_for(self, condition, timeout=None, what='the condition'):
        """Spin until ``condition()`` is true (see wait_until: at least WAIT_S)."""
        wait_until(condition, what, timeout, lambda: self.executor.spin_once(timeout_sec=0.05))

    def close(self):
        """Destroy the node."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()


@pytest.fixture
def client(request):
    """Make fresh test client nodes in the session's context; in test/node, in the graph's."""
    if request.node.get_closest_marker('node'):
        yield request.getfixturevalue('graph').client
        return
    ros_context = request.getfixturevalue('ros_context')
    made = []

    def make(namespace=None):
        name = f'test_client_{len(made)}_{os.getpid()}'
        made.append(Client(ros_context, name, namespace))
        return made[-1]

    yield make
    for each in made:
        each.close()


@pytest.fixture
def run_main(capsys):
    """Run a command's ``main(argv)`` in this process; return its exit code and what it printed."""
    def run(main, *arguments):
        try:
            code = main(list(arguments))
        except SystemExit as ended:  # argparse's refusals: code 2
            code = ended.code if isinstance(ended.code, int) else 1
        printed = capsys.readouterr()
        return SimpleNamespace(returncode=code or 0, stdout=printed.out, stderr=printed.err)
    return run


class Graph:
    """
    Nodes built in this process: one context, one executor that the test spins, a client.

    The nodes are the real classes on real DDS, started as their console scripts would build
    them (``parameter_overrides`` in place of ``-p``); what they log is read from stderr.
    """

    def __init__(self, capfd):
        import rclpy
        from rclpy.executors import MultiThreadedExecutor
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context)
        # Threads for a node that waits in a callback (the learner's get_plan), as its own.
        self.executor = MultiThreadedExecutor(num_threads=6, context=self.context)
        self.nodes, self.clients, self.capfd, self.printed = [], [], capfd, ''

    def add(self, node_class, parameters=None, namespace=None, **node_options):
        """Build a node with these parameters (and Node's options), in this graph; return it."""
        from rclpy.parameter import Parameter
        node = node_class(context=self.context, namespace=namespace or '',
                          parameter_overrides=[Parameter(name, value=value)
                                               for name, value in (parameters or {}).items()],
                          **node_options)
        self.executor.add_node(node)
        self.nodes.append(node)
        return node

    def start(self, name, parameters=None, namespace=None):
        """Build the node ``name``; return a handle that answers as NodeProcess does."""
        import importlib
        from aeq_ros.nodes.console import NODE_MODULES
        module = importlib.import_module(f'aeq_ros.nodes.{NODE_MODULES[name]}')
        node_class = {'gridmap': 'GridMap', 'learner': 'Learner', 'monitor': 'Monitor',
                      'recorder': 'Recorder', 'planner': 'Planner'}[name]
        node = self.add(getattr(module, node_class), parameters, namespace)
        return SimpleNamespace(node=node, output=self.output, alive=self.context.ok)

    def client(self, namespace=None) -> Client:
        """Return a test client node spun by the graph's executor."""
        self.clients.append(Client(self.context, f'test_client_{len(self.clients)}', namespace,
                                   self.executor))
        return self.clients[-1]

    def output(self) -> str:
        """Everything the nodes (and the test) wrote to stderr so far: their log."""
        self.printed += self.capfd.readouterr().err
        return self.printed

    def close(self):
        """Destroy every node (a learner saves its checkpoint) and end the context."""
        import rclpy
        nodes = [getattr(node, 'node', node) for node in self.clients + self.nodes]
        for node in nodes:
            self.executor.remove_node(node)
        self.executor.shutdown(timeout_sec=10.0)  # the callbacks under way end first
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def graph(capfd):
    """Build nodes in this process (see Graph); they are destroyed when the test ends."""
    made = Graph(capfd)
    yield made
    made.close()
