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

"""The claim on a checkpoint path: the second claimant told, stale temporaries gone."""

import os

from aeq_ros.core.storage.checkpoint_lock import CheckpointLock, CheckpointPathError
import pytest


def test_a_second_claim_names_the_first(tmp_path):
    path = str(tmp_path / 'learner.npz')
    stale = tmp_path / '.learner.npz.tmp-cut-short'
    stale.write_bytes(b'half')
    users = tmp_path / '.learner.npz.tmp-my-notes'
    users.write_bytes(b'mine')
    # What a learner killed while it wrote its temporary leaves in the lock file.
    (tmp_path / 'learner.npz.lock').write_text('node /killed, pid 7\n'
                                               'temporary .learner.npz.tmp-cut-short\n')
    first = CheckpointLock(path, 'node /first')
    assert not stale.exists() and users.read_bytes() == b'mine'
    with pytest.raises(CheckpointPathError, match=r'in use by another learner \(node /first, '):
        CheckpointLock(path, 'node /second')
    first.release()
    CheckpointLock(path, 'node /second').release()


def test_a_lock_path_that_is_not_a_lock_is_left_as_it_is(tmp_path):
    path = str(tmp_path / 'learner.npz')
    lock = tmp_path / 'learner.npz.lock'
    lock.write_text('DB_PASSWORD=hunter2\n')
    with pytest.raises(CheckpointPathError, match='not a checkpoint lock file') as refused:
        CheckpointLock(path, 'node /learner')
    assert 'hunter2' not in str(refused.value)
    assert lock.read_text() == 'DB_PASSWORD=hunter2\n'
    lock.unlink()
    linked = tmp_path / 'somebody_elses'
    linked.write_text('')  # empty, as a fresh lock file is: the link alone is the danger
    os.link(linked, lock)
    with pytest.raises(CheckpointPathError, match='other hard links'):
        CheckpointLock(path, 'node /learner')
    assert linked.read_text() == ''
