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
Start the monitor, gridmap and learner nodes as separate processes, without a launch file.

    bringup [--scene NAME_OR_PATH] [--map-yaml PATH] [--algorithm A] [--episodes N] [--seed S]
            [--namespace NS] [--params-file PATH] [--record DIR]

Each node reads its parameter file from msg_configs/, then the --params-file, then the options.
The learner trains once and exits; the monitor ends by itself once the run's last episode has
arrived (code 1, saying how many, if any never did); bringup then stops the others with SIGINT
(SIGTERM, then SIGKILL, if they linger) and exits 0 only if every node ended cleanly. Ctrl-C and
SIGTERM are passed on to every node. With --record, a recorder node (aeq_ros/nodes/bag_recorder.py)
starts first and writes every topic of the suite to a rosbag2 bag in DIR until the other nodes
have gone.
"""

import argparse
import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Optional
import uuid

from aeq_ros.core.config import ALGORITHMS
from aeq_ros.core.params_file import (node_parameters, ParamsFileError, read_params_file,
                                      under_namespace)
from aeq_ros.rosenv import ensure_local_ros_env
import yaml

# Start order: the monitor first, so that it is there for the learner's first episode.
NODES = ('monitor', 'gridmap', 'learner')
POLL_S = 0.5  # how long to block on the learner before looking at the other nodes again
STOP_S = 5.0  # how long a node may take to end after SIGINT, and again after SIGTERM
DRAIN_S = 60.0  # how long the monitor may take, after the learner, to take the last episodes
# The source tree's parameter files (a venv's editable install); installed ones are in share/.
SOURCE_CONFIGS = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir,
                              'msg_configs')


class BringupError(Exception):
    """A problem found before any node starts; the message says what to fix."""


def parse_args(argv: Optional[List[str]]) -> argparse.Namespace:
    """Read the command line."""
    parser = argparse.ArgumentParser(
        prog='bringup', description='Start the gridmap, learner and monitor nodes, wait for the '
        'learner to finish training, then stop the others.')
    parser.add_argument('--scene', help='a built-in scene (scene1, scene2), a scene file, a '
                        'generator spec (random:, maze:, office:, aisles:) or a map YAML')
    parser.add_argument('--map-yaml', help='a map_server map YAML (wins over --scene)')
    parser.add_argument('--algorithm', choices=ALGORITHMS, help='learning algorithm')
    parser.add_argument('--episodes', type=int, help='training episodes')
    parser.add_argument('--seed', type=int, help='seed of the learner')
    parser.add_argument('--namespace', default='', help='namespace of its nodes, e.g. r1')
    parser.add_argument('--params-file', help='an extra ROS parameters file for every node, '
                        'read after the defaults in msg_configs/')
    parser.add_argument('--record', metavar='DIR', help='write every topic of the suite to a '
                        'rosbag2 bag (MCAP) in DIR, which must not exist yet')
    return parser.parse_args(argv)


def config_dir() -> str:
    """Folder of the nodes' parameter files: the source tree's, or the installed share folder's."""
    if os.path.isfile(os.path.join(SOURCE_CONFIGS, 'learner.yaml')):
        return os.path.normpath(SOURCE_CONFIGS)
    try:
        from ament_index_python.packages import get_package_share_directory
        return os.path.join(get_package_share_directory('aeq_ros'), 'msg_configs')
    except (ImportError, LookupError, ValueError, OSError):
        return os.path.join(sys.prefix, 'share', 'aeq_ros', 'msg_configs')


def check_map_source(args: argparse.Namespace) -> None:
    """Fail early, with the reason, when --scene or --map-yaml cannot be loaded."""
    if not (args.map_yaml or args.scene):
        return
    from aeq_ros.core.maps.map_source import load_source, MAP_FILE, SOURCE_ERRORS
    try:
        source = load_source(args.map_yaml or args.scene, kind=MAP_FILE if args.map_yaml else None)
    except SOURCE_ERRORS as error:
        raise BringupError(str(error)) from None
    if source.kind != MAP_FILE:
        return
    if not gridmap_endpoints(args.params_file):  # else the learner would wait for ever
        raise BringupError('a map file has no start and goal: give them in --params-file '
                           '(gridmap: ros__parameters: start: [x, y], goal: [x, y], in '
                           'metres in the map frame)')
    if not file_parameters(args.params_file, 'learner').get('algorithm') and \
            not args.algorithm:
        print("bringup: warning: a map file with the learner's defaults (aeq, 300 "
              'episodes, no robot radius) rarely finds a path on a real map; put the '
              'learner settings of msg_configs/learner_real_maps.yaml in your --params-file',
              file=sys.stderr, flush=True)


def file_parameters(params_file: Optional[str], node: str) -> Dict[str, object]:
    """Return the parameters the --params-file gives a node ({} without one); BringupError."""
    try:
        return node_parameters(read_params_file(params_file), node) if params_file else {}
    except ParamsFileError as error:
        raise BringupError(str(error)) from None


def gridmap_endpoints(params_file: Optional[str]) -> bool:
    """Whether a parameters file gives the gridmap node both a start and a goal."""
    given = file_parameters(params_file, 'gridmap')
    return bool(given.get('start') and given.get('goal'))


def namespace_of(text: str) -> str:
    """Return the absolute namespace of --namespace ('' for none); BringupError if invalid."""
    if not text.strip('/'):
        return ''
    namespace = '/' + text.strip('/')
    from rclpy.exceptions import InvalidNamespaceException
    from rclpy.validate_namespace import validate_namespace
    try:
        validate_namespace(namespace)
    except InvalidNamespaceException as error:
        raise BringupError(f'--namespace {text!r} is not a ROS namespace: {error}') from None
    return namespace


def namespaced_params_file(path: str, namespace: str, folder: str) -> str:
    """
    Copy a parameters file into ``folder`` with node keys made absolute under ``namespace``.

    (core.params_file.under_namespace says which keys change.)
    """
    try:
        rewritten = under_namespace(read_params_file(path), namespace)
    except ParamsFileError as error:
        raise BringupError(str(error)) from None
    copy = os.path.join(folder, f'{len(os.listdir(folder))}-{os.path.basename(path)}')
    with open(copy, 'w', encoding='utf-8') as copy_file:
        yaml.safe_dump(rewritten, copy_file, default_flow_style=None, sort_keys=False)
    return copy


def overrides(args: argparse.Namespace, tag: str = '') -> Dict[str, Dict[str, object]]:
    """
    Return the -p parameters of each node: the options given, and what bringup needs.

    ``tag`` goes to the learner and the monitor as run_tag: the monitor then counts only this
    learner's runs, not those of another learner on the domain.
    """
    gridmap = {'scene': args.scene, 'map_yaml': args.map_yaml}
    learner = {'algorithm': args.algorithm, 'episodes': args.episodes, 'seed': args.seed,
               'exit_when_done': True, 'min_episode_subscribers': 2 if args.record else 1,
               'run_tag': tag or None}
    recorder = {'bag_path': os.path.abspath(args.record)} if args.record else {}
    # The recorder's aeq/success_rate must match the monitor's before the first rate: discovery
    # between two processes can take longer than a short run on a loaded machine.
    monitor = {'exit_when_done': True, 'run_tag': tag or None,
               'min_rate_subscribers': 1 if args.record else None}
    return {'recorder': recorder,
            'monitor': {key: value for key, value in monitor.items() if value is not None},
            'gridmap': {key: value for key, value in gridmap.items() if value is not None},
            'learner': {key: value for key, value in learner.items() if value is not None}}


def ros_value(value: object) -> str:
    """Write a -p value as ROS reads it (YAML): strings quoted, so '123' stays a string."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return json.dumps(value) if isinstance(value, str) else str(value)


def node_command(name: str, params_files: List[str], parameters: Dict[str, object],
                 namespace: str) -> List[str]:
    """
    Return the command line of one node process.

    ``-P``: ``python -m`` would put the working folder first on sys.path, so that a ``yaml.py``
    there would be imported by every node instead of PyYAML.
    """
    command = [sys.executable, '-P', '-m', 'aeq_ros.nodes', name, '--ros-args']
    for path in params_files:
        command += ['--params-file', path]
    for key, value in parameters.items():
        command += ['-p', f'{key}:={ros_value(value)}']
    if namespace:
        command += ['-r', f'__ns:={namespace}']
    return command


def _child_setup() -> None:
    """In a node process before it starts: own process group, and end if bringup dies."""
    os.setpgid(0, 0)  # a terminal's Ctrl-C reaches bringup only, which passes it on once
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


class Suite:
    """The node processes, and the signals bringup has passed on to them."""

    def __init__(self):
        self.processes: Dict[str, subprocess.Popen] = {}
        self.signalled: Optional[int] = None  # the first signal bringup received
        self.told: set = set()  # the nodes that have been sent a signal to end

    def start(self, name: str, command: List[str]) -> None:
        """Start one node; its output goes where bringup's goes."""
        self.processes[name] = subprocess.Popen(command, preexec_fn=_child_setup)

    def send(self, signum: int, names) -> None:
        """Send a signal to those of the nodes ``names`` that still run."""
        for name in names:
            if self.processes[name].poll() is None:
                self.processes[name].send_signal(signum)
                self.told.add(name)

    def forward(self, signum: int, frame=None) -> None:
        """Pass a signal on to every node still running; a second one becomes SIGTERM."""
        again = self.signalled is not None
        self.signalled = self.signalled or signum
        self.send(signal.SIGTERM if again else signum, list(self.processes))

    def wait_for(self, name: str, timeout: float = float('inf'),
                 ended: tuple = ()) -> Optional[str]:
        """
        Block until node ``name`` exits, a signal comes or ``timeout`` s pass.

        Return another node that ended first (the nodes in ``ended`` had ended before).
        """
        watched, deadline = self.processes[name], time.monotonic() + timeout
        while self.signalled is None and watched.poll() is None and time.monotonic() < deadline:
            for other, process in self.processes.items():
                if other != name and other not in ended and process.poll() is not None:
                    return other
            with contextlib.suppress(subprocess.TimeoutExpired):
                watched.wait(timeout=min(POLL_S, max(0.0, deadline - time.monotonic())))
        others = [other for other, process in self.processes.items()
                  if other != name and other not in ended and process.poll() is not None]
        return others[0] if others and self.signalled is None else None

    def stop(self) -> List[str]:
        """End every node still running: SIGINT, then SIGTERM, then SIGKILL; say who needed it."""
        forced = []
        self.send(signal.SIGINT, [name for name in self.processes if name not in self.told])
        for signum in (signal.SIGTERM, signal.SIGKILL):
            deadline = time.monotonic() + STOP_S
            for process in self.processes.values():
                with contextlib.suppress(subprocess.TimeoutExpired):
                    process.wait(timeout=max(0.0, deadline - time.monotonic()))
            running = [name for name, process in self.processes.items()
                       if process.poll() is None]
            forced += [f'{name} did not end in {STOP_S:g} s, sent {signal.Signals(signum).name}'
                       for name in running]
            self.send(signum, running)
        for process in self.processes.values():
            process.wait()
        return forced


def run(args: argparse.Namespace, suite: Suite, folder: str) -> int:
    """Start the nodes, wait for the learner, stop the rest; return the exit status."""
    namespace = namespace_of(args.namespace)
    check_map_source(args)
    defaults = config_dir()
    if args.params_file and not os.path.isfile(args.params_file):
        raise BringupError(f'no parameters file {args.params_file}')
    try:  # a name in another encoding: bag_path, a ROS parameter, holds UTF-8 text only
        (args.record or '').encode('utf-8')
    except UnicodeEncodeError:
        raise BringupError('--record: the name is not UTF-8 text, the only text a ROS '
                           'parameter (bag_path) holds; choose another') from None
    if args.record and os.path.lexists(args.record):
        raise BringupError(f'--record {args.record} exists already: a bag goes in a new folder')
    every = [args.params_file] if args.params_file else []
    params = {name: [os.path.join(defaults, f'{name}.yaml')] + every for name in NODES}
    if namespace:
        params = {name: [namespaced_params_file(path, namespace, folder) for path in files]
                  for name, files in params.items()}
    parameters = overrides(args, f'bringup{uuid.uuid4().hex[:8]}')
    for name in (('recorder',) if args.record else ()) + NODES:  # the recorder first: it hears all
        if suite.signalled is None:
            suite.start(name, node_command(name, params.get(name, []), parameters[name],
                                           namespace))
    early = suite.wait_for('learner')
    if early == 'monitor' and suite.processes['monitor'].returncode == 0:
        early = suite.wait_for('learner', ended=('monitor',))  # it had every episode already
    if early is None and suite.processes['learner'].returncode == 0:
        # The monitor ends by itself once it has every episode (or says how many it lacks).
        early = suite.wait_for('monitor', DRAIN_S, ended=('learner',))
    # A monitor still waiting after the drain lacks episodes of a finished run: a failure.
    undelivered = early is None and suite.signalled is None and \
        suite.processes['learner'].returncode == 0 and suite.processes['monitor'].poll() is None
    forced = suite.stop()
    codes = {name: process.returncode for name, process in suite.processes.items()}
    if suite.signalled is not None:
        print(f'bringup: interrupted by {signal.Signals(suite.signalled).name}; node exit codes '
              f'{codes}', flush=True)
        return 128 + suite.signalled
    failures = [f'{early} ended early with code {codes[early]}'] if early else []
    if undelivered:
        failures.append(f'the monitor had not had every episode {DRAIN_S:g} s after the '
                        'learner finished')
    failures += forced + [f"{name} {'then ' if early else ''}exited with code {code}"
                          for name, code in codes.items() if code != 0 and name != early]
    if failures:
        print(f"bringup: failed: {'; '.join(failures)}", flush=True)
        return 1
    others = ', '.join(name for name in suite.processes if name != 'learner')
    print(f"bringup: done: the learner finished training (namespace {namespace or '/'}); "
          f'{others} stopped cleanly', flush=True)
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    """Run the nodes once, as the module docstring describes; return the exit status."""
    args = parse_args(argv)
    chosen = bool(os.environ.get('ROS_DOMAIN_ID'))
    domain_id = ensure_local_ros_env()
    if not chosen:
        print(f'bringup: ROS_DOMAIN_ID was unset, using {domain_id}; start RViz or ros2 topic '
              f'with ROS_DOMAIN_ID={domain_id} ROS_AUTOMATIC_DISCOVERY_RANGE='
              f"{os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE']} to see these nodes", flush=True)
    suite = Suite()
    previous = {signum: signal.signal(signum, suite.forward)
                for signum in (signal.SIGINT, signal.SIGTERM)}
    folder = tempfile.mkdtemp(prefix='aeq_ros-bringup-')
    try:
        return run(args, suite, folder)
    except BringupError as error:
        print(f'bringup: {error}', file=sys.stderr, flush=True)
        return 2
    finally:
        suite.stop()
        shutil.rmtree(folder, ignore_errors=True)
        for signum, handler in previous.items():
            signal.signal(signum, handler)


if __name__ == '__main__':
    sys.exit(main())
