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
The contract every registered algorithm keeps, as Gymnasium's env_checker checks every env.

Each test runs over ``REGISTRY``: an entry is tested by being registered. Same seed, same run;
chunks give the run one call gives; the plan is a path of legal moves from the start to the
goal; cells the learner never reached change nothing it learns; a checkpoint resumes the run
where the entry says it resumes (and is refused with a reason where it does not); bad settings
are refused with reasons. That compiled code equals plain Python is checked in
test/system/test_compiled_vs_plain.py, over the same registry.
"""

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.algorithms import REGISTRY
from aeq_ros.core.learning.kernel import C_HEAP_SIZE
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.generators import random_map
from aeq_ros.core.maps.grid import Grid, MOVE_COL_OFFSETS, MOVE_ROW_OFFSETS
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.storage.checkpoint import CheckpointError, resume, save_checkpoint
import numpy as np
import pytest

NAMES = sorted(REGISTRY)
SHORT = {'episodes': 80, 'T1': 20, 'T2': 20, 'T3': 40, 'planning_steps': 3}
SCENE1 = load_scene('scene1')


def config(name, **settings):
    """Return a short run of algorithm ``name``, ``settings`` over ``SHORT``."""
    return LearnerConfig(algorithm=name, **{**SHORT, **settings})


def learned(trainer):
    """
    Return what a run learned and did: its state arrays and its per-episode history.

    Entries of an array that the learner has not written yet (a search allocates its arrays
    empty) are left out: untried moves of the model, cells never queued or reached.
    """
    if trainer.spec.lasting:  # its state is its session's tree: what it made certain, valued
        arrays = {'certain': trainer.learned_cells(), 'values': trainer.value_table().copy()}
    else:
        arrays = {name: np.array(value) for name, value in trainer.state_arrays().items()
                  if name not in ('elapsed_s', 'rng_state')}
    if 'model_terminal' in arrays:
        tried = trainer.state.model_terminal >= 0
        arrays['model_next'] = arrays['model_next'][tried]
        arrays['model_reward'] = arrays['model_reward'][tried]
    if 'heap' in arrays:
        queued = trainer.state.heap_position >= 0
        arrays['heap'] = arrays['heap'][:trainer.counters[C_HEAP_SIZE]]
        arrays['heap_priority'] = arrays['heap_priority'][queued]
        reached = trainer.state.heap_position != -1
        if 'cost_to_come' in arrays:  # a search: written for the cells it reached
            arrays['cost_to_come'] = arrays['cost_to_come'][reached]
            reached[trainer.grid.start[0] * trainer.grid.cols + trainer.grid.start[1]] = False
            arrays['parent'] = arrays['parent'][reached]  # the start has none
    for name, values in trainer.history.items():
        if name != 'elapsed_s':
            arrays[f'history {name}'] = values[:trainer.episode].copy()
    return arrays


def assert_same(first, second):
    assert first.keys() == second.keys()
    for name in first:
        assert np.array_equal(first[name], second[name]), name


@pytest.mark.parametrize('name', NAMES)
def test_the_same_seed_gives_the_same_run(name):
    runs = []
    for _ in range(2):
        trainer = new_trainer(SCENE1, config(name, seed=7))
        trainer.train()
        runs.append(trainer)
    assert runs[0].episode > 0
    assert_same(learned(runs[0]), learned(runs[1]))
    assert runs[0].final_path() == runs[1].final_path()


@pytest.mark.parametrize('name', NAMES)
def test_chunks_give_the_run_one_call_gives(name):
    whole = new_trainer(SCENE1, config(name, seed=3))
    whole.train()
    chunked = new_trainer(SCENE1, config(name, seed=3))
    while not chunked.finished:
        chunked.train(7)
    assert chunked.episode == whole.episode
    assert_same(learned(whole), learned(chunked))


def legal_moves(path, grid, moves):
    """Whether each step of ``path`` is one of the first ``moves`` moves onto a free cell."""
    offsets = set(zip(MOVE_ROW_OFFSETS[:moves].tolist(), MOVE_COL_OFFSETS[:moves].tolist()))
    for here, there in zip(path, path[1:]):
        step = (there[0] - here[0], there[1] - here[1])
        if step not in offsets or not grid.is_free(there):
            return False
        if step[0] and step[1] and not (grid.is_free((here[0], there[1]))
                                        and grid.is_free((there[0], here[1]))):
            return False  # a diagonal past a blocked corner
    return True


@pytest.mark.parametrize('connectivity', [4, 8])
@pytest.mark.parametrize('name', NAMES)
def test_the_plan_is_a_path_of_legal_moves_from_start_to_goal(name, connectivity):
    if connectivity == 8 and not REGISTRY[name].costs:
        pytest.skip(f'{name} plans on 4 moves only')
    grid = Grid(np.zeros((6, 6), dtype=bool), (0, 0), (5, 4))
    grid.blocked[2, 1:5] = True
    trainer = new_trainer(grid, LearnerConfig(algorithm=name, seed=1, connectivity=connectivity))
    trainer.train()
    path = trainer.final_path()
    assert path is not None, f'{name} found no path in {trainer.episode} episodes'
    assert path[0] == grid.start and path[-1] == grid.goal
    assert grid.is_free(path[0]) and legal_moves(path, grid, connectivity)


def near_learned(trainer):
    """
    Return every cell the learning could have read: the start, the learned cells, their rings.

    The environment reads the map only for the cell a move goes to (and, on a diagonal, the two
    corners beside it), and a learner learns in every cell it moves from, so the cells read lie
    within one move of a learned cell (``Trainer.learned_cells``) or are the start.
    """
    grid = trainer.grid
    near = np.zeros((grid.rows, grid.cols), dtype=bool)
    near[grid.start] = True
    for cell in np.flatnonzero(trainer.learned_cells()):
        row, col = divmod(int(cell), grid.cols)
        near[max(0, row - 1):row + 2, max(0, col - 1):col + 2] = True
    return near


@pytest.mark.parametrize('name', NAMES)
def test_cells_the_learner_never_reached_change_nothing(name):
    base = random_map(40, 40, 0.15, 5)
    goal = next(cell for cell in ((6, 7), (7, 6), (7, 7), (8, 8)) if not base.blocked[cell])
    grid = base.with_endpoints((0, 0), goal)
    settings = config(name, seed=3, episodes=40, T1=10, T2=10, T3=20)
    first = new_trainer(grid, settings)
    first.train()
    near = near_learned(first)
    assert (~near).sum() > 0.3 * near.size, 'the test needs cells left unreached'
    flipped = grid.blocked.copy()
    flipped[~near] = ~flipped[~near]  # another map wherever the learner never was
    second = new_trainer(Grid(flipped, grid.start, grid.goal, 'flipped'), settings)
    second.train()
    # The greedy path's bookkeeping may look past the learned cells; it never feeds back into
    # what is learned, so the learned arrays and the episodes are compared, and the final plan.
    first_arrays, second_arrays = learned(first), learned(second)
    for name_ in ('counters', 'path', 'best_path', 'history path_moves', 'history converged'):
        first_arrays.pop(name_, None), second_arrays.pop(name_, None)
    assert_same(first_arrays, second_arrays)
    path = first.final_path()
    if path is not None and all(near[cell] for cell in path):
        assert second.final_path() == path
    # The control: a wall on a cell the learner moved from (so entered) changes what it learns.
    entered = [divmod(int(cell), grid.cols) for cell in np.flatnonzero(first.learned_cells())]
    entered = [cell for cell in entered if cell not in (grid.start, grid.goal)]
    assert entered, f'{name} learned in no cell to wall off in the control'
    walled = grid.blocked.copy()
    walled[entered[len(entered) // 2]] = True
    third = new_trainer(Grid(walled, grid.start, grid.goal, 'walled'), settings)
    third.train()
    assert not all(np.array_equal(value, learned(third).get(key)) for key, value in
                   learned(first).items())


@pytest.mark.parametrize('name', NAMES)
def test_a_checkpoint_resumes_the_run_where_the_entry_says_it_resumes(name, tmp_path):
    spec = REGISTRY[name]
    settings = config(name, seed=4)
    whole = new_trainer(SCENE1, settings)
    whole.train()
    stopped = new_trainer(SCENE1, settings)
    stopped.train(min(10, max(1, whole.episode - 1)))
    path = str(tmp_path / 'run.npz')
    if spec.state is None:
        with pytest.raises(CheckpointError, match=f'{name} keeps no run state'):
            save_checkpoint(path, stopped)
        return
    save_checkpoint(path, stopped)
    resumed = new_trainer(SCENE1, settings)
    if not spec.resumable:
        with pytest.raises(CheckpointError, match=f'{name} does not resume'):
            resume(path, resumed)
        return
    assert resume(path, resumed) == stopped.episode
    resumed.train()
    assert resumed.episode == whole.episode
    later = learned(resumed)
    uninterrupted = learned(whole)
    for history in [key for key in uninterrupted if key.startswith('history ')]:
        # the history before a resume is not kept (Trainer.state_arrays)
        uninterrupted[history] = uninterrupted[history][stopped.episode:]
        later[history] = later[history][stopped.episode:]
    assert_same(uninterrupted, later)
    assert resumed.final_path() == whole.final_path()


BAD_SETTINGS = [('episodes', 0), ('gamma', 1.5), ('alpha_start', 0.0), ('step1', 0.6),
                ('connectivity', 6), ('inflation_radius', -1.0)]


@pytest.mark.parametrize('setting, value', BAD_SETTINGS)
@pytest.mark.parametrize('name', NAMES)
def test_bad_settings_are_refused_with_reasons(name, setting, value):
    bad = LearnerConfig(algorithm=name, **{setting: value})
    problems = bad.problems()
    assert problems and all(isinstance(problem, str) and problem for problem in problems)
    assert any(setting in problem for problem in problems), problems
    with pytest.raises(ValueError, match=setting):
        new_trainer(SCENE1, bad)


@pytest.mark.parametrize('name', NAMES)
def test_the_entry_refuses_with_reasons_and_accepts_its_defaults(name):
    spec = REGISTRY[name]
    assert LearnerConfig(algorithm=name).problems() == []
    assert spec.problems(LearnerConfig(algorithm=name)) == []
    for gamma in (0.0, 1.0):
        own = spec.problems(LearnerConfig(algorithm=name, gamma=gamma))
        assert all(isinstance(problem, str) and name in problem for problem in own), own
        assert LearnerConfig(algorithm=name, gamma=gamma).problems()[-len(own):] == own or \
            not own
    on_costs = LearnerConfig(algorithm=name, connectivity=8).problems()
    assert bool(on_costs) != spec.costs
    assert all(name in problem for problem in on_costs)


@pytest.mark.parametrize('name', NAMES)
def test_a_run_is_made_by_its_entry_and_holds_its_state_alone(name):
    spec = REGISTRY[name]
    trainer = new_trainer(SCENE1, config(name, seed=2))
    assert type(trainer) is spec.trainer_class()
    trainer.train()
    if spec.state is None:  # a lasting learner: its session keeps the state, the run none
        assert not hasattr(trainer, 'state')
        return
    assert type(trainer.state) is spec.state
    assert trainer.state._fields == spec.state_fields
    others = {field for entry in REGISTRY.values() if entry.state is not None
              for field in entry.state_fields} - set(spec.state_fields)
    assert not [field for field in others if hasattr(trainer, field)]
    assert set(trainer.state_arrays()) >= set(spec.state_fields)


@pytest.mark.parametrize('name', NAMES)
def test_a_run_of_another_class_is_refused_naming_the_maker(name):
    for other in {entry.trainer_class() for entry in REGISTRY.values()}:
        if other is not REGISTRY[name].trainer_class():
            with pytest.raises(ValueError, match='make it with new_trainer'):
                other(SCENE1, config(name))
