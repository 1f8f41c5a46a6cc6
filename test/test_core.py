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

"""The core's unit tests, pinned to hand-computed values (plain pytest, no ROS)."""

import json
import os
import subprocess
import sys

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.environment import GridEnv, step_cell
from aeq_ros.core.grid import Grid, SceneError
from aeq_ros.core.kernel import _choose_action
from aeq_ros.core.learners import Trainer
from aeq_ros.core.paths import count_turns, greedy_path, is_valid_path
from aeq_ros.core.scenes import load_scene, parse_scene, scene_text
from aeq_ros.core.schedules import aeq_epsilon, learning_rate, linear_epsilon
from aeq_ros.core.search import shortest_path_length
import numpy as np
import pytest

LEFT, RIGHT, UP, DOWN = range(4)
PAPER = {'t1': 100, 't2': 100, 't3': 100, 'step1': 0.4, 'step2': 0.2, 'step3': 0.4,
         'rate': 0.4}


def corridor(length=3):
    """One row: start at the left end, goal at the right end."""
    return Grid(np.zeros((1, length), dtype=bool), (0, 0), (0, length - 1))


def config(**overrides):
    """Return a deterministic one-episode setup: greedy actions, alpha 0.5, gamma 0.9."""
    settings = {'schedule': 'constant', 'epsilon': 1.0, 'episodes': 1, 'alpha_start': 0.5,
                'alpha_end': 0.5, 'gamma': 0.9}
    settings.update(overrides)
    return LearnerConfig(**settings)


# --- eq. 6, READING 4 and 5 ---------------------------------------------------------------

@pytest.mark.parametrize('row, col, action, expected', [
    (1, 1, RIGHT, (1, 2, 1.0)),     # onto the goal at (1, 2)
    (1, 1, UP, (1, 1, -1.0)),       # into the obstacle at (0, 1): the agent stays
    (2, 1, RIGHT, (2, 2, 0.2)),     # closer: distance to (1, 2) from sqrt(2) to 1
    (2, 1, LEFT, (2, 0, -0.2)),     # farther
    (2, 0, LEFT, (2, 0, -0.1)),     # off the map: stays, "otherwise"
    (2, 0, DOWN, (2, 0, -0.1)),
])
def test_reward_cases(row, col, action, expected):
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[0, 1] = True
    new_row, new_col, reward, _ = step_cell(blocked, row, col, action, 1, 2)
    assert (new_row, new_col) == expected[:2]
    assert reward == pytest.approx(expected[2])


def test_a_sideways_move_under_the_goal_is_farther():
    # Every 4-connected move on the map changes the distance to the goal, so only a border move
    # gets "otherwise" (READING 4): with the goal straight above, a sideways move is farther.
    blocked = np.zeros((3, 3), dtype=bool)
    assert step_cell(blocked, 2, 1, RIGHT, 0, 1)[2] == pytest.approx(-0.2)


# --- the schedules (READING 2 and 7) --------------------------------------------------------

@pytest.mark.parametrize('episode, success_rate, expected', [
    (0, 0.0, 0.0),
    (50, 0.0, 0.4 * 0.25),
    (99, 1.0, 0.4 * 0.99 ** 2),
    (100, 1.0, 0.4),                                  # stage 2 starts at sin(0) = 0
    (150, 0.5, 0.4 + 0.2 * np.sin(np.pi / 4)),        # sRate above rate: full rise
    (150, 0.3, 0.4 + 0.2 * np.sin(np.pi / 4) * 0.3),  # below: the rise times sRate
    (150, 0.4, 0.4 + 0.2 * np.sin(np.pi / 4) * 0.4),  # equal is not above
    (199, 1.0, 0.4 + 0.2 * np.sin(99 / 100 * np.pi / 2)),
    (200, 0.0, 0.6),                                  # stage 3 starts where stage 2 ends
    (250, 0.0, 0.6 + 0.4 * 0.25),
    (299, 0.0, 0.6 + 0.4 * 0.99 ** 2),
    (300, 0.0, 1.0),                                  # past the last stage
    (1000, 0.0, 1.0),
])
def test_aeq_schedule(episode, success_rate, expected):
    assert aeq_epsilon(episode, success_rate, **PAPER) == pytest.approx(expected, abs=1e-12)


def test_linear_schedule_and_learning_rate():
    assert linear_epsilon(0, 300) == 0.0
    assert linear_epsilon(150, 300) == pytest.approx(0.5)
    assert learning_rate(0, 300, 0.5, 0.05) == pytest.approx(0.5)
    assert learning_rate(299, 300, 0.5, 0.05) == pytest.approx(0.05)
    assert learning_rate(299 / 2, 300, 0.5, 0.05) == pytest.approx(0.275)


def test_success_rate_drives_stage_two():
    """With no success in the last 10 episodes, stage 2 holds epsilon at step1."""
    walled = np.zeros((1, 3), dtype=bool)
    grid = Grid(walled, (0, 0), (0, 2))
    trainer = Trainer(grid, LearnerConfig(T1=2, T2=4, T3=2, episodes=8, max_steps=1, seed=1))
    trainer.train()
    epsilons = [result.epsilon for result in trainer.results()]
    successes = [result.success for result in trainer.results()]
    assert not any(successes)  # one step cannot reach a goal two cells away
    assert epsilons[:2] == pytest.approx([0.0, 0.4 * 0.25])
    assert epsilons[2:6] == pytest.approx([0.4] * 4)
    assert epsilons[6:] == pytest.approx([0.6, 0.6 + 0.4 * 0.25])


# --- one update of each rule, termination and truncation (READING 3) -----------------------

def test_one_q_learning_update_bootstraps_on_the_next_state():
    trainer = Trainer(corridor(), config())
    trainer.q[0] = [0.0, 0.5, 0.0, 0.0]
    trainer.q[1] = [0.1, 0.3, 0.0, 0.0]
    trainer.train()
    # (0,0) -> (0,1): closer, +0.2; target 0.2 + 0.9 * 0.3 = 0.47; 0.5 + 0.5 * (0.47 - 0.5)
    assert trainer.q[0, RIGHT] == pytest.approx(0.485)
    # (0,1) -> goal: +1, terminal, no bootstrap: 0.3 + 0.5 * (1 - 0.3)
    assert trainer.q[1, RIGHT] == pytest.approx(0.65)
    assert trainer.results()[0].success and trainer.results()[0].steps == 2


def test_one_sarsa_update_uses_the_action_it_will_take():
    # Seed 29 draws 0.050 (< 0.5: greedy, right) then 0.506 (>= 0.5: random action
    # int((0.506 - 0.5) / 0.5 * 4) = 0, left). With max_steps=1 the episode is truncated after
    # the first move, and the truncated update still bootstraps on the chosen next action.
    for algorithm, expected in (('sarsa', 0.5 + 0.5 * (0.2 + 0.9 * 0.1 - 0.5)),
                                ('qlearning', 0.5 + 0.5 * (0.2 + 0.9 * 0.3 - 0.5))):
        trainer = Trainer(corridor(), config(algorithm=algorithm, epsilon=0.5, max_steps=1,
                                             seed=29))
        trainer.q[0] = [0.0, 0.5, 0.0, 0.0]
        trainer.q[1] = [0.1, 0.3, 0.0, 0.0]
        trainer.train()
        assert trainer.q[0, RIGHT] == pytest.approx(expected), algorithm
        assert trainer.results()[0].steps == 1 and not trainer.results()[0].success


def test_goal_terminates_without_bootstrap():
    trainer = Trainer(corridor(2), config())
    trainer.q[0] = [0.0, 0.1, 0.0, 0.0]
    trainer.q[1] = [5.0, 5.0, 5.0, 5.0]
    trainer.train()
    assert trainer.q[0, RIGHT] == pytest.approx(0.1 + 0.5 * (1.0 - 0.1))


def test_collision_terminates_without_bootstrap():
    blocked = np.array([[False, False], [True, False]])
    trainer = Trainer(Grid(blocked, (0, 0), (1, 1)), config())
    trainer.q[0] = [0.0, 0.0, 0.0, 0.1]  # down, into the obstacle
    trainer.q[2] = [5.0, 5.0, 5.0, 5.0]  # the obstacle's own entry must not be used
    trainer.train()
    assert trainer.q[0, DOWN] == pytest.approx(0.1 + 0.5 * (-1.0 - 0.1))
    assert trainer.results()[0].steps == 1


def test_truncation_bootstraps():
    trainer = Trainer(corridor(), config(max_steps=1))
    trainer.q[0] = [0.0, 0.5, 0.0, 0.0]
    trainer.q[1] = [0.0, 0.3, 0.0, 0.0]
    trainer.train()
    assert trainer.q[0, RIGHT] == pytest.approx(0.5 + 0.5 * (0.2 + 0.9 * 0.3 - 0.5))
    assert trainer.q[1, RIGHT] == pytest.approx(0.3)  # never reached


def test_gym_shaped_environment():
    env = GridEnv(corridor(), max_steps=2)
    assert env.reset() == (0, 0)
    assert env.step(LEFT) == ((0, 0), pytest.approx(-0.1), False, False)
    assert env.step(RIGHT) == ((0, 1), pytest.approx(0.2), False, True)  # the cap truncates
    env.reset()
    env.step(RIGHT)
    assert env.step(RIGHT) == ((0, 2), 1.0, True, False)
    with pytest.raises(ValueError, match='action must be'):
        env.step(4)


# --- action selection (READING 1) -----------------------------------------------------------

def test_greedy_ties_are_broken_uniformly():
    rng = np.random.default_rng(0)
    picks = np.array([_choose_action(np.zeros(4), 1.0, rng) for _ in range(40_000)])
    assert np.allclose(np.bincount(picks, minlength=4) / picks.size, 0.25, atol=0.01)
    picks = np.array([_choose_action(np.array([1.0, 0.0, 1.0, 0.0]), 1.0, rng)
                      for _ in range(20_000)])
    counts = np.bincount(picks, minlength=4) / picks.size
    assert counts[1] == counts[3] == 0 and counts[0] == pytest.approx(0.5, abs=0.015)


def test_epsilon_is_the_greedy_probability():
    rng = np.random.default_rng(1)
    q_row = np.array([0.0, 1.0, 0.0, 0.0])
    picks = np.array([_choose_action(q_row, 0.8, rng) for _ in range(40_000)])
    # greedy with 0.8, plus a quarter of the 0.2 of random actions
    assert np.mean(picks == RIGHT) == pytest.approx(0.8 + 0.2 / 4, abs=0.01)
    picks = np.array([_choose_action(q_row, 0.0, rng) for _ in range(40_000)])
    assert np.allclose(np.bincount(picks, minlength=4) / picks.size, 0.25, atol=0.01)


# --- paths (READING 9) ----------------------------------------------------------------------

def test_shortest_paths_of_the_paper_scenes():
    assert shortest_path_length(load_scene('scene1')) == 22
    assert shortest_path_length(load_scene('scene2')) == 23
    scene2 = load_scene('scene2')
    assert (scene2.rows, scene2.cols, scene2.start, scene2.goal) == (12, 13, (0, 0), (11, 12))


def test_greedy_path_detects_loops_collisions_and_the_border():
    grid = corridor()
    q = np.zeros((3, 4))
    q[0, RIGHT] = q[1, RIGHT] = 1.0
    assert greedy_path(q, grid) == [(0, 0), (0, 1), (0, 2)]
    q[1] = [1.0, 0.0, 0.0, 0.0]           # back left: a loop
    assert greedy_path(q, grid) is None
    q[0] = [1.0, 0.0, 0.0, 0.0]           # off the map: stays in place
    assert greedy_path(q, grid) is None
    blocked = np.array([[False, True, False]])
    q[0] = [0.0, 1.0, 0.0, 0.0]           # into an obstacle
    assert greedy_path(q, Grid(blocked, (0, 0), (0, 2))) is None
    same = Grid(np.zeros((1, 1), dtype=bool), (0, 0), (0, 0))
    assert greedy_path(np.zeros((1, 4)), same) == [(0, 0)]


def test_turns():
    assert count_turns([(0, 0), (0, 1), (0, 2)]) == 0
    assert count_turns([(0, 0), (0, 1), (1, 1), (1, 2), (1, 3), (2, 3)]) == 3
    assert count_turns([(0, 0)]) == 0


# --- training runs --------------------------------------------------------------------------

@pytest.mark.parametrize('algorithm', ['aeq', 'qlearning', 'sarsa', 'dyna_aeq'])
def test_same_seed_same_q_table_and_path(algorithm):
    grid = load_scene('scene1')
    first = Trainer(grid, LearnerConfig(algorithm=algorithm, seed=7))
    second = Trainer(grid, LearnerConfig(algorithm=algorithm, seed=7))
    other = Trainer(grid, LearnerConfig(algorithm=algorithm, seed=8))
    for trainer in (first, second, other):
        trainer.train()
    assert np.array_equal(first.q, second.q)
    assert first.greedy_path() == second.greedy_path()
    assert first.results() == [
        result.__class__(**{**vars(result), 'elapsed_s': first_result.elapsed_s})
        for result, first_result in zip(second.results(), first.results())]
    assert not np.array_equal(first.q, other.q)


def test_chunks_give_the_same_run_as_one_call():
    grid = load_scene('scene2')
    whole = Trainer(grid, LearnerConfig(seed=3))
    whole.train()
    chunked = Trainer(grid, LearnerConfig(seed=3))
    while not chunked.finished:
        chunked.train(7)
    assert np.array_equal(whole.q, chunked.q)
    assert whole.convergence_episode == chunked.convergence_episode


def test_convergence_matches_its_definition():
    """READING 8: the first episode whose greedy path reaches the goal and stays for K more."""
    grid = load_scene('scene1')
    window = 20
    trainer = Trainer(grid, LearnerConfig(seed=5, convergence_window=window))
    paths = []
    while not trainer.finished:
        trainer.train(1)
        paths.append(trainer.greedy_path())
    expected = next((episode for episode in range(len(paths) - window)
                     if paths[episode] is not None
                     and all(paths[later] == paths[episode]
                             for later in range(episode + 1, episode + window + 1))), None)
    assert expected is not None
    assert trainer.convergence_episode == expected
    assert is_valid_path(paths[expected], grid)


def test_aeq_learns_the_shortest_path_on_both_scenes():
    for scene, optimum in (('scene1', 22), ('scene2', 23)):
        grid = load_scene(scene)
        lengths = []
        for seed in range(10):
            trainer = Trainer(grid, LearnerConfig(seed=seed))
            trainer.train()
            path = trainer.greedy_path()
            assert path is None or is_valid_path(path, grid)
            lengths.append(None if path is None else len(path) - 1)
        assert lengths.count(optimum) >= 8, (scene, lengths)


def test_jitted_and_plain_python_runs_are_bit_identical(tmp_path):
    script = (
        'import sys, numpy as np\n'
        'from aeq_ros.core.config import LearnerConfig\n'
        'from aeq_ros.core.scenes import load_scene\n'
        'from aeq_ros.core.learners import Trainer\n'
        'tables = {}\n'
        'for algorithm in ("aeq", "qlearning", "sarsa", "dyna_aeq"):\n'
        '    t = Trainer(load_scene("scene1"), LearnerConfig(algorithm=algorithm, seed=11,\n'
        '                episodes=120, T1=40, T2=40, T3=40, planning_steps=3))\n'
        '    t.train()\n'
        '    tables[algorithm] = t.q\n'
        '    tables[algorithm + "_steps"] = t.history["steps"]\n'
        'np.savez(sys.argv[1], **tables)\n')
    outputs = {}
    for mode in ('0', '1'):
        out = str(tmp_path / f'jit{mode}.npz')
        env = dict(os.environ, NUMBA_DISABLE_JIT=mode)
        subprocess.run([sys.executable, '-c', script, out], check=True, env=env)
        outputs[mode] = dict(np.load(out))
    assert outputs['0'].keys() == outputs['1'].keys()
    for key in outputs['0']:
        assert np.array_equal(outputs['0'][key], outputs['1'][key]), key


# --- scenes ---------------------------------------------------------------------------------

@pytest.mark.parametrize('text, line, words', [
    ('', None, 'empty'),
    ('S..\n..\n..G\n', 2, 'ragged'),
    ('...\n..G\n', None, 'no start'),
    ('S..\n...\n', None, 'no goal'),
    ('S.S\n..G\n', 1, 'more than one start'),
    ('S.G\n..G\n', 2, 'more than one goal'),
    ('S.x\n..G\n', 1, "unknown character 'x'"),
    ('S#.\n#.G\n', 2, 'cannot be reached'),
])
def test_malformed_scenes_name_the_problem_and_line(text, line, words):
    with pytest.raises(SceneError) as raised:
        parse_scene(text, 'bad.txt')
    assert words in str(raised.value)
    assert raised.value.line == line
    if line is not None:
        assert str(raised.value).startswith(f'bad.txt:{line}:')


def test_endpoints_on_obstacles_are_refused():
    blocked = np.zeros((2, 2), dtype=bool)
    blocked[1, 1] = True
    from aeq_ros.core.scenes import check_endpoints
    with pytest.raises(SceneError, match='goal .* is on an obstacle'):
        check_endpoints(Grid(blocked, (0, 0), (1, 1)))
    with pytest.raises(SceneError, match='start .* outside'):
        check_endpoints(Grid(blocked, (5, 0), (0, 1)))


def test_scene_text_round_trips():
    grid = load_scene('scene2')
    again = parse_scene(scene_text(grid))
    assert np.array_equal(again.blocked, grid.blocked)
    assert (again.start, again.goal) == (grid.start, grid.goal)


def test_unknown_scene_name():
    with pytest.raises(SceneError, match='built-in: scene1, scene2'):
        load_scene('scene9')


# --- settings -------------------------------------------------------------------------------

def test_config_refuses_bad_values_with_reasons():
    assert LearnerConfig().problems() == []
    problems = LearnerConfig(step1=0.5, gamma=1.5, algorithm='dqn', episodes=0).problems()
    assert any('step1 must be below 0.5' in p for p in problems)
    assert any('gamma must be at most 1.0' in p for p in problems)
    assert any('algorithm must be one of' in p for p in problems)
    assert any('episodes must be at least 1' in p for p in problems)
    assert LearnerConfig(step1=0.3).problems() == [
        "step1 + step2 + step3 must be 1 (the paper's rule), got 0.3 + 0.2 + 0.4 = 0.9"]


# --- the experiment command -----------------------------------------------------------------

def test_experiment_command_writes_the_run_format(tmp_path):
    out = tmp_path / 'runs.json'
    done = subprocess.run(
        [sys.executable, '-m', 'aeq_ros.experiment', '--scene', 'scene1', '--seeds', '3',
         '--algorithms', 'aeq,sarsa', '--json', str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert '| aeq |' in done.stdout and '| sarsa |' in done.stdout
    document = json.loads(out.read_text())
    assert document['scene'] == 'scene1' and document['optimal_length'] == 22
    assert len(document['runs']) == 6
    run = document['runs'][0]
    assert list(run) == ['algorithm', 'seed', 'converged', 'convergence_episode',
                         'convergence_time_s', 'run_time_s', 'env_steps',
                         'convergence_env_steps', 'path_length', 'turns', 'path', 'episodes', 'stop_reason', 'certified_episode',
                         'path_xy']
    assert (run['algorithm'], run['seed']) == ('aeq', 0)
    for run in document['runs']:
        if run['path'] is not None:
            assert run['path'][0] == [0, 0] and run['path'][-1] == [9, 11]
            assert run['path_length'] == len(run['path']) - 1
        # Times are measured, not asserted (speed belongs to the benchmark): only that they exist.
        assert run['run_time_s'] > 0
        assert (run['convergence_time_s'] is None) == (not run['converged'])


def test_experiment_command_refuses_a_malformed_scene(tmp_path):
    scene = tmp_path / 'ragged.txt'
    scene.write_text('S...\n..\n...G\n')
    done = subprocess.run([sys.executable, '-m', 'aeq_ros.experiment', '--scene', str(scene)],
                          capture_output=True, text=True)
    assert done.returncode == 2
    assert 'ragged.txt:2: ragged rows' in done.stderr
    assert 'Traceback' not in done.stderr


def test_experiment_takes_a_learner_parameters_file_and_settings(tmp_path):
    preset = os.path.join(os.path.dirname(__file__), '..', 'msg_configs',
                          'learner_dyna_fast.yaml')
    out = tmp_path / 'runs.json'
    done = subprocess.run(
        [sys.executable, '-m', 'aeq_ros.experiment', '--scene', 'scene2', '--seeds', '5',
         '--algorithms', 'dyna_aeq', '--params-file', preset, '--set', 'planning_steps=3',
         '--json', str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    runs = json.loads(out.read_text())['runs']
    assert all(run['path_length'] == 23 and run['convergence_episode'] < 60 for run in runs)
    refused = subprocess.run([sys.executable, '-m', 'aeq_ros.experiment', '--set', 'gamma=2'],
                             capture_output=True, text=True)
    assert refused.returncode == 2 and 'gamma must be at most 1.0' in refused.stderr
