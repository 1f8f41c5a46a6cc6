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
Checkpoints: what is at the path stays, crafted values are refused, the size follows the map.

The core checks run without ROS; the rest start a real learner over real DDS and look at its
diagnostics, its log and the files it leaves.
"""

import json
import os
import signal
import subprocess
import sys
import zipfile

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.kernel import (C_BEST_MOVES, C_CONVERGENCE_EPISODE, C_HEAP_SIZE,
                                          C_PATH_MOVES, C_SEEN_PAIRS)
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.storage.checkpoint import (CheckpointError, kernel_problems, load_checkpoint,
                                             resume, save_checkpoint)
from aeq_ros.core.storage.checkpoint_lock import CheckpointPathError
from conftest import SCENE1, WAIT_S  # noqa: I100 (the tests' own modules)
from diagnostic_msgs.msg import DiagnosticStatus
from feeder import Feeder, states
import numpy as np
import pytest

DYNA = {'algorithm': 'dyna_aeq', 'episodes': 60, 'T1': 20, 'T2': 20, 'T3': 20, 'seed': 5}


def trained(done=40, **settings):
    """Return a Trainer on scene1 after ``done`` episodes."""
    trainer = new_trainer(SCENE1, LearnerConfig(**settings))
    trainer.train(done)
    return trainer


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


# --- the core ---------------------------------------------------------------------------------

def damaged(trainer, change):
    """Return the problems the kernel check finds in a copy of ``trainer`` after ``change``."""
    copy = new_trainer(trainer.grid, trainer.config)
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
    (lambda t: t.state.model_next.__setitem__((0, 0), 10**7), 'outside'),
    (lambda t: t.state.model_terminal.__setitem__((0, 0), 9), 'terminal flags'),
    (lambda t: t.state.seen_pairs.__setitem__(0, 10**8), 'do not match'),
    (lambda t: t.state.model_reward.__setitem__((0, 0), np.inf), 'rewards'),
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
    resumed = new_trainer(SCENE1, LearnerConfig(seed=9))
    assert resume(path, resumed) == 37
    resumed.train()
    whole = trained(300, seed=9)
    assert np.array_equal(resumed.q, whole.q)
    assert resumed.greedy_path() == whole.greedy_path()
    assert resumed.convergence_episode == whole.convergence_episode


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / 'learner.npz'
    os.mkfifo(fifo)
    with pytest.raises(CheckpointPathError, match='is a FIFO'):
        load_checkpoint(str(fifo))
    with pytest.raises(CheckpointPathError, match='is a FIFO'):
        save_checkpoint(str(fifo), trained(5))
    assert fifo.is_fifo()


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
    assert learner.process.wait(timeout=WAIT_S) == 0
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
    (tmp_path / 'learner.npz.lock').write_text('node /killed, pid 7\n'
                                               'temporary .learner.npz.tmp-cut-short\n')
    for wrong_seed, kept in ((11, 'learner.npz.rejected'), (12, 'learner.npz.rejected.1')):
        save_checkpoint(str(path), trained(20, seed=wrong_seed))
        learner, _ = run_learner(start_node, client, {'checkpoint_path': str(path),
                                                      'exit_when_done': True})
        assert learner.process.wait(timeout=WAIT_S) == 0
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
    assert learner.process.wait(timeout=WAIT_S) == 0, learner.output()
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
    assert learner.process.wait(timeout=WAIT_S) == 0
    meta, _ = load_checkpoint(str(path))
    assert meta['episode'] >= 1000
    assert os.path.getsize(path) < 50_000  # the map's state, not a million episodes' history


# --- what the learner did not write stays -----------------------------------------------------

def session_on(path):
    """Return a planning session on scene1 that keeps its checkpoints at ``path``."""
    from aeq_ros.core.config import LearnerNodeConfig
    from aeq_ros.core.serving.session import PlanningSession
    made = PlanningSession(LearnerConfig(episodes=60, seed=2),
                           LearnerNodeConfig(checkpoint_path=str(path), checkpoint_every=20))
    made.blocked, made.start, made.goal = SCENE1.blocked, SCENE1.start, SCENE1.goal
    return made


def test_a_file_that_is_not_a_checkpoint_is_never_replaced_nor_moved(tmp_path):
    users = tmp_path / 'notes.txt'
    users.write_text('my notes\n')
    made = session_on(users)
    run = made.begin()
    assert run.resumed_from is None and 'is not an aeq_ros checkpoint' in run.checkpoint_error
    assert 'my notes' not in run.checkpoint_error
    made.train_for(60.0)
    assert users.read_text() == 'my notes\n'
    assert sorted(os.listdir(tmp_path)) == ['notes.txt', 'notes.txt.lock']


def test_a_path_set_at_run_time_never_replaces_what_is_there(tmp_path):
    made = session_on('')
    made.begin()
    for users in (tmp_path / 'notes.txt', tmp_path / 'another_runs.npz'):
        if users.suffix == '.npz':
            save_checkpoint(str(users), trained(20, seed=8))  # even a checkpoint of another run
        else:
            users.write_text('my notes\n')
        before = users.read_bytes()
        made.node_config.checkpoint_path = str(users)
        assert 'did not write' in made.save()
        assert users.read_bytes() == before
    fresh = tmp_path / 'new.npz'
    made.node_config.checkpoint_path = str(fresh)
    assert made.save() is None and made.save() is None  # its own file: replaced
    assert load_checkpoint(str(fresh))[0]['seed'] == 2


# --- a checkpoint is data, not trust ----------------------------------------------------------

SWEEPING = {'algorithm': 'prioritized_sweeping', 'episodes': 60, 'seed': 3,
            'planning_steps': 1}


def pending_heap(settings=SWEEPING):
    """Return a prioritized_sweeping trainer on scene1 with three backups queued, in order."""
    trainer = new_trainer(SCENE1, LearnerConfig(**settings))
    trainer.train(20)
    trainer.state.heap_position[trainer.state.heap[:trainer.counters[C_HEAP_SIZE]]] = -1
    trainer.state.heap[:3] = (5, 7, 9)
    trainer.state.heap_position[[5, 7, 9]] = (0, 1, 2)
    trainer.state.heap_priority[[5, 7, 9]] = (-3.0, -2.0, -1.0)  # min_heap: most urgent lowest
    trainer.counters[C_HEAP_SIZE] = 3
    return trainer


def duplicate_first(trainer):
    """Queue the first state of the heap twice."""
    size = int(trainer.counters[C_HEAP_SIZE])
    trainer.state.heap[size] = trainer.state.heap[0]
    trainer.counters[C_HEAP_SIZE] = size + 1


def full_of_copies(trainer):
    """Mark the heap full, every slot the same state."""
    trainer.state.heap[:] = trainer.state.heap[0]
    trainer.counters[C_HEAP_SIZE] = trainer.state.heap.size


@pytest.mark.parametrize('change, words', [
    (duplicate_first, 'more than once'),
    (full_of_copies, 'more than once'),
    (lambda t: t.counters.__setitem__(C_HEAP_SIZE, t.state.heap.size + 1), 'at most'),
])
def test_a_queue_is_a_set_of_distinct_states(change, words):
    trainer = pending_heap()
    assert kernel_problems(trainer) == []
    found = damaged(trainer, change)
    assert any(words in problem for problem in found), found


def through_a_wall(trainer):
    """Make the greedy path go through an obstacle beside it."""
    moves = int(trainer.counters[C_PATH_MOVES])
    for index in range(1, moves):
        row, col = trainer.path[index]
        before, after = tuple(trainer.path[index - 1]), tuple(trainer.path[index + 1])
        for wall in ((row - 1, col), (row + 1, col), (row, col - 1), (row, col + 1)):
            if wall not in (before, after) and 0 <= wall[0] < trainer.grid.rows and \
                    0 <= wall[1] < trainer.grid.cols and trainer.grid.blocked[wall]:
                trainer.path[index] = wall
                return
    raise AssertionError('no obstacle beside the path')


@pytest.mark.parametrize('change', [
    through_a_wall,
    lambda t: (t.counters.__setitem__(C_PATH_MOVES, 1), t.path.__setitem__(1, t.grid.goal)),
    lambda t: t.counters.__setitem__(C_PATH_MOVES, t.counters[C_PATH_MOVES] - 1),
    lambda t: t.path.__setitem__(2, t.path[0]),
    lambda t: (t.counters.__setitem__(C_BEST_MOVES, 1), t.best_path.__setitem__(1, t.grid.goal)),
])
def test_a_finished_path_is_a_path_from_the_start_to_the_goal(change):
    words = 'is no path: not over free cells'
    trainer = trained(300, seed=4)
    assert kernel_problems(trainer) == []
    found = damaged(trainer, change)
    assert any(words in problem for problem in found), found


def saved_arrays(path):
    """Return the arrays of a saved checkpoint."""
    with np.load(path, allow_pickle=False) as archive:
        return {name: archive[name].copy() for name in archive.files}


def deep_meta(arrays):
    """Nest the metadata deeper than the JSON reader can follow."""
    arrays['meta'] = np.array('[' * 100_000 + ']' * 100_000)


def huge_rng(arrays):
    """Put an integer in the random state that the Generator cannot hold."""
    state = json.loads(str(arrays['rng_state']))
    state['state']['state'] = 2**200
    arrays['rng_state'] = np.array(json.dumps(state))


@pytest.mark.parametrize('damage, words', [(deep_meta, 'RecursionError'),
                                           (huge_rng, 'damaged')])
def test_any_error_while_loading_sets_the_file_aside(tmp_path, damage, words):
    path = tmp_path / 'learner.npz'
    made = session_on(path)
    save_checkpoint(str(path), trained(20, episodes=60, seed=2))
    arrays = saved_arrays(path)
    damage(arrays)
    np.savez(path, **arrays)
    run = made.begin()
    assert run.resumed_from is None and words in run.checkpoint_note, run.checkpoint_note
    assert 'set aside' in run.checkpoint_note and (tmp_path / 'learner.npz.rejected').exists()
    assert made.trainer.episode == 0


def test_a_zip_bomb_is_refused_before_it_is_decompressed(tmp_path):
    path = tmp_path / 'learner.npz'
    save_checkpoint(str(path), trained(20))
    arrays = saved_arrays(path)
    bomb = tmp_path / 'bomb.npz'
    with zipfile.ZipFile(bomb, 'w', zipfile.ZIP_DEFLATED) as archive:
        for name, array in arrays.items():
            with archive.open(f'{name}.npy', 'w') as member:
                np.lib.format.write_array(member, array)
        with archive.open('zzz.npy', 'w', force_zip64=True) as member:  # 256 MB of zeros
            np.lib.format.write_array(member, np.zeros(2**25))
    assert bomb.stat().st_size < 1_000_000
    with pytest.raises(CheckpointError, match='more than a checkpoint|compressed'):
        resume(str(bomb), new_trainer(SCENE1, LearnerConfig()))


# --- fuzzing every array, with numba's bounds checks on ---------------------------------------

FUZZ_GRID = np.array([[0, 0, 0, 0, 0], [0, 1, 1, 0, 1], [0, 0, 0, 0, 0], [1, 0, 1, 1, 0]],
                     dtype=bool)


def _fuzz_values(array, cells):
    """Yield the values to write into an array: the kernel's bounds, far outside, the others."""
    if array.dtype.kind == 'f':
        yield from (np.nan, np.inf, -np.inf, -1.0, 1e308)
    elif array.dtype.kind in 'iu':
        info = np.iinfo(array.dtype)
        for value in (-1, -2, 0, 1, 2, 4, cells - 1, cells, cells * 4, -cells, info.max,
                      info.min):
            if info.min <= value <= info.max:
                yield value
    if array.size:
        yield array.flat[0]  # a copy of another entry: duplicates in the queue, loops in paths


def copies_in_the_queue(arrays):
    """Yield queues that hold one state several times, their positions agreeing as they can."""
    if 'heap' not in arrays:  # a learner without a queue saves none (its state_fields)
        return
    heap, size = arrays['heap'], int(arrays['counters'][C_HEAP_SIZE])
    for count in (size + 2, heap.size):  # a duplicate; a queue marked full, all copies
        if heap.size < 2 or count > heap.size:
            continue
        changed = dict(arrays, heap=heap.copy(), heap_position=np.full_like(heap, -1),
                       counters=arrays['counters'].copy())
        changed['heap'][:count] = 3
        changed['heap_position'][3] = count - 1
        changed['counters'][C_HEAP_SIZE] = count
        yield f'the state 3 {count} times in the queue', changed


def fuzzed(arrays, cells):
    """Yield (what, arrays) with one array of a checkpoint changed, every way at every place."""
    yield from copies_in_the_queue(arrays)
    for name, array in arrays.items():
        if array.dtype.kind in 'US':  # the metadata and the random state: JSON texts
            for text in ('', '{}', '[]', 'null', '{"state": {"state": -1, "inc": 2}}',
                         '[' * 10_000):
                yield f'{name}={text[:20]!r}', dict(arrays, **{name: np.array(text)})
            continue
        yield f'{name} shortened', dict(arrays, **{name: array.ravel()[:-1]})
        yield f'{name} as float32', dict(arrays, **{name: array.astype(np.float32)})
        places = sorted({0, array.size // 2, array.size - 1}) if array.size else []
        for value in list(_fuzz_values(array, cells)):
            changed = array.copy()
            changed[...] = value
            yield f'{name} all {value}', dict(arrays, **{name: changed})
            for place in places:
                changed = array.copy()
                changed.flat[place] = value
                yield f'{name}[{place}] = {value}', dict(arrays, **{name: changed})


def fuzz_every_array(folder: str) -> None:
    """Resume every learner from every changed checkpoint and train on: nothing but a refusal."""
    from aeq_ros.core.learning.algorithms import REGISTRY
    from aeq_ros.core.maps.grid import Grid
    grid = Grid(FUZZ_GRID, (0, 0), (3, 4))
    path, failures, accepted, tried = os.path.join(folder, 'fuzzed.npz'), [], 0, 0
    # A learner whose session keeps its state saves none (save_checkpoint refuses it).
    for algorithm in [name for name, spec in REGISTRY.items() if spec.state is not None]:
        config = LearnerConfig(algorithm=algorithm, episodes=40, T1=10, T2=10, T3=20, seed=1)
        trainer = new_trainer(grid, config)
        trainer.train(3)  # early: prioritized_sweeping is certain of its path after a few
        save_checkpoint(path, trainer)
        for what, arrays in fuzzed(saved_arrays(path), grid.rows * grid.cols):
            np.savez(path, **arrays)
            tried += 1
            resumed = new_trainer(grid, config)
            try:
                resume(path, resumed)
            except CheckpointError:
                continue
            except Exception as error:  # noqa: B902 (any other kind escapes the learner)
                failures.append(f'{algorithm}, {what}: resume raised {error!r}')
                continue
            accepted += 1
            if what.startswith('the state 3'):  # self-healing at times, overflowing at others
                failures.append(f'{algorithm}: {what} was accepted')
            try:
                resumed.train()
                resumed.final_path()
            except Exception as error:  # noqa: B902 (IndexError: the kernel left its arrays)
                failures.append(f'{algorithm}, {what}: training raised {error!r}')
    print(f'{tried} checkpoints tried, {accepted} accepted, {len(failures)} failures')
    assert not failures, '\n'.join(failures[:40])


def test_no_checkpoint_makes_the_kernel_leave_its_arrays(tmp_path):
    # A process of its own: numba compiles the kernel afresh with bounds checks (IndexError
    # instead of memory corruption), in a cache of its own.
    env = dict(os.environ, NUMBA_BOUNDSCHECK='1', AEQ_ROS_CACHE_DIR=str(tmp_path / 'numba'))
    here = os.path.dirname(os.path.abspath(__file__))
    done = subprocess.run(
        [sys.executable, '-P', '-c', 'import sys; sys.path[:0] = sys.argv[1:3]; '
         'from test_checkpoint import fuzz_every_array; fuzz_every_array(sys.argv[3])',
         here, os.path.dirname(here), str(tmp_path)],
        capture_output=True, text=True, env=env, timeout=1200)
    assert done.returncode == 0, (done.stdout + done.stderr)[-6000:]
    assert ' accepted, 0 failures' in done.stdout
