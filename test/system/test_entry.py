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
The shared node entry point: clean ends on SIGTERM, and the start-up mistakes it points out.

Each node is started several times at once and each copy is sent SIGTERM at its own moment, from
the imports through construction (the learner compiles its kernel) to spinning, and again while
the node is busy: the learner training, the monitor flooded with episodes.
"""

import os
import signal
import subprocess
import sys
import time

from aeq_ros.core.learning.trainer import EpisodeResult
from aeq_ros.messages.episodes import episode_status
from builtin_interfaces.msg import Time
from conftest import WAIT_S, wait_until
from diagnostic_msgs.msg import DiagnosticStatus
from feeder import EVERY, Feeder, latest_state, SCENE1, states
import pytest
from rosgraph_msgs.msg import Clock

DELAYS_S = (0.1, 0.3, 0.6, 0.9, 1.2, 1.6, 2.0)


def catches_sigterm(pid):
    """
    Whether the process has a SIGTERM handler (bit 15 of SigCgt in /proc/PID/status).

    Before the interpreter has imported aeq_ros.nodes (0.1 to 0.3 s, more with several
    starting at once), the signal's default action ends the process: the one other end allowed.
    """
    with open(f'/proc/{pid}/status') as status:
        mask = next(int(line.split()[1], 16) for line in status if line.startswith('SigCgt'))
    return bool(mask & (1 << (signal.SIGTERM - 1)))


def ended_cleanly(node, timeout=30.0):
    """Return (exit code, output) once the node ends; the output must hold no traceback."""
    code = node.process.wait(timeout)
    return code, node.output()


@pytest.mark.parametrize('name', ['gridmap', 'learner', 'monitor'])
def test_sigterm_at_any_moment_of_start_up(start_node, name):
    nodes = [start_node(name) for _ in DELAYS_S]
    began, caught = time.monotonic(), []
    for node, delay in zip(nodes, DELAYS_S):
        time.sleep(max(0.0, began + delay - time.monotonic()))  # the moments are the subject
        caught.append(catches_sigterm(node.process.pid))
        node.process.send_signal(signal.SIGTERM)
    assert caught[-1], 'no node got as far as its imports in 2 s'
    for node, delay, handled in zip(nodes, DELAYS_S, caught):
        code, output = ended_cleanly(node)
        allowed = (0,) if handled else (0, -signal.SIGTERM)
        assert code in allowed and 'Traceback' not in output, f'after {delay} s:\n{output}'


def episode(run_id, number):
    """Return one aeq/episode message."""
    result = EpisodeResult(number, number % 2 == 0, 20, -1.0, 0.5, 0.2, 22, False, 0.0)
    return episode_status('tester', run_id, result, 22, 'aeq')


def test_sigterm_under_load(start_node, client):
    monitors = [start_node('monitor', {'log_every': 1}, namespace=f'/busy{index}')
                for index in range(3)]
    learner = start_node('learner', {'episodes': 1_000_000})
    feeder = client()
    publishers = [feeder.node.create_publisher(DiagnosticStatus, f'/busy{index}/aeq/episode',
                                               EVERY) for index in range(3)]
    learning = Feeder(feeder)
    learning.connect()
    learning.send(SCENE1)
    learning.wait_state('training')
    feeder.wait_for(lambda: all(publisher.get_subscription_count() for publisher in publishers),
                    what='the monitors')
    for number in range(3000):
        for publisher in publishers:
            publisher.publish(episode('flood', number))
        if number in (500, 1500, 2900):  # each monitor is stopped while its queue is full
            node = monitors[(500, 1500, 2900).index(number)]
            node.process.send_signal(signal.SIGTERM)
    learner.process.send_signal(signal.SIGTERM)
    for node in monitors + [learner]:
        code, output = ended_cleanly(node)
        assert (code, 'Traceback' in output) == (0, False), output


def test_mistyped_parameters_are_named(start_node, tmp_path):
    params = tmp_path / 'typo.yaml'
    params.write_text('monitor:\n  ros__parameters:\n    widow: 5\n    window: 4\n')
    log_path = tmp_path / 'monitor-from-file.log'
    with open(log_path, 'w') as log:
        from_file = subprocess.Popen([sys.executable, '-m', 'aeq_ros.nodes.monitor',
                                      '--ros-args', '--params-file', str(params)],
                                     stdout=log, stderr=subprocess.STDOUT)
    try:  # the monitor started here is stopped whatever happens, so it cannot outlive the test
        learner = start_node('learner', {'episode': 5})
        monitor = start_node('monitor', {'log_evry': 3})
        for node, name in ((learner, 'episode'), (monitor, 'log_evry')):
            wait_for_words(node.output, node.alive,
                           f'ignoring parameters this node does not have: {name} (mistyped?')
            assert node.stop() == 0
        wait_for_words(log_path.read_text, lambda: from_file.poll() is None,
                       'ignoring parameters this node does not have: widow (mistyped?')
    finally:
        from_file.send_signal(signal.SIGINT)
        try:
            assert from_file.wait(timeout=WAIT_S) == 0
        finally:
            if from_file.poll() is None:
                from_file.kill()


def wait_for_words(output, alive, words, timeout=None):
    """Wait until ``output()`` holds ``words``, while ``alive()``."""
    def seen():
        assert alive(), output()
        return words in output()
    wait_until(seen, repr(words), timeout)


def test_use_sim_time_without_a_clock_is_said(start_node, client):
    start_node('learner', {'use_sim_time': True, 'min_episode_subscribers': 1})
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.client.wait_for(lambda: any('waiting for /clock' in status.message and
                                       status.level == DiagnosticStatus.WARN
                                       for status in states(feeder.client)),
                           what='the learner to say that it waits for /clock')
    clock = feeder.client.node.create_publisher(Clock, '/clock', 10)
    ticks = iter(range(1, 10**9))

    def time_goes_on():
        clock.publish(Clock(clock=Time(sec=next(ticks))))
        return 'finished' in latest_state(feeder.client)
    feeder.client.wait_for(time_goes_on, what='training on the simulated clock')


def test_an_end_that_hangs_is_cut_short_with_its_exit_code():
    script = ('import time\n'
              'from aeq_ros.nodes.entry import end_within\n'
              'end_within(0.5, 3)\n'
              'time.sleep(30)  # a teardown that hangs\n')
    began = time.monotonic()
    done = subprocess.run([sys.executable, '-c', script], timeout=25)
    assert done.returncode == 3 and time.monotonic() - began < 20


@pytest.mark.parametrize('arguments, words', [
    (['-p', 'gamma:=['], "Couldn't parse parameter override rule: '-p gamma:=['"),
    (['--params-file', '/nowhere/params.yaml'], "Couldn't parse params file"),
    (['-r', '__ns:=/ok/1abc'], "Couldn't parse remap rule"),
    (['-r', '__ns:=/a', 'b'], 'b'),
])
def test_a_command_line_ros_cannot_parse_ends_with_2_and_the_reason(arguments, words):
    done = subprocess.run([sys.executable, '-P', '-m', 'aeq_ros.nodes.monitor', '--ros-args',
                           *arguments], capture_output=True, text=True, timeout=WAIT_S)
    log = done.stdout + done.stderr
    assert done.returncode == 2, log
    assert 'refusing to start: ROS cannot use the command line: ' in log and words in log, log
    assert 'Traceback' not in log and '/project/src' not in log, log


def test_a_learner_cut_short_by_the_watchdog_says_so_and_its_checkpoint_stays_whole(
        client, tmp_path):
    from aeq_ros.core.storage.checkpoint import load_checkpoint
    checkpoint = tmp_path / 'learner.npz'
    arguments = [sys.executable, '-P', '-m', 'aeq_ros.nodes.learner', '--ros-args', '-p',
                 f'checkpoint_path:={checkpoint}', '-p', 'checkpoint_every:=1', '-p',
                 'episodes:=1000000', '-p', 'min_episode_subscribers:=1']
    # A watchdog of 0 s: it fires as the end begins, before or while the learner saves.
    env = dict(os.environ, AEQ_ROS_END_WATCHDOG_S='0')
    learner = subprocess.Popen(arguments, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True, env=env)
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.client.wait_for(lambda: len(feeder.episodes) >= 200 and checkpoint.exists(),
                           what='training with a checkpoint every episode')
    learner.send_signal(signal.SIGTERM)
    log = learner.communicate(timeout=WAIT_S)[0]
    assert learner.returncode == 1, log
    assert 'ended by the shutdown watchdog' in log and 'was cut short' in log, log
    assert load_checkpoint(str(checkpoint))[0]['episode'] > 0  # whole: the last one replaced
    # A temporary of the save cut short is named in the lock file: the next learner removes it.
    again = subprocess.run(arguments[:-2] + ['-p', 'episodes:=1', '-p', 'exit_when_done:=true'],
                           capture_output=True, text=True, timeout=60)
    assert 'finished 1 episodes' in again.stdout + again.stderr  # (no path in 1: exit 1)
    assert [name for name in os.listdir(tmp_path) if '.tmp-' in name] == [], again.stdout


def test_a_signal_while_bringup_imports_ends_it_quietly():
    # The signal comes while bringup's modules load (the first second of its console script):
    # it ends the process with 0 and no traceback, as the nodes' scripts do.
    script = ('import importlib, os, signal\n'
              'from aeq_ros.nodes import console\n'
              'real = importlib.import_module\n'
              'def interrupted(name, *rest):\n'
              '    if name == "aeq_ros.bringup":\n'
              '        os.kill(os.getpid(), signal.SIGINT)\n'
              '    return real(name, *rest)\n'
              'console.importlib.import_module = interrupted\n'
              'console.bringup()\n')
    done = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0 and 'Traceback' not in done.stderr, done.stderr
