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

"""Plans a robot would drive: nav2's inflation costs, 8 moves, no corner cutting, least cost."""

import math

from aeq_ros.core.config import LearnerConfig
from aeq_ros.core.learning.trainer import new_trainer, travel_costs
from aeq_ros.core.maps.environment import DIAGONAL, OUTCOME_COLLISION, OUTCOME_MOVED, step_cost
from aeq_ros.core.maps.grid import Grid, MAX_COST
from aeq_ros.core.maps.map_problems import drawn_map_problem
from aeq_ros.core.maps.plan_measures import occupied_centres, plan_measures
from aeq_ros.core.maps.planning_grid import build_planning_grid, GridGeometry
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import least_cost_path
from aeq_ros.core.serving.optimum import optimal_moves
from aeq_ros.messages.views import costmap_grid, TRANSLATION
import numpy as np
import pytest
from test_messages_views import info_of  # noqa: I100 (the tests' own helpers)

COSTS = {'inflation_radius': 0.55, 'cost_scaling_factor': 3.0, 'robot_radius': 0.15}


def nav2_cost(distance, radius=0.15, inflation=0.55, scaling=3.0):
    """nav2's inflation layer's cost of a cell at ``distance`` metres from an obstacle."""
    if distance > inflation:
        return 0
    return math.floor(252 * math.exp(-scaling * (distance - radius)))


def planning(values, resolution=0.05, planning_resolution=0.0):
    """Return the planning grid of bottom-up map values with the preset's costs."""
    return build_planning_grid(values, resolution, (0.0, 0.0, 0.0), 0.15, planning_resolution,
                               inflation_radius=0.55, cost_scaling_factor=3.0)


def test_a_corridor_costs_what_nav2_charges_at_each_distance_from_its_walls():
    values = np.zeros((5, 40), dtype=np.int8)
    values[:, 0] = values[:, -1] = 100  # walls at columns 0 and 39, 1.95 m apart
    costs = planning(values).costs[2]  # one row (top first; every row is the same)
    for col in range(4, 36):
        distance = min(col, 39 - col) * 0.05
        assert costs[col] == nav2_cost(distance), col
    assert costs[19] == costs[20] == 0  # the middle, 0.95 m from both walls


def test_a_lone_obstacle_costs_by_euclidean_distance_and_a_doorway_by_its_nearer_side():
    values = np.zeros((41, 41), dtype=np.int8)
    values[20, 20] = 100
    grid = planning(values)
    for row, col in ((20, 25), (17, 24), (14, 28), (20, 31)):
        distance = math.hypot(row - 20, col - 20) * 0.05
        assert grid.costs[40 - row, col] == nav2_cost(distance), (row, col)
    door = np.zeros((21, 30), dtype=np.int8)
    door[:, 15] = 100
    door[8:13, 15] = 0  # a doorway 5 cells (0.25 m) wide: too narrow for a 0.3 m robot
    assert planning(door).blocked[:, 15].all()
    door[4:17, 15] = 0  # 13 cells: the middle's centre is 7 cells from the nearest wall's
    grid = planning(door)
    assert not grid.blocked[10, 15] and grid.costs[10, 15] == nav2_cost(0.35)


def test_a_coarse_planning_cell_costs_its_dearest_map_cell():
    values = np.zeros((20, 40), dtype=np.int8)
    values[:, 0] = 100
    fine, coarse = planning(values), planning(values, planning_resolution=0.1)
    assert coarse.costs.shape == (10, 20)
    for col in range(20):
        assert coarse.costs[0, col] == fine.costs[0:2, 2 * col:2 * col + 2].max()


def test_diagonal_moves_never_cut_a_corner():
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[0, 1] = True  # beside the up-right diagonal from (1, 0)... and from (1, 1)
    none = np.zeros((1, 1))
    row, col, cost, outcome = step_cost(blocked, none, 1, 1, 5, 2, 2)  # up-right of (1, 1)
    assert (row, col, outcome) == (1, 1, OUTCOME_COLLISION) and cost == DIAGONAL
    row, col, cost, outcome = step_cost(blocked, none, 1, 1, 7, 2, 2)  # down-right: clear
    assert (row, col, outcome, cost) == (2, 2, 1, DIAGONAL)  # 1: the goal
    travel = np.full((3, 3), 0.5)
    assert step_cost(blocked, travel, 1, 1, 6, 0, 0)[2:] == (DIAGONAL * 1.5, OUTCOME_MOVED)


@pytest.mark.parametrize('spec', ['random:60x40:0.25:3', 'maze:31x31:2', 'random:80x80:0.1:5'])
def test_go_explore_finds_the_least_cost_path_dijkstra_finds(spec):
    base = load_scene(spec)
    rng = np.random.default_rng(1)  # random costs: the learner must read none of them to plan
    grid = Grid(base.blocked, base.start, base.goal, spec,
                rng.integers(0, MAX_COST + 1, base.blocked.shape).astype(np.uint8))
    for moves in (4, 8):
        config = LearnerConfig(algorithm='go_explore', episodes=10**6, connectivity=moves,
                               **COSTS)
        trainer = new_trainer(grid, config)
        trainer.train()
        best, _ = least_cost_path(grid, moves, travel_costs(grid, config))
        unit = GridGeometry(1.0, 0.0, 0.0, 0.0, *grid.blocked.shape)
        measures = plan_measures(trainer.final_path(), unit, trainer.travel, np.zeros((0, 2)))
        assert measures['path_cost'] == pytest.approx(best, rel=1e-6), (spec, moves)  # rounded
        assert trainer.stop_reason == 'path certain and converged'
        assert len(trainer.final_path()) - 1 == optimal_moves(grid, config)


def test_the_preset_keeps_off_the_walls_and_goes_diagonally():
    problem = drawn_map_problem('office:300x260:4')
    grid = problem.grid
    geometry = problem.geometry
    walls = occupied_centres(np.asarray(problem.planning.blocked[::-1]), geometry)
    plans = {}
    for name, settings in (('4 moves', {'connectivity': 4, 'inflation_radius': 0.0}),
                           ('preset', dict(COSTS, connectivity=8, cost_travel_multiplier=2.0))):
        trainer = new_trainer(grid, LearnerConfig(algorithm='go_explore', episodes=10**6,
                                                  **settings))
        trainer.train()
        plans[name] = plan_measures(trainer.final_path(), geometry, trainer.travel, walls)
    assert plans['preset']['path_length_m'] < plans['4 moves']['path_length_m']
    assert plans['preset']['mean_clearance_m'] > plans['4 moves']['mean_clearance_m']


def test_the_papers_learners_keep_eq_6_on_four_moves():
    for algorithm in ('aeq', 'qlearning', 'sarsa', 'dyna_aeq', 'prioritized_sweeping'):
        for settings in ({'connectivity': 8}, {'inflation_radius': 0.55}):
            problems = LearnerConfig(algorithm=algorithm, **settings).problems()
            assert any('for go_explore' in problem for problem in problems), algorithm
    problems = LearnerConfig(algorithm='go_explore', connectivity=6).problems()
    assert problems == ['connectivity must be 4 or 8, got 6']
    problems = LearnerConfig(algorithm='go_explore', robot_radius=0.3,
                             inflation_radius=0.2).problems()
    assert 'must be at least robot_radius' in problems[0]


def test_the_costmap_goes_out_as_nav2s_costmap_values():
    assert (TRANSLATION[0], TRANSLATION[1], TRANSLATION[252]) == (0, 1, 98)
    costs = np.array([[0, 1, 252], [100, 0, 0]], dtype=np.uint8)
    blocked = np.array([[False, False, False], [False, True, False]])
    msg = costmap_grid(costs, blocked, info_of(3, 2), 'map', None)
    assert list(msg.data) == [TRANSLATION[100], 100, 0, 0, 1, 98]  # bottom row first
