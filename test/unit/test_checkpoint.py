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

"""Checkpoints in the core: crafted values are refused, the size follows the map, claims."""

import os

from aeq_ros.core.checkpoint import (CheckpointLock, CheckpointPathError, kernel_problems,
                                     load_checkpoint, resume, save_checkpoint)
from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.kernel import C_CONVERGENCE_EPISODE, C_PATH_MOVES, C_SEEN_PAIRS
from aeq_ros.core.learners import Trainer
from conftest import DYNA, SCENE1, trained
import numpy as np
import pytest


# --- the core ---------------------------------------------------------------------------------

def damaged(trainer, change):
    """Return the problems the kernel check finds in a copy of ``trainer`` after ``change``."""
    copy = Trainer(trainer.grid, trainer.config)
    copy.load_state_arrays({name: np.copy(value) for name, value in
                            trainer.state_arrays().items()})
    change(copy)
    return kernel_problems(copy)


@pytest.mark.parametrize('change, words', [
    (lambda t: t.q.__setitem__((3, 1), np.nan), 'not finite'),
    (lambda t: t.counters.__setitem__(C_SEEN_PAIRS, 10**9), 'remembered pairs'),
    (lambda t: t.counters.__setitem__(C_SEEN_PAIRS, -4), 'remembered pairs'),
    (lambda t: t.counters.__setitem__(C_PATH_MOVES, 10**6), 'path length'),
    (lambda t: (t.counters.__setitem__(C_PATH_MOVES, 1), t.path.__setitem__((1, 1), 99)),
     'leaves the map'),
    (lambda t: t.counters.__setitem__(C_CONVERGENCE_EPISODE, 10**6), 'convergence episode'),
    (lambda t: t.model_next.__setitem__((0, 0), 10**7), 'outside'),
    (lambda t: t.model_terminal.__setitem__((0, 0), 9), 'terminal flags'),
    (lambda t: t.seen_pairs.__setitem__(0, 10**8), 'do not match'),
    (lambda t: t.model_reward.__setitem__((0, 0), np.inf), 'rewards'),
    (lambda t: t.history['success'].__setitem__(t.episode - 1, 7), 'recent successes'),
])
def test_every_value_the_kernel_trusts_is_checked(change, words):
    trainer = trained(**DYNA)
    assert kernel_problems(trainer) == []
    found = damaged(trainer, change)
    assert any(words in problem for problem in found), found


def test_the_size_follows_the_map_not_the_budget(tmp_path):
    sizes = []
    for budget in (300, 5_000_000):
        trainer = trained(40, episodes=budget)
        save_checkpoint(str(tmp_path / f'{budget}.npz'), trainer)
        sizes.append(os.path.getsize(tmp_path / f'{budget}.npz'))
    assert sizes[1] - sizes[0] < 100 and sizes[1] < 50_000, sizes


def test_resume_is_bit_identical_with_the_small_checkpoint(tmp_path):
    path = str(tmp_path / 'learner.npz')
    save_checkpoint(path, trained(37, seed=9))
    resumed = Trainer(SCENE1, LearnerConfig(seed=9))
    assert resume(path, resumed) == 37
    resumed.train()
    whole = trained(300, seed=9)
    assert np.array_equal(resumed.q, whole.q)
    assert resumed.greedy_path() == whole.greedy_path()
    assert resumed.convergence_episode == whole.convergence_episode


def test_a_second_claim_names_the_first(tmp_path):
    path = str(tmp_path / 'learner.npz')
    stale = tmp_path / '.learner.npz.tmp-cut-short'
    stale.write_bytes(b'half')
    other = tmp_path / '.other.npz.tmp-in-use'
    other.write_bytes(b'another path')
    first = CheckpointLock(path, 'node /first')
    assert not stale.exists() and other.exists()
    with pytest.raises(CheckpointPathError, match=r'in use by another learner \(node /first, '):
        CheckpointLock(path, 'node /second')
    first.release()
    CheckpointLock(path, 'node /second').release()


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / 'learner.npz'
    os.mkfifo(fifo)
    with pytest.raises(CheckpointPathError, match='is a FIFO'):
        load_checkpoint(str(fifo))
    with pytest.raises(CheckpointPathError, match='is a FIFO'):
        save_checkpoint(str(fifo), trained(5))
    assert fifo.is_fifo()
