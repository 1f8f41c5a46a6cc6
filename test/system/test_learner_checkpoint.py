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
Checkpoints of a real learner: what is at the path stays, crafted ones are refused, it stays small.

Each test starts a real learner over real DDS and looks at its diagnostics, its log and the files
it leaves.
"""

import json
import os
import signal

from aeq_ros.core.checkpoint import load_checkpoint, save_checkpoint
from aeq_ros.core.kernel import C_SEEN_PAIRS
from conftest import DYNA, trained
from diagnostic_msgs.msg import DiagnosticStatus
from feeder import Feeder, SCENE1, states
import numpy as np
import pytest


def errors(client, words):
    """Return the learner's ERROR states that contain ``words``."""
    return [status.message for status in states(client)
            if status.level == DiagnosticStatus.ERROR and words in status.message]


def run_learner(start_node, client, parameters, namespace=None):
    """Start a learner, give it scene1, wait until it has finished; return it and the feeder."""
    learner = start_node('learner', dict({'min_episode_subscribers': 1}, **parameters),
                         namespace=namespace)
    feeder = Feeder(client(namespace))
    feeder.connect()
    feeder.send(SCENE1)
    feeder.wait_state('finished', 'the run to finish')
    return learner, feeder


# --- a real learner ---------------------------------------------------------------------------

def make_directory(path):
    path.mkdir()
    (path / 'notes.txt').write_text('mine')


def make_symlink(path):
    (path.parent / 'target.txt').write_text('mine')
    path.symlink_to(path.parent / 'target.txt')


def make_fifo(path):
    os.mkfifo(path)


@pytest.mark.parametrize('make, kind', [(make_directory, 'a directory'),
                                        (make_symlink, 'a symbolic link'),
                                        (make_fifo, 'a FIFO')])
def test_what_is_at_the_checkpoint_path_stays(start_node, client, tmp_path, make, kind):
    folder = tmp_path / 'data'
    folder.mkdir()
    path = folder / 'learner.npz'
    make(path)
    before = sorted(os.listdir(folder))
    learner, feeder = run_learner(start_node, client, {'checkpoint_path': str(path),
                                                       'episodes': 120,
                                                       'checkpoint_every': 20})
    learner.process.send_signal(signal.SIGTERM)
    assert learner.process.wait(20) == 0
    log = learner.output()
    assert errors(feeder.client, kind), log
    assert log.count(f'is {kind}, not a regular file') == 1, log  # once, not every 20 episodes
    assert sorted(os.listdir(folder)) == sorted(before + ['learner.npz.lock'])
    if kind == 'a directory':
        assert (path / 'notes.txt').read_text() == 'mine'
    elif kind == 'a symbolic link':
        assert path.is_symlink() and (folder / 'target.txt').read_text() == 'mine'
    else:
        assert path.is_fifo()


def test_rejected_checkpoints_are_all_kept_and_stale_temporaries_removed(start_node, client,
                                                                         tmp_path):
    path = tmp_path / 'learner.npz'
    stale = tmp_path / '.learner.npz.tmp-cut-short'
    stale.write_bytes(b'half a checkpoint')
    for wrong_seed, kept in ((11, 'learner.npz.rejected'), (12, 'learner.npz.rejected.1')):
        save_checkpoint(str(path), trained(20, seed=wrong_seed))
        learner, _ = run_learner(start_node, client, {'checkpoint_path': str(path),
                                                      'exit_when_done': True})
        assert learner.process.wait(30) == 0
        assert 'belongs to another run' in learner.output()
        meta, _ = load_checkpoint(str(tmp_path / kept))
        assert meta['seed'] == wrong_seed
    assert load_checkpoint(str(tmp_path / 'learner.npz.rejected'))[0]['seed'] == 11
    assert load_checkpoint(str(path))[0]['episode'] == 300
    assert not stale.exists()


def test_a_second_learner_on_the_same_path_writes_nothing(start_node, client, tmp_path):
    path = tmp_path / 'learner.npz'
    first = start_node('learner', {'seed': 1, 'checkpoint_path': str(path), 'episodes': 100000,
                                   'checkpoint_every': 50, 'episode_period_s': 0.002,
                                   'min_episode_subscribers': 1}, namespace='/first')
    watch = Feeder(client('/first'))
    watch.connect()
    watch.send(SCENE1)
    watch.client.wait_for(lambda: path.exists(), what="the first learner's checkpoint")
    second, feeder = run_learner(start_node, client, {'seed': 2, 'checkpoint_path': str(path),
                                                      'episodes': 200}, namespace='/second')
    refusal = errors(feeder.client, 'in use by another learner')
    assert refusal and 'node /first/learner' in refusal[0], second.output()
    assert second.stop() == 0
    assert first.alive()
    assert json.loads(str(np.load(path)['meta']))['seed'] == 1


@pytest.mark.parametrize('damage', [
    lambda arrays: arrays['counters'].__setitem__(C_SEEN_PAIRS, 2**40),
    lambda arrays: arrays['q'].__setitem__(slice(None), np.nan),
    lambda arrays: arrays['model_next'].__setitem__((0, 0), -(2**40)),
])
def test_a_crafted_checkpoint_is_refused_before_the_first_step(start_node, client, tmp_path,
                                                               damage):
    path = tmp_path / 'learner.npz'
    save_checkpoint(str(path), trained(30, **DYNA))
    with np.load(path, allow_pickle=False) as archive:
        arrays = {name: archive[name].copy() for name in archive.files}
    damage(arrays)
    np.savez(path, **arrays)
    learner, feeder = run_learner(start_node, client, dict(DYNA, checkpoint_path=str(path),
                                                           exit_when_done=True))
    assert learner.process.wait(30) == 0, learner.output()
    assert 'is damaged' in learner.output() and 'Traceback' not in learner.output()
    assert (tmp_path / 'learner.npz.rejected').exists()


def test_write_errors_go_to_diagnostics_once(start_node, client, tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a folder')
    learner, feeder = run_learner(start_node, client, {
        'checkpoint_path': str(blocker / 'learner.npz'), 'checkpoint_every': 10})
    assert errors(feeder.client, f'cannot write the checkpoint {blocker}/learner.npz')
    assert learner.output().count('cannot write the checkpoint') == 1, learner.output()
    assert learner.stop() == 0


def test_a_large_budget_keeps_the_checkpoint_small(start_node, client, tmp_path):
    path = tmp_path / 'learner.npz'
    learner = start_node('learner', {'checkpoint_path': str(path), 'episodes': 1_000_000,
                                     'checkpoint_every': 50, 'min_episode_subscribers': 1})
    feeder = Feeder(client())
    feeder.connect()
    feeder.send(SCENE1)
    feeder.client.wait_for(lambda: len(feeder.episodes) >= 1000, what='1000 episodes')
    learner.process.send_signal(signal.SIGTERM)
    assert learner.process.wait(30) == 0
    meta, _ = load_checkpoint(str(path))
    assert meta['episode'] >= 1000
    assert os.path.getsize(path) < 50_000  # the map's state, not a million episodes' history
