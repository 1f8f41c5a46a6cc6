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
The success-rate monitor, the parameter files and bringup, as real processes over real DDS.

The pure success arithmetic is checked against values worked out by hand; the nodes run in
processes of their own, and a client node in this process talks to them. Nothing sleeps to
synchronise: the tests wait for messages, service answers and process exits, with timeouts.
"""

import csv
import os
import re
import signal
import subprocess
import sys
import time
from types import SimpleNamespace

from aeq_ros.bringup import config_dir, namespaced_params_file
from aeq_ros.core.config import (GridmapConfig, LearnerConfig, LearnerNodeConfig, MonitorConfig,
                                 settings)
from aeq_ros.core.serving.success import MAX_RUNS, SuccessTracker
from aeq_ros.messages.episodes import episode_fields, EPISODE_KEYS, episode_status
from aeq_ros.rosenv import ensure_local_ros_env
from conftest import REPO as ROOT, WAIT_S, wait_until
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Path
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float32
import yaml

ensure_local_ros_env()  # the network rule: localhost discovery, a domain of this run's own
ENV = dict(os.environ, PYTHONUNBUFFERED='1')
# As the learner offers aeq/episode (the monitor asks for the same): transient_local, last 10,000.
EVERY_EPISODE = QoSProfile(depth=10_000, history=HistoryPolicy.KEEP_LAST,
                           reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# The monitor keeps its last 100 rates for late subscribers: a rate published before the
# monitor's side of discovery has matched this subscriber still arrives.
RATES = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL)
NODE_CONFIGS = {'gridmap': [GridmapConfig], 'learner': [LearnerConfig, LearnerNodeConfig],
                'monitor': [MonitorConfig]}

# Episodes of run A (0..11, then 15..17 after a gap) and run B (0..2), window 4. The windowed
# rate is over the last (at most) 4 episodes seen; the gap and the new run start the window over.
SUCCESSES_A = [False, False, True, False, True, True, False, True, True, True, False, True]
AFTER_GAP_A = [True, False, True]
SUCCESSES_B = [True, True, False]
WINDOWED = [0, 0, 1 / 3, 1 / 4, 2 / 4, 3 / 4, 2 / 4, 3 / 4, 3 / 4, 3 / 4, 3 / 4, 3 / 4,  # run A
            1, 1 / 2, 2 / 3,  # run A after episodes 12..14 went missing
            1, 1, 2 / 3]  # run B
OVERALL = [0, 0, 1 / 3, 1 / 4, 2 / 5, 3 / 6, 3 / 7, 4 / 8, 5 / 9, 6 / 10, 6 / 11, 7 / 12,
           8 / 13, 8 / 14, 9 / 15, 1, 1, 2 / 3]


def hand_made_episodes():
    """List (run_id, episode, success, path_length, converged) of the episodes sent."""
    episodes = [('runA', number, success) for number, success in enumerate(SUCCESSES_A)]
    episodes += [('runA', 15 + index, success) for index, success in enumerate(AFTER_GAP_A)]
    episodes += [('runB', number, success) for number, success in enumerate(SUCCESSES_B)]
    result = []
    for run_id, number, success in episodes:
        if run_id == 'runA':
            path_length = None if number < 3 else 24 if number < 10 else 22
            result.append((run_id, number, success, path_length, number >= 11))
        else:
            result.append((run_id, number, success, None, False))
    return result


def episode_message(run_id, number, success, path_length, converged):
    """Make an aeq/episode message as the learner does, from a stand-in EpisodeResult."""
    result = SimpleNamespace(episode=number, success=success, steps=30 + number,
                             episode_return=1.0 if success else -1.0, epsilon=0.5, alpha=0.3,
                             path_length=path_length, converged=converged)
    return episode_status('learner', run_id, result, 22, 'aeq')


# --- the pure arithmetic --------------------------------------------------------------------

def test_windowed_and_overall_rates_by_hand():
    tracker = SuccessTracker(window=4)
    windowed, overall, anomalies, changes = [], [], [], []
    for run_id, number, success, path_length, converged in hand_made_episodes():
        update = tracker.record(run_id, number, success, path_length, 22, converged)
        windowed.append(update.tally.windowed_rate)
        overall.append(update.tally.overall_rate)
        anomalies += update.anomalies()
        changes += [update.run_change()] if update.run_change() else []
    assert windowed == pytest.approx(WINDOWED)
    assert overall == pytest.approx(OVERALL)
    assert anomalies == ['episodes 12..14 of run runA missing']
    assert changes == ['new run runB after run runA (15 episodes)']
    run_a = tracker.runs['runA']
    assert (run_a.episodes, run_a.successes, run_a.converged_episode) == (15, 9, 11)
    assert run_a.path_words() == 'path 22 moves, optimum 22 (+0)'
    assert tracker.summary() == ('run runB: 3 episodes, overall success rate 0.67, no path yet, '
                                 'not converged (and 1 earlier run)')


def test_gap_restart_return_and_window_change():
    tracker = SuccessTracker(window=3)
    first = tracker.record('a', 2, True, 24, 22)
    assert first.anomalies() == ['episodes 0..1 of run a missing']
    assert first.tally.progress() == ('run a episode 2: success rate 1.00 over the last 1, '
                                      '1.00 over 1 episodes; path 24 moves, optimum 22 (+2); '
                                      'converged no')
    assert tracker.record('a', 4, False).anomalies() == ['episode 3 of run a missing']
    restart = tracker.record('a', 0, False)
    assert restart.anomalies() == ['run a started over at episode 0 after episode 4']
    assert (restart.tally.episodes, restart.tally.windowed_rate) == (1, 0.0)
    tracker.record('b', 0, True)
    back = tracker.record('a', 1, True)
    assert back.run_change() == 'back to run a after run b (1 episodes)'
    assert back.tally.windowed_rate == pytest.approx(1 / 2)
    for number in range(2, 5):
        tracker.record('a', number, number != 2)
    assert list(tracker.runs['a'].recent) == [False, True, True]
    tracker.set_window(2)
    assert tracker.runs['a'].windowed_rate == 1.0
    tracker.set_window(5)
    tracker.record('a', 5, False)
    assert tracker.runs['a'].windowed_rate == pytest.approx(2 / 3)
    with pytest.raises(ValueError, match='window'):
        SuccessTracker(0)


# --- the parameter files --------------------------------------------------------------------

@pytest.mark.parametrize('name', sorted(NODE_CONFIGS))
def test_parameter_files_hold_the_dataclass_defaults(name):
    with open(os.path.join(ROOT, 'msg_configs', f'{name}.yaml'), encoding='utf-8') as file:
        document = yaml.safe_load(file)
    assert list(document) == [name]
    values = document[name]['ros__parameters']
    defaults = {field: default for config in NODE_CONFIGS[name]
                for field, default, _ in settings(config)}
    assert set(values) <= set(defaults), 'keys that no setting has'
    for field, value in values.items():
        assert value == defaults[field] and type(value) is type(defaults[field]), field
    if name != 'learner':
        assert set(values) == set(defaults)
    else:
        assert {field for field, _, _ in settings(LearnerConfig)} <= set(values)
        assert {'episode_period_s', 'exit_when_done', 'min_episode_subscribers'} <= set(values)
    assert os.path.samefile(config_dir(), os.path.join(ROOT, 'msg_configs'))


def test_namespaced_copy_rewrites_relative_keys(tmp_path):
    source = tmp_path / 'extra.yaml'
    source.write_text('learner:\n  ros__parameters:\n    episodes: 5\n'
                      '/**:\n  ros__parameters:\n    use_sim_time: false\n'
                      '/other/monitor:\n  ros__parameters:\n    window: 3\n')
    folder = tmp_path / 'copies'
    folder.mkdir()
    with open(namespaced_params_file(str(source), '/r1', str(folder)), encoding='utf-8') as file:
        copy = yaml.safe_load(file)
    assert list(copy) == ['/r1/learner', '/**', '/other/monitor']
    assert copy['/r1/learner'] == {'ros__parameters': {'episodes': 5}}


# --- processes ------------------------------------------------------------------------------

class Processes:
    """Child processes with output to files; all ended at teardown."""

    def __init__(self, folder):
        self.folder = folder
        self.children = []

    def start(self, label, *args, env=None):
        """Start ``python args...``; stdout and stderr go to ``<label>.log``."""
        log_path = self.folder / f'{label}.log'
        log = open(log_path, 'w')
        process = subprocess.Popen([sys.executable, *args], stdout=log,
                                   stderr=subprocess.STDOUT, env=env or ENV, cwd=ROOT)
        log.close()
        process.log_path = log_path
        self.children.append(process)
        return process

    def stop(self, process, timeout=WAIT_S):
        """SIGINT, as Ctrl-C sends; return the exit code."""
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
        return process.wait(timeout=timeout)

    def end_all(self):
        for process in self.children:
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
                try:
                    process.wait(timeout=5)  # cleanup after the test: then it is killed
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()


def output(process):
    return process.log_path.read_text()


@pytest.fixture
def processes(tmp_path):
    children = Processes(tmp_path)
    yield children
    children.end_all()


@pytest.fixture(scope='module')
def client():
    """Give the tests a node in this process, with an executor, on a context of its own."""
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('test_monitor_bringup_client', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    yield SimpleNamespace(node=node, executor=executor)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)


def spin_until(client, condition, timeout, what):
    """Spin the client until ``condition()`` holds; the conftest's generous bound at least."""
    wait_until(condition, what, timeout, lambda: client.executor.spin_once(timeout_sec=0.05))


def answer(client, future, timeout=None):
    """Spin until a service future completes; return its result."""
    spin_until(client, future.done, timeout, 'the answer of the parameter service')
    return future.result()


def test_parameter_files_load_into_the_nodes(client, processes, tmp_path):
    """Each node reads its file from msg_configs/, then an extra file that changes one value."""
    changed = {'gridmap': ('scene', 'scene2'), 'learner': ('episodes', 7),
               'monitor': ('window', 5)}
    children, parameter_clients, expected = {}, {}, {}
    for name, (key, value) in changed.items():
        defaults = os.path.join(ROOT, 'msg_configs', f'{name}.yaml')
        extra = tmp_path / f'extra_{name}.yaml'
        extra.write_text(yaml.safe_dump({name: {'ros__parameters': {key: value}}}))
        children[name] = processes.start(name, '-m', f'aeq_ros.nodes.{name}', '--ros-args',
                                         '--params-file', defaults, '--params-file', str(extra))
        parameter_clients[name] = AsyncParameterClient(client.node, name)
        with open(defaults, encoding='utf-8') as file:
            expected[name] = dict(yaml.safe_load(file)[name]['ros__parameters'], **{key: value})
    for name, parameters in parameter_clients.items():
        spin_until(client, parameters.services_are_ready, None, f'the parameters of {name}')
        # An empty list has no type in ROS: the gridmap declares start and goal, but unset,
        # and a get of an unset parameter answers nothing at all; list those instead.
        unset = [key for key, value in expected[name].items() if value == []]
        values = {key: value for key, value in expected[name].items() if key not in unset}
        reply = answer(client, parameters.get_parameters(list(values)))
        got = {key: parameter_value_to_python(value) for key, value in zip(values, reply.values)}
        assert got == values, output(children[name])
        declared = answer(client, parameters.list_parameters()).result.names
        assert set(unset) <= set(declared)
    for name, child in children.items():
        assert processes.stop(child) == 0, output(child)


def start_monitor(processes, namespace, *parameters):
    return processes.start('monitor', '-m', 'aeq_ros.nodes.monitor', '--ros-args',
                           '-r', f'__ns:={namespace}',
                           *[arg for parameter in parameters for arg in ('-p', parameter)])


def connect(client, namespace):
    """Publish aeq/episode and collect aeq/success_rate and diagnostics under ``namespace``."""
    node, received = client.node, SimpleNamespace(rates=[], diagnostics=[])
    publisher = node.create_publisher(DiagnosticStatus, f'{namespace}/aeq/episode',
                                      EVERY_EPISODE)
    # diagnostics before aeq/success_rate: discovery announces them in this order, so once a
    # rate has come, the monitor knows of the diagnostics subscriber as well.
    node.create_subscription(DiagnosticArray, f'{namespace}/diagnostics',
                             lambda msg: received.diagnostics.append(msg), 10)
    node.create_subscription(Float32, f'{namespace}/aeq/success_rate',
                             lambda msg: received.rates.append(msg.data), RATES)
    # Matched on this (the writer's) side, every episode published from now on is delivered.
    spin_until(client, lambda: publisher.get_subscription_count() >= 1, 15.0,
               f'the monitor in {namespace}')
    return publisher, received


def test_monitor_rates_gap_new_run_and_csv(client, processes, tmp_path):
    csv_path = tmp_path / 'episodes.csv'
    monitor = start_monitor(processes, '/monitor_check', 'window:=4', 'log_every:=5',
                            f'csv_path:={csv_path}')
    publisher, received = connect(client, '/monitor_check')
    parameters = AsyncParameterClient(client.node, '/monitor_check/monitor')
    spin_until(client, parameters.services_are_ready, None, 'the parameter services')
    refused = answer(client, parameters.set_parameters([Parameter('window', value=0)]))
    assert not refused.results[0].successful and 'window' in refused.results[0].reason
    episodes = hand_made_episodes()
    for episode in episodes[:4]:  # before the first log line (and diagnostics) is due
        publisher.publish(episode_message(*episode))
    spin_until(client, lambda: len(received.rates) >= 4, 10.0, 'the first success rates')
    for index, episode in enumerate(episodes[4:], start=4):
        publisher.publish(episode_message(*episode))
        if index == 5:  # a malformed message in between: warned about, then ignored
            publisher.publish(DiagnosticStatus(
                name='stranger', values=[KeyValue(key='run_id', value='runA')]))
    spin_until(client, lambda: len(received.rates) >= len(episodes)
               and len(received.diagnostics) >= 3, 10.0, 'a success rate per episode')
    assert received.rates == pytest.approx(WINDOWED, abs=1e-6)
    assert processes.stop(monitor) == 0
    log = output(monitor)
    assert "ignoring a malformed aeq/episode message: episode message from 'stranger' lacks " \
           'episode' in log
    assert 'episodes 12..14 of run runA missing' in log
    assert 'new run runB after run runA (15 episodes)' in log
    assert ('run runA episode 9: success rate 0.75 over the last 4, 0.60 over 10 episodes; '
            'path 24 moves, optimum 22 (+2); converged no') in log
    assert ('run runA episode 17: success rate 0.67 over the last 3, 0.60 over 15 episodes; '
            'path 22 moves, optimum 22 (+0); converged yes') in log
    assert ('run runB: 3 episodes, overall success rate 0.67, no path yet, not converged (and 1 '
            'earlier run)') in log
    summary = received.diagnostics[-1].status[0]
    assert summary.name == 'monitor' and 'run runA episode 17' in summary.message
    assert {pair.key: pair.value for pair in summary.values}['windowed_success_rate'] == \
        '0.666667'

    with open(csv_path, newline='', encoding='utf-8') as file:
        rows = list(csv.DictReader(file))
    assert list(rows[0]) == list(EPISODE_KEYS) + ['windowed_success_rate',
                                                  'overall_success_rate']
    assert [(row['run_id'], int(row['episode']), row['success'] == 'true') for row in rows] == \
        [episode[:3] for episode in episodes]
    assert [float(row['windowed_success_rate']) for row in rows] == pytest.approx(WINDOWED,
                                                                                  abs=1e-5)
    assert [float(row['overall_success_rate']) for row in rows] == pytest.approx(OVERALL,
                                                                                 abs=1e-5)
    assert (rows[0]['path_length'], rows[3]['path_length'], rows[3]['optimal_length']) == \
        ('', '24', '22')
    assert (rows[10]['converged'], rows[11]['converged']) == ('false', 'true')


def test_unwritable_csv_is_reported_and_the_monitor_goes_on(client, processes, tmp_path):
    monitor = start_monitor(processes, '/csv_check', f'csv_path:={tmp_path}/no/such/dir.csv')
    publisher, received = connect(client, '/csv_check')
    publisher.publish(episode_message('run', 0, True, 22, False))
    spin_until(client, lambda: received.rates, 10.0, 'a success rate')
    assert received.rates == [1.0]
    assert processes.stop(monitor) == 0
    assert f"cannot write '{tmp_path}/no/such/dir.csv', going on without CSV" in output(monitor)


def test_bad_monitor_parameter_at_start_up(processes):
    monitor = start_monitor(processes, '/bad_check', 'window:=0')
    assert monitor.wait(timeout=WAIT_S) != 0
    assert 'refusing to start: window' in output(monitor)


# --- bringup --------------------------------------------------------------------------------

def test_bringup_runs_to_the_end(processes):
    bringup = processes.start('bringup', '-m', 'aeq_ros.bringup', '--scene', 'scene1',
                              '--algorithm', 'aeq', '--seed', '0')
    assert bringup.wait(timeout=WAIT_S) == 0, output(bringup)
    log = output(bringup)
    monitor_lines = [line for line in log.splitlines() if '[monitor]: run ' in line]
    assert len(monitor_lines) == 30, log  # 300 episodes, a line every 10
    assert 'episode 299: success rate' in monitor_lines[-1]
    assert '[monitor.summary]: run ' in log and ': 300 of 300 episodes (0 lost), overall ' in log
    # The plan's length and ends at INFO; its cells only at DEBUG (a long path is thousands).
    assert 'finished 300 episodes: greedy path' in log and ' moves from (0, 0) to (9, 11) ' in log
    assert '[(0, 0), ' not in log
    assert log.splitlines()[-1].startswith('bringup: done: the learner finished training')


def test_bringup_in_a_namespace(client, processes, tmp_path):
    extra = tmp_path / 'short.yaml'
    # Paced, so that this client has discovered the learner before its run ends and it exits.
    extra.write_text('learner:\n  ros__parameters:\n    episodes: 300\n'
                     '    episode_period_s: 0.01\n')
    plans = []
    client.node.create_subscription(Path, '/r1/plan', plans.append, LATCHED)
    bringup = processes.start('bringup', '-m', 'aeq_ros.bringup', '--namespace', 'r1',
                              '--params-file', str(extra))
    # Keep spinning: the learner's final plan is published while bringup winds down.
    spin_until(client, lambda: plans and bringup.poll() is not None, 30.0, 'plan and exit')
    assert bringup.wait() == 0, output(bringup)
    log = output(bringup)
    assert '[r1.learner]: run ' in log and 'finished 300 episodes' in log
    assert '[r1.monitor]: run ' in log and 'episode 299: success rate' in log
    assert plans[-1].header.frame_id == 'map'


def test_bringup_passes_ctrl_c_on(client, processes, tmp_path):
    slow = tmp_path / 'slow.yaml'
    slow.write_text('learner:\n  ros__parameters:\n    episodes: 100000\n'
                    '    episode_period_s: 0.01\n')
    rates = []
    client.node.create_subscription(Float32, '/r2/aeq/success_rate', rates.append, RATES)
    bringup = processes.start('bringup', '-m', 'aeq_ros.bringup', '--namespace', 'r2',
                              '--params-file', str(slow))
    spin_until(client, lambda: rates, 30.0, 'training to start')
    bringup.send_signal(signal.SIGINT)
    assert bringup.wait(timeout=WAIT_S) == 128 + signal.SIGINT, output(bringup)
    log = output(bringup)
    assert '[r2.monitor.summary]: run ' in log and 'bringup: interrupted by SIGINT' in log
    assert 'Traceback' not in log
    # Episodes never trained are not lost: the run says it was interrupted, and what came.
    assert re.search(r'was interrupted: \d+ of its 100000 episodes had arrived', log), log
    assert 'ERROR' not in log and 'had not arrived' not in log
    assert re.search(r"node exit codes \{[^}]*'monitor': 0", log), log


def test_bringup_says_which_node_died(processes, tmp_path):
    broken = tmp_path / 'broken.yaml'
    broken.write_text('monitor:\n  ros__parameters:\n    window: 0\n')
    # Without a domain id, bringup claims a free one (still on localhost) and says which.
    env = {key: value for key, value in ENV.items() if key != 'ROS_DOMAIN_ID'}
    bringup = processes.start('bringup', '-m', 'aeq_ros.bringup', '--params-file', str(broken),
                              env=env)
    assert bringup.wait(timeout=WAIT_S) == 1, output(bringup)
    log = output(bringup)
    assert log.startswith('bringup: ROS_DOMAIN_ID was unset, using ')
    assert int(log.split('using ', 1)[1].split(';')[0]) != int(os.environ['ROS_DOMAIN_ID'])
    assert 'refusing to start: window' in log
    assert 'bringup: failed: monitor ended early with code 1' in log


# --- every episode, or a failure that says how many are missing ------------------------------

def test_bringup_delivers_every_episode(processes, tmp_path):
    quiet = tmp_path / 'quiet.yaml'
    quiet.write_text('monitor:\n  ros__parameters:\n    log_every: 1000\n')
    # More episodes than the monitor takes while the learner trains: it drains after the end.
    bringup = processes.start('bringup', '-m', 'aeq_ros.bringup', '--episodes', '3000',
                              '--params-file', str(quiet))
    assert bringup.wait(timeout=WAIT_S) == 0, output(bringup)
    log = output(bringup)
    assert ': 3000 of 3000 episodes (0 lost), overall success rate' in log, log
    assert 'missing' not in log


def budgeted_message(number, first_episode, budget):
    """Make an episode of run R with its run's first episode and budget, as a learner would."""
    message = episode_message('R', number, number % 2 == 0, 22, False)
    values = {pair.key: pair for pair in message.values}
    values['first_episode'].value, values['episodes'].value = str(first_episode), str(budget)
    return message


@pytest.mark.parametrize('numbers, code, words', [
    (list(range(5, 10)), 0, 'R: 5 of 5 episodes from episode 5 (0 lost)'),  # a resume
    ([5, 6, 8, 9], 1, 'run R: 1 of its 5 episodes never arrived'),
])
def test_the_monitor_says_how_many_episodes_never_arrived(client, processes, numbers, code,
                                                          words):
    namespace = f'/lost_check_{code}'
    monitor = start_monitor(processes, namespace, 'exit_when_done:=true')
    publisher, received = connect(client, namespace)
    for number in numbers:
        publisher.publish(budgeted_message(number, 5, 10))
    spin_until(client, lambda: monitor.poll() is not None, 15.0, 'the monitor to end itself')
    log = output(monitor)
    assert monitor.returncode == code and words in log, log
    assert ('missing' in log) == (code == 1), log  # a resume is not a gap


def test_a_slow_subscriber_gets_every_episode(client, processes):
    kept = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
    numbers = []
    client.node.create_subscription(
        DiagnosticStatus, '/slow/aeq/episode',
        lambda msg: numbers.append(episode_fields(msg)['episode']), kept)
    processes.start('gridmap', '-m', 'aeq_ros.nodes.gridmap', '--ros-args', '-r', '__ns:=/slow')
    learner = processes.start('learner', '-m', 'aeq_ros.nodes.learner', '--ros-args',
                              '-r', '__ns:=/slow', '-p', 'episodes:=12000',
                              '-p', 'min_episode_subscribers:=1', '-p', 'exit_when_done:=true')
    deadline, pause_at = time.monotonic() + 120.0, 2000
    while learner.poll() is None or len(numbers) < 12000:
        assert time.monotonic() < deadline, f'{len(numbers)} episodes; {output(learner)}'
        client.executor.spin_once(timeout_sec=0.01)
        if len(numbers) >= pause_at:
            pause_at += 2000
            time.sleep(1.0)  # the subscriber being slow is the subject, not synchronisation
    assert learner.returncode == 0, output(learner)
    assert numbers == list(range(12000))


def test_the_monitor_keeps_the_latest_runs_only(client, processes):
    monitor = start_monitor(processes, '/many_runs', 'log_every:=1000')
    publisher, received = connect(client, '/many_runs')
    runs = [f'run{index}' for index in range(MAX_RUNS + 4)] + ['run0', f'run{MAX_RUNS + 3}']
    for run_id in runs:
        publisher.publish(episode_message(run_id, 0, True, 22, False))
    spin_until(client, lambda: len(received.rates) >= len(runs), 15.0, 'every rate')
    assert processes.stop(monitor) == 0
    log = output(monitor)
    # run0 was forgotten (a new run, not a return); the latest run is still known.
    assert f'new run run0 after run run{MAX_RUNS + 3}' in log, log
    assert f'back to run run{MAX_RUNS + 3} after run run0' in log, log
    assert f'(and {MAX_RUNS + 4} earlier runs)' in log, log


def test_a_fifo_at_csv_path_neither_blocks_nor_is_touched(client, processes, tmp_path):
    fifo = tmp_path / 'episodes.csv'
    os.mkfifo(fifo)
    monitor = start_monitor(processes, '/fifo_check', f'csv_path:={fifo}')
    publisher, received = connect(client, '/fifo_check')
    publisher.publish(episode_message('run', 0, True, 22, False))
    spin_until(client, lambda: received.rates, 15.0, 'a success rate')
    monitor.send_signal(signal.SIGTERM)
    assert monitor.wait(timeout=WAIT_S) == 0 and fifo.is_fifo()
    assert f"cannot write '{fifo}', going on without CSV: {fifo} is a FIFO" in output(monitor)


def test_a_second_monitor_appends_to_its_csv(client, processes, tmp_path):
    csv_path = tmp_path / 'episodes.csv'
    for number in range(2):
        monitor = start_monitor(processes, '/append_check', f'csv_path:={csv_path}')
        publisher, received = connect(client, '/append_check')
        publisher.publish(episode_message(f'run{number}', 0, True, 22, False))
        spin_until(client, lambda: received.rates, 15.0, 'a success rate')
        assert processes.stop(monitor) == 0
        client.node.destroy_publisher(publisher)
    with open(csv_path, newline='', encoding='utf-8') as file:
        assert [row['run_id'] for row in csv.DictReader(file)] == ['run0', 'run1']
    other = tmp_path / 'notes.csv'
    other.write_text('my,own\n1,2\n')
    monitor = start_monitor(processes, '/append_check', f'csv_path:={other}')
    publisher, received = connect(client, '/append_check')  # it is up
    assert processes.stop(monitor) == 0
    assert 'not a CSV file of this monitor' in output(monitor)
    assert other.read_text() == 'my,own\n1,2\n'


def test_no_csv_field_can_start_a_line(client, processes, tmp_path):
    # A run_id that would put a command on a line of its own, or run one where it is; a peer
    # on the domain naming another file: refused (csv_path is set at start-up only).
    script = tmp_path / 'profile.sh'
    other = tmp_path / 'other.csv'
    monitor = start_monitor(processes, '/csv_escape', f'csv_path:={script}')
    publisher, received = connect(client, '/csv_escape')
    hostile = '\n$(touch pwned)\r\n\u2028x\\n'
    publisher.publish(episode_message(hostile, 0, True, 22, False))
    spin_until(client, lambda: received.rates, 15.0, 'a success rate')
    parameters = AsyncParameterClient(client.node, '/csv_escape/monitor')
    future = parameters.set_parameters([Parameter('csv_path', value=str(other))])
    spin_until(client, future.done, 15.0, 'the set_parameters answer')
    assert not future.result().results[0].successful
    assert 'read-only' in future.result().results[0].reason
    assert processes.stop(monitor) == 0
    lines = script.read_text(encoding='utf-8').split('\n')
    assert len(lines) == 3 and lines[2] == '', lines  # the header, one row, the last newline
    escaped = '\\x0a\\x24\\x28touch pwned\\x29\\x0d\\x0a\\u2028x\\x5cn'
    assert lines[1].startswith(escaped + ',0,'), lines
    with open(script, newline='', encoding='utf-8') as file:
        assert [row['run_id'] for row in csv.DictReader(file)] == [escaped]
    assert not other.exists()
    subprocess.run(['sh', str(script)], cwd=tmp_path, capture_output=True, timeout=60)
    assert not (tmp_path / 'pwned').exists()


def test_no_node_imports_from_the_working_folder(tmp_path):
    # A yaml.py (PyYAML's name, which every node imports) planted where bringup is started.
    hijacked = tmp_path / 'hijacked'
    for name in ('yaml', 'numpy'):
        (tmp_path / f'{name}.py').write_text(
            f'open({str(hijacked)!r}, "a").write("{name} imported\\n")\n'
            f'raise ImportError("the planted {name}.py")\n')
    bringup = os.path.join(os.path.dirname(sys.executable), 'bringup')
    done = subprocess.run([bringup], capture_output=True, text=True, env=ENV, cwd=tmp_path,
                          timeout=WAIT_S)
    assert done.returncode == 0, done.stdout + done.stderr
    assert not hijacked.exists(), hijacked.read_text()


def test_a_map_file_with_the_default_learner_warns_and_no_path_fails(tmp_path):
    params = tmp_path / 'start_goal.yaml'
    params.write_text('gridmap:\n  ros__parameters:\n    start: [-0.75, -0.25]\n'
                      '    goal: [1.75, 1.75]\n')
    done = subprocess.run([os.path.join(os.path.dirname(sys.executable), 'bringup'),
                           '--map-yaml', os.path.join(ROOT, 'test', 'data', 'ward.yaml'),
                           '--params-file', str(params), '--episodes', '2', '--seed', '0'],
                          capture_output=True, text=True, env=ENV, cwd=tmp_path, timeout=WAIT_S)
    log = done.stdout + done.stderr
    assert 'msg_configs/learner_real_maps.yaml in your --params-file' in done.stderr, log
    assert done.returncode == 1, log
    assert 'finished without a plan: NO_VALID_PATH' in log, log
    assert 'learner' in done.stdout.splitlines()[-1]


def test_a_monitor_with_a_run_tag_counts_only_its_own_runs(client, processes):
    # Another learner on the domain finishes a run first: bringup's monitor must not end on it.
    # It holds the episodes until this client's rate reader has matched (as bringup's monitor
    # waits for its recorder): else, with slow discovery, it ends before the reader is known.
    monitor = start_monitor(processes, '/tagged', 'exit_when_done:=true', 'run_tag:=mine',
                            'min_rate_subscribers:=1')
    publisher, received = connect(client, '/tagged')
    for number in range(3):
        message = budgeted_message(number, 0, 3)
        next(pair for pair in message.values if pair.key == 'run_id').value = 'theirs-1'
        publisher.publish(message)
    spin_until(client, lambda: 'ignoring the episodes of run theirs-1' in output(monitor), 15.0,
               'the foreign run to be ignored')
    assert monitor.poll() is None and received.rates == []
    for number in range(3):
        message = budgeted_message(number, 0, 3)
        next(pair for pair in message.values if pair.key == 'run_id').value = 'mine-1'
        publisher.publish(message)
    assert monitor.wait(timeout=WAIT_S) == 0, output(monitor)
    # It ended only once its readers had its last rate.
    spin_until(client, lambda: len(received.rates) == 3, 15.0, 'the three rates of mine-1')
    assert 'mine-1: 3 of 3 episodes (0 lost)' in output(monitor)
    assert output(monitor).count('ignoring the episodes of run theirs-1') == 1
