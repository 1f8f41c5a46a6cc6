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


"""The experiment command: its run format, on scenes and map files, the settings it honours."""

import json
import os

from aeq_ros.core.maps.grid import Grid
from aeq_ros.core.maps.map_saver import save_map
from aeq_ros.core.maps.mapfile import load_map_yaml
from aeq_ros.core.maps.planning_grid import build_planning_grid, clearance
from aeq_ros.core.maps.search import shortest_path_length
from aeq_ros.experiment import main, training_settings
from conftest import needs_shared_maps, REPO, SHARED_MAPS
import numpy as np
import pytest

PRESET = os.path.join(REPO, 'msg_configs', 'learner_real_maps.yaml')
# The preset without its costs and diagonals: these tests check plans against BFS.
FOUR_MOVES = ('--set', 'connectivity=4', '--set', 'inflation_radius=0')


@pytest.fixture
def experiment(run_main):
    """Run the experiment command in this process; return its code and what it printed."""
    return lambda *arguments: run_main(main, *arguments)


def check_runs(document, yaml_path, start, goal, radius, planning_resolution=0.0):
    """Assert that every run's plan is a shortest clear path from start to goal, in metres."""
    data = load_map_yaml(yaml_path)
    values = np.asarray(data.values)
    planning = build_planning_grid(values, data.resolution, data.origin, radius,
                                   planning_resolution)
    start_cell = planning.geometry.cell_of(*start)
    goal_cell = planning.geometry.cell_of(*goal)
    optimum = shortest_path_length(Grid(planning.blocked, start_cell, goal_cell))
    assert document['optimal_length'] == optimum
    rows, cols = np.nonzero((values >= 50) | (values < 0))
    obstacles = np.column_stack([data.origin[0] + (cols + 0.5) * data.resolution,
                                 data.origin[1] + (rows + 0.5) * data.resolution])
    for run in document['runs']:
        assert run['path_length'] == optimum
        cells = [tuple(cell) for cell in run['path']]
        assert cells[0] == start_cell and cells[-1] == goal_cell
        assert np.allclose(run['path_xy'],
                           [planning.geometry.centre_of(cell) for cell in cells], atol=1e-6)
        assert clearance(planning, cells, obstacles) >= radius - 1e-9


def test_a_map_file_experiment_plans_on_the_planning_grid(tmp_path, experiment):
    values = np.zeros((60, 90), dtype=np.int8)
    values[10:50, 45] = 100
    values[:, [0, -1]] = 100
    yaml_path = str(tmp_path / 'room.yaml')
    save_map(values, 0.05, [1.0, -1.0, 0.0], yaml_path)
    out = tmp_path / 'runs.json'
    start, goal = (1.52, 0.27), (5.03, 0.31)
    done = experiment('--map-yaml', yaml_path, f'--start={start[0]},{start[1]}',
                      f'--goal={goal[0]},{goal[1]}', '--params-file', PRESET, *FOUR_MOVES,
                      '--set', 'robot_radius=0.15', '--set', 'planning_resolution=0.1',
                      '--seeds', '3', '--json', str(out))
    assert done.returncode == 0, done.stderr
    assert 'goal_tree | 3/3' in done.stdout  # the preset's learner
    assert 'obstacles inflated by 0.15 m' in done.stdout
    check_runs(json.loads(out.read_text()), yaml_path, start, goal, 0.15, 0.1)


def test_a_start_with_a_negative_x_is_read_as_the_docs_write_it(tmp_path, experiment):
    values = np.zeros((30, 40), dtype=np.int8)
    yaml_path = str(tmp_path / 'negative.yaml')
    save_map(values, 0.05, [-1.0, -0.5, 0.0], yaml_path)  # most nav2 maps start below zero
    done = experiment('--map-yaml', yaml_path, '--start', '-0.93,-0.43', '--goal', '-0.13,0.37',
                      '--algorithms', 'go_explore', '--seeds', '1')
    assert done.returncode == 0, done.stderr
    assert 'shortest path 32 moves' in done.stdout and '| go_explore | 1/1 |' in done.stdout


@pytest.mark.parametrize('start, goal, words', [
    ('--start=9,9', '--goal=1.2,0.3', 'START_OUTSIDE_MAP'),
    ('--start=1.2,0.3', '--goal=1.03,0.3', 'GOAL_OCCUPIED'),  # within the radius of the wall
    ('--start=1.2,x', '--goal=1.2,0.3', '--start takes X,Y'),
])
def test_bad_endpoints_of_a_map_file_are_named(tmp_path, start, goal, words, experiment):
    values = np.zeros((20, 20), dtype=np.int8)
    values[:, 0] = 100
    yaml_path = str(tmp_path / 'small.yaml')
    save_map(values, 0.05, [1.0, 0.0, 0.0], yaml_path)
    done = experiment('--map-yaml', yaml_path, start, goal, '--set', 'robot_radius=0.1',
                      '--seeds', '1')
    assert done.returncode == 2 and words in done.stderr, done.stderr


def test_settings_that_name_the_runs_are_honoured(experiment):
    done = experiment('--scene', 'scene1', '--seeds', '2', '--set', 'episodes=50',
                      '--set', 'algorithm=sarsa', '--set', 'seed=7')
    assert done.returncode == 0, done.stderr
    assert '2 seeds (from 7), 50 episodes each' in done.stdout
    assert '| sarsa |' in done.stdout and '| aeq |' not in done.stdout
    done = experiment('--scene', 'scene1', '--seeds', '2', '--set', 'episodes=50',
                      '--episodes', '60', '--algorithms', 'aeq')
    assert '60 episodes each' in done.stdout and '| aeq |' in done.stdout


@needs_shared_maps
@pytest.mark.parametrize('name, start, goal', [
    ('tb3_sandbox', (-1.49, -0.49), (1.81, 0.51)),
    ('depot', (2.03, 2.02), (27.02, 12.98)),
])
def test_map_file_experiments_on_nav2s_maps(tmp_path, name, start, goal, experiment):
    yaml_path = os.path.join(SHARED_MAPS, f'{name}.yaml')
    out = tmp_path / 'runs.json'
    done = experiment('--map-yaml', yaml_path, f'--start={start[0]},{start[1]}',
                      f'--goal={goal[0]},{goal[1]}', '--params-file', PRESET, *FOUR_MOVES,
                      '--set', 'robot_radius=0.15', '--seeds', '3', '--json', str(out))
    assert done.returncode == 0, done.stderr
    check_runs(json.loads(out.read_text()), yaml_path, start, goal, 0.15)


def test_experiment_command_writes_the_run_format(tmp_path, experiment):
    out = tmp_path / 'runs.json'
    done = experiment('--scene', 'scene1', '--seeds', '3', '--algorithms', 'aeq,sarsa',
                      '--json', str(out))
    assert done.returncode == 0, done.stderr
    assert '| aeq |' in done.stdout and '| sarsa |' in done.stdout
    document = json.loads(out.read_text())
    assert document['scene'] == 'scene1' and document['optimal_length'] == 22
    assert len(document['runs']) == 6
    run = document['runs'][0]
    assert list(run) == ['algorithm', 'seed', 'converged', 'convergence_episode',
                         'convergence_time_s', 'run_time_s', 'setup_s', 'env_steps',
                         'convergence_env_steps', 'path_length', 'turns', 'path', 'episodes',
                         'stop_reason', 'certified_episode', 'path_xy', 'path_length_m',
                         'path_cost', 'min_clearance_m', 'mean_clearance_m']
    assert (run['algorithm'], run['seed']) == ('aeq', 0)
    for run in document['runs']:
        if run['path'] is not None:
            assert run['path'][0] == [0, 0] and run['path'][-1] == [9, 11]
            assert run['path_length'] == len(run['path']) - 1
        # Times are measured, not asserted (speed belongs to the benchmark): only that they exist.
        assert run['run_time_s'] > 0 and run['setup_s'] > 0
        assert (run['convergence_time_s'] is None) == (not run['converged'])


def test_experiment_command_refuses_a_malformed_scene(tmp_path, experiment):
    scene = tmp_path / 'ragged.txt'
    scene.write_text('S...\n..\n...G\n')
    done = experiment('--scene', str(scene))
    assert done.returncode == 2
    assert 'ragged.txt: ragged rows' in done.stderr
    assert 'Traceback' not in done.stderr


def test_experiment_takes_a_learner_parameters_file_and_settings(tmp_path, experiment):
    preset = os.path.join(REPO, 'msg_configs',
                          'learner_dyna_fast.yaml')
    out = tmp_path / 'runs.json'
    done = experiment('--scene', 'scene2', '--seeds', '5', '--algorithms', 'dyna_aeq',
                      '--params-file', preset, '--set', 'planning_steps=3', '--json', str(out))
    assert done.returncode == 0, done.stderr
    runs = json.loads(out.read_text())['runs']
    assert all(run['path_length'] == 23 and run['convergence_episode'] < 60 for run in runs)
    refused = experiment('--set', 'gamma=2')
    assert refused.returncode == 2 and 'gamma must be at most 1.0' in refused.stderr


def test_experiment_accepts_a_generated_scene(experiment):
    done = experiment('--scene', 'maze:9x9:1', '--seeds', '2', '--algorithms', 'aeq,dyna_aeq')
    assert done.returncode == 0 and 'maze:9x9:1: 9 x 9' in done.stdout


def test_occupied_from_of_the_parameters_file_shapes_the_planning_grid(tmp_path, experiment):
    values = np.zeros((6, 6), dtype=np.int8)
    values[:, 3] = 60  # an obstacle by the default occupied_from (50), free from 61 on
    yaml_path = str(tmp_path / 'gray_wall.yaml')
    save_map(values, 1.0, [0.0, 0.0, 0.0], yaml_path, mode='raw')
    params = tmp_path / 'learner.yaml'
    params.write_text('learner:\n  ros__parameters:\n    occupied_from: 61\n    episodes: 30\n')
    arguments = ['--map-yaml', yaml_path, '--start=0.5,2.5', '--goal=5.5,2.5', '--seeds', '1',
                 '--algorithms', 'aeq']
    done = experiment(*arguments)
    assert done.returncode == 2 and 'NO_VALID_PATH' in done.stderr
    done = experiment(*arguments, '--params-file', str(params))
    assert done.returncode == 0 and 'shortest path 5 moves' in done.stdout
    assert experiment(*arguments, '--set', 'occupied_from=61').returncode == 0
    done = experiment(*arguments, '--set', 'occupied_from=101')
    assert done.returncode == 2 and 'occupied_from must be at most 100' in done.stderr


@pytest.mark.parametrize('arguments, words', [
    (['--episodes', '10000001'], '--episodes must be at most 10000000, got 10000001'),
    (['--first-seed', '2147483647', '--seeds', '2'],
     'the last seed (--first-seed + --seeds - 1) must be at most 2147483647, got 2147483648'),
    (['--first-seed', '2147483648', '--seeds', '1'], '--first-seed must be at most'),
    (['--seeds', '0'], '--seeds must be at least 1'),
])
def test_every_number_is_range_checked(arguments, words, experiment):
    done = experiment('--scene', 'scene1', *arguments)
    assert done.returncode == 2 and words in done.stderr, done.stderr
    assert 'Traceback' not in done.stderr


def test_a_map_file_obeys_max_cells(tmp_path, experiment):
    side = 2001  # 4,004,001 cells: just over the learner's max_cells of 4,000,000
    path = str(tmp_path / 'wide.yaml')
    save_map(np.zeros((side, side), dtype=np.int8), 0.05, [0.0, 0.0, 0.0], path)
    done = experiment('--map-yaml', path, '--start', '0.5,0.5', '--goal', '1.5,0.5',
                      '--episodes', '1', '--seeds', '1')
    assert done.returncode == 2, done.stdout + done.stderr
    assert '2001 x 2001 = 4004001 cells, more than max_cells (4000000)' in done.stderr


def test_json_to_something_that_is_not_a_file_is_refused_before_the_work(tmp_path, experiment):
    fifo = tmp_path / 'runs.fifo'
    os.mkfifo(fifo)  # opening it to write would block until a reader came, after every run
    done = experiment('--scene', 'scene1', '--seeds', '1', '--json', str(fifo))
    assert done.returncode == 2 and 'is a FIFO, not a regular file' in done.stderr
    assert '| aeq |' not in done.stdout


def test_a_map_file_given_as_the_scene_is_planned_on_as_a_map_file(tmp_path, experiment):
    values = np.zeros((6, 6), dtype=np.int8)
    values[:5, 3] = 100  # a wall with a gap in the top row (OccupancyGrid order)
    yaml_path = str(tmp_path / 'gap.yaml')
    save_map(values, 1.0, [0.0, 0.0, 0.0], yaml_path, mode='raw')
    done = experiment('--scene', yaml_path, '--algorithms', 'go_explore', '--seeds', '1')
    assert done.returncode == 2 and 'needs --start X,Y and --goal X,Y' in done.stderr
    done = experiment('--scene', yaml_path, '--start=0.5,0.5', '--goal=5.5,0.5',
                      '--algorithms', 'go_explore', '--seeds', '1', *FOUR_MOVES)
    assert done.returncode == 0, done.stderr
    assert 'shortest path 15 moves' in done.stdout


def test_json_over_a_file_the_command_did_not_write_is_refused_and_kept(tmp_path, experiment):
    users = tmp_path / 'notes.json'
    users.write_text('{"mine": true}')
    done = experiment('--scene', 'scene1', '--seeds', '1', '--episodes', '5', '--json',
                      str(users))
    assert done.returncode == 2 and 'was not written by this command' in done.stderr
    assert users.read_text() == '{"mine": true}'
    ours = tmp_path / 'runs.json'
    for _ in range(2):  # its own file it replaces
        assert experiment('--scene', 'scene1', '--seeds', '1', '--episodes', '5', '--json',
                          str(ours)).returncode == 0
    assert json.loads(ours.read_text())['written_by'] == 'aeq_ros experiment'


@pytest.mark.parametrize('assignment, words', [
    ('gamma=[', '--set gamma must be a number'),
    ('gamma=!!python/object/apply:os.system ["touch pwned"]', '--set gamma must be a number'),
    ('seed=&a [*a, *a]', '--set seed must be an integer'),
    ('gamma=' + '[' * 100_000, '--set gamma must be a number, got a value of 100000 characters'),
    ('no_such=1', "unknown training setting 'no_such'"),
    ('warm_start=maybe', '--set warm_start must be true or false'),
])
def test_set_values_are_data_refused_with_the_setting_and_the_reason(
        assignment, words, experiment, tmp_path):
    done = experiment('--scene', 'scene1', '--seeds', '1', '--set', assignment)
    assert done.returncode == 2 and words in done.stderr, done.stderr[-300:]
    assert 'Traceback' not in done.stderr and len(done.stderr) < 2000
    assert not (tmp_path / 'pwned').exists()


def test_set_reads_numbers_as_ros_p_does():
    # YAML 1.1 reads 1e6 as a string; rcl's -p (and --set) as a number.
    settings, _ = training_settings(None, ['max_training_s=1e6', 'gamma=.99', 'episodes=7'])
    assert settings == {'max_training_s': 1e6, 'gamma': 0.99, 'episodes': 7}


def test_a_plan_on_diagonals_is_measured_by_cost_and_named_least_cost(experiment):
    done = experiment('--scene', 'random:20x20:0.2:1', '--algorithms', 'go_explore', '--seeds',
                      '2', '--set', 'connectivity=8')
    assert done.returncode == 0, done.stderr
    assert 'least-cost path' in done.stdout and 'shortest path' not in done.stdout
    assert '| go_explore | 2/2 |' in done.stdout  # optimal by cost, the measure it learns on
    done = experiment('--scene', 'scene1', '--algorithms', 'aeq', '--seeds', '1')
    assert 'shortest path 22 moves' in done.stdout
