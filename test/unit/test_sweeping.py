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


"""prioritized_sweeping: optimistic values, the model's backups, certainty, blindness."""

from aeq_ros.core.config import derive_for_grid, LearnerConfig
from aeq_ros.core.learning.kernel import C_HEAP_SIZE
from aeq_ros.core.learning.paths import is_valid_path
from aeq_ros.core.learning.sweeping import _pop, _push, optimistic_q, UNKNOWN, UNTRIED_MARGIN
from aeq_ros.core.learning.trainer import new_trainer, warm_up
from aeq_ros.core.maps.environment import REWARD_OTHERWISE
from aeq_ros.core.maps.grid import ACTION_COL_OFFSETS, ACTION_ROW_OFFSETS, Grid
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.core.storage.checkpoint import (CheckpointError, kernel_problems, resume,
                                             save_checkpoint)
import numpy as np
import pytest


def sweeping(grid, seed=0, **settings):
    """Return a prioritized_sweeping trainer with the preset's settings for the grid."""
    config = LearnerConfig(**{'algorithm': 'prioritized_sweeping', 'derive_from_map': True,
                              'planning_steps': 0, 'seed': seed, **settings})
    return new_trainer(grid, derive_for_grid(config, grid.rows, grid.cols)[0])


def test_optimistic_values_are_the_obstacle_free_optimum():
    rows, cols, goal, gamma = 4, 5, (1, 3), 0.9
    q = optimistic_q(rows, cols, goal[0], goal[1], gamma).reshape(rows, cols, 4)
    # Value iteration on the empty grid with the base reward (goal 1, border -0.1, moves 0).
    value = np.zeros((rows, cols))
    for _ in range(200):
        best = np.full((rows, cols), -np.inf)
        for action in range(4):
            for row in range(rows):
                for col in range(cols):
                    if (row, col) == goal:
                        continue
                    nr, nc = row + ACTION_ROW_OFFSETS[action], col + ACTION_COL_OFFSETS[action]
                    if not (0 <= nr < rows and 0 <= nc < cols):
                        backed = REWARD_OTHERWISE + gamma * value[row, col]
                    elif (nr, nc) == goal:
                        backed = 1.0
                    else:
                        backed = gamma * value[nr, nc]
                    best[row, col] = max(best[row, col], backed)
        best[goal] = 0.0
        value = best
    assert np.allclose(q.max(axis=2), value, rtol=10 * UNTRIED_MARGIN, atol=1e-12)
    assert (q.max(axis=2) <= value + 1e-15).all()  # untried moves sit just below


def test_the_heap_pops_the_largest_priority_first():
    rng = np.random.default_rng(1)
    states = 50
    heap, position = np.zeros(states, np.int64), np.full(states, -1, np.int64)
    priority, counters = np.zeros(states), np.zeros(1, np.int64)
    amounts = {}
    for _ in range(200):
        state, amount = int(rng.integers(states)), float(rng.random())
        _push(heap, position, priority, counters, 0, state, amount)
        amounts[state] = amounts.get(state, 0.0) + amount
    popped = [_pop(heap, position, priority, counters, 0) for _ in range(len(amounts))]
    assert sorted(popped) == sorted(amounts) and counters[0] == 0
    assert [amounts[state] for state in popped] == sorted(amounts.values(), reverse=True)


@pytest.mark.parametrize('scene', ['scene1', 'scene2', 'random:60x40:0.25:3', 'maze:31x21:4'])
def test_the_shortest_path_in_every_seed(scene):
    grid = load_scene(scene)
    optimum = shortest_path_length(grid)
    for seed in range(10):
        trainer = sweeping(grid, seed)
        trainer.train()
        path = trainer.final_path()
        assert is_valid_path(path, grid) and len(path) - 1 == optimum, (scene, seed)
        assert trainer.stop_reason == 'path certain and converged'
        assert trainer.certified_episode is not None


def test_a_certain_path_was_walked_move_by_move():
    grid = load_scene('random:40x40:0.3:2')
    trainer = sweeping(grid, 3)
    trainer.train()
    path = trainer.final_path()
    for here, there in zip(path, path[1:]):
        action = [(int(r), int(c)) for r, c in zip(ACTION_ROW_OFFSETS, ACTION_COL_OFFSETS)].index(
            (there[0] - here[0], there[1] - here[1]))
        assert trainer.state.model_terminal[here[0] * grid.cols + here[1], action] != UNKNOWN


def test_it_is_blind_to_cells_it_never_tried():
    grid = load_scene('random:50x50:0.2:6')
    first = sweeping(grid, 2)
    first.train()
    # Cells the agent never entered nor bumped into: no tried move leads to them.
    tried = first.state.model_terminal != UNKNOWN
    reached = np.zeros(grid.rows * grid.cols, dtype=bool)
    reached[first.state.model_next[tried]] = True
    states, actions = np.nonzero(tried)
    for state, action in zip(states, actions):  # bumped-into cells
        row, col = divmod(int(state), grid.cols)
        target = (row + ACTION_ROW_OFFSETS[action], col + ACTION_COL_OFFSETS[action])
        if 0 <= target[0] < grid.rows and 0 <= target[1] < grid.cols:
            reached[target[0] * grid.cols + target[1]] = True
    untouched = np.flatnonzero(~reached)
    assert untouched.size > 100, 'the test needs cells the agent never came to'
    changed = grid.blocked.copy().reshape(-1)
    changed[untouched] = ~changed[untouched]  # walls there become free and free cells walls
    other = Grid(changed.reshape(grid.blocked.shape), grid.start, grid.goal)
    second = sweeping(other, 2)
    second.train()
    for name in ('q', 'model_next', 'model_reward', 'model_terminal', 'path', 'counters'):
        assert np.array_equal(getattr(first.state, name), getattr(second.state, name)), name


def test_with_collisions_that_do_not_end_episodes_it_still_ends_on_a_shortest_path():
    for spec in ('random:40x40:0.2:3', 'maze:21x21:4'):
        grid = load_scene(spec)
        ending, going_on = sweeping(grid, 3), sweeping(grid, 3, collision_ends_episode=False)
        for trainer in (ending, going_on):
            trainer.train()
            assert len(trainer.final_path()) - 1 == shortest_path_length(grid), spec
            assert trainer.stop_reason == 'path certain and converged'
        # The agent stays where it bumped and goes on: far fewer episodes from the start.
        assert going_on.episode < ending.episode
        states, actions = np.nonzero(going_on.state.model_terminal == 0)
        stayed = going_on.state.model_next[states, actions] == states
        assert stayed.any()  # bumps remembered as moves that stay, not as ends


def test_the_time_budget_ends_training_with_the_best_path_so_far():
    warm_up()  # a first compile would count as training time
    grid = load_scene('maze:61x61:1')
    trainer = sweeping(grid, 0, max_training_s=0.02)
    trainer.train()
    assert trainer.stop_reason.startswith('time budget') and trainer.finished
    assert trainer.elapsed_s < 1.0
    best = trainer.best_greedy_path()
    assert trainer.final_path() == (trainer.greedy_path() or best)


def test_derived_settings_follow_the_grid_size():
    config = LearnerConfig(derive_from_map=True)
    small, note = derive_for_grid(config, 12, 12)
    large, _ = derive_for_grid(config, 1000, 1000)
    assert small.gamma == 0.99 and small.episodes == 1000 and '12 x 12' in note
    assert large.gamma == pytest.approx(0.9999) and large.episodes == 2_000_000
    assert derive_for_grid(LearnerConfig(), 1000, 1000) == (LearnerConfig(), '')


def test_a_resumed_run_continues_bit_for_bit(tmp_path):
    grid = load_scene('random:40x40:0.2:3')
    whole = sweeping(grid, 4)
    whole.train()
    first = sweeping(grid, 4)
    first.train(whole.episode // 2)
    path = str(tmp_path / 'sweeping.npz')
    save_checkpoint(path, first)
    resumed = sweeping(grid, 4)
    assert resume(path, resumed) == whole.episode // 2
    resumed.train()
    assert resumed.episode == whole.episode
    for name in ('q', 'model_next', 'model_terminal', 'heap_position', 'counters', 'path'):
        assert np.array_equal(getattr(resumed.state, name), getattr(whole.state, name)), name


@pytest.mark.parametrize('damage, words', [
    (lambda t: t.state.heap.__setitem__(0, 10 ** 9), 'backup queue'),
    (lambda t: t.state.heap_position.__setitem__(3, 7), 'backup queue'),
    (lambda t: t.state.model_next.__setitem__((0, 1), -5), 'outside'),
    (lambda t: t.best_path.__setitem__((0, 0), 10 ** 6), 'best path'),
])
def test_a_crafted_checkpoint_of_it_is_refused_before_the_kernel_runs(tmp_path, damage, words):
    grid = load_scene('scene2')
    trainer = sweeping(grid, 1, planning_steps=1)  # leaves backups pending in the queue
    trainer.train(3)
    trainer.counters[C_HEAP_SIZE] = max(1, trainer.counters[C_HEAP_SIZE])
    trainer.state.heap_position[:] = -1
    trainer.state.heap_position[trainer.state.heap[:trainer.counters[C_HEAP_SIZE]]] = np.arange(
        trainer.counters[C_HEAP_SIZE])
    trainer.state.model_terminal[0, 1] = 0
    assert kernel_problems(trainer) == []
    damage(trainer)
    path = str(tmp_path / 'crafted.npz')
    save_checkpoint(path, trainer)
    with pytest.raises(CheckpointError) as error:
        resume(path, sweeping(grid, 1, planning_steps=1))
    assert words in str(error.value)
