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
Benchmark replanning with the goal-rooted tree against a compiled A* from scratch.

    python scripts/benchmark_replanning.py [--repeats 5] [--steps 20] [--quick]

Every map becomes a planning grid as the real-maps preset plans on it (8 moves, nav2's
inflation costs: 0.55 m, scaling 3.0, multiplier 2.0; a robot radius of 0.15 m on nav2's and
the drawn maps, as benchmark_real_maps.py), with start and goal far apart. Beside the tree runs
a compiled A* (same moves and costs, octile heuristic, core/min_heap's binary heap, its travel
table made beforehand), checked against ``search.least_cost_path`` once per map. Per map, in
milliseconds of CPU time (``--wall``: wall time), medians of ``--repeats`` runs (or of the
steps) and ratios to A* in this run:

- A*: from scratch, start to goal;
- first: a new tree's first answer (the tree made, planned, its path read);
- moving: the start moved along the plan in 0.5 to 1 m steps, goal fixed (A*: from each start);
- drift: the same starts moved up to 4 cells off the plan (the tree re-aims and searches on);
- box: a 0.5 m box dropped on the plan ahead in the map, the planning grid rebuilt (not timed),
  then the tree repaired and answering, against A* on the new map;
- new goal: a new tree for another goal (the old start) against A* for it;
- bytes a cell: the tree's arrays, the map's blocked and costs included.

Then the bytes a cell of trees on 10^6 and 10^7 cells. nav2's maps come from ../shared/maps and
are skipped when it is absent.
"""

import argparse
import copy
import os
import statistics
import time

from aeq_ros.core.learning.go_explore import heuristic
from aeq_ros.core.learning.goal_tree import CERTAIN, GoalTree
from aeq_ros.core.maps.environment import step_cost
from aeq_ros.core.maps.grid import Grid, MAX_COST
from aeq_ros.core.maps.map_problems import (COST_SCALING_FACTOR, drawn_map_values, far_apart_grid,
                                            INFLATION_RADIUS, NAV2_MAPS, ROBOT_RADIUS)
from aeq_ros.core.maps.mapfile import load_map_yaml
from aeq_ros.core.maps.min_heap import pop_first, sift_up
from aeq_ros.core.maps.planning_grid import build_planning_grid
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.maps.search import least_cost_path
from numba import njit
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED_MAPS = os.path.join(REPO, os.pardir, 'shared', 'maps')
MOVES = 8
MULTIPLIER = 2.0
GENERATED_RESOLUTION = 0.05  # metres a cell of the generated maze and random map
DRAWN = ('office:420x300:1', 'aisles:1006x1674:1')
GENERATED = ('maze:101x101:3', 'random:316x316:0.1:2')
QUICK = ('office:420x300:1', 'maze:51x51:3')
BOX_M = 0.5
STEP_M = (0.5, 1.0)
DRIFT_CELLS = 4
MEMORY_SIDES = (1000, 3163)  # 10^6 and 10^7 cells
# The clock: this process's CPU time, which a machine shared with other work leaves steady
# (on an idle machine it is the wall time); --wall: time.perf_counter.
CLOCK = [time.process_time]


@njit(cache=True)
def astar(blocked: np.ndarray, travel: np.ndarray, start: int, goal: int, moves: int) -> float:
    """Return the least cost from start to goal by A* (octile or Manhattan), its arrays new."""
    rows, cols = blocked.shape
    cells = rows * cols
    goal_row, goal_col = goal // cols, goal % cols
    cost = np.full(cells, np.inf)
    key = np.empty(cells)
    heap = np.empty(cells, dtype=np.int32)
    position = np.full(cells, -1, dtype=np.int32)
    cost[start] = 0.0
    key[start] = heuristic(start // cols, start % cols, goal_row, goal_col, moves)
    heap[0] = start
    position[start] = 0
    size = 1
    while size > 0:
        cell = heap[0]
        if cell == goal:
            return cost[goal]
        pop_first(heap, position, key, cost, size)
        size -= 1
        position[cell] = -2
        row, col = cell // cols, cell % cols
        for move in range(moves):
            next_row, next_col, step, _ = step_cost(blocked, travel, row, col, move, goal_row,
                                                    goal_col)
            reached = next_row * cols + next_col
            if reached == cell or position[reached] == -2 or cost[cell] + step >= cost[reached]:
                continue
            cost[reached] = cost[cell] + step
            key[reached] = cost[reached] + heuristic(next_row, next_col, goal_row, goal_col,
                                                     moves)
            if position[reached] == -1:
                heap[size] = reached
                position[reached] = size
                size += 1
            sift_up(heap, position, key, cost, position[reached])
    return np.inf


class Source:
    """A map's OccupancyGrid values and how the preset makes its planning grid."""

    def __init__(self, name, values, resolution, robot_radius, planning_resolution=0.0):
        self.name, self.values, self.resolution = name, np.array(values), resolution
        self.robot_radius, self.planning_resolution = robot_radius, planning_resolution

    def planning(self, values=None):
        """Return the planning grid of the values (the source's own by default)."""
        return build_planning_grid(self.values if values is None else values, self.resolution,
                                   (0.0, 0.0, 0.0), self.robot_radius, self.planning_resolution,
                                   inflation_radius=INFLATION_RADIUS,
                                   cost_scaling_factor=COST_SCALING_FACTOR)


def sources(quick: bool):
    """Yield every map of the benchmark as a Source."""
    if os.path.isdir(SHARED_MAPS) and not quick:
        for name, file_name, planning_resolution in NAV2_MAPS:
            data = load_map_yaml(os.path.join(SHARED_MAPS, file_name))
            yield Source(name, data.values, data.resolution, ROBOT_RADIUS, planning_resolution)
    else:
        print(f'{SHARED_MAPS} is absent (or --quick): the nav2 maps are skipped')
    for spec in QUICK if quick else DRAWN + GENERATED:
        if spec.startswith(('office:', 'aisles:')):
            values, resolution = drawn_map_values(spec)
            yield Source(spec, values, resolution, ROBOT_RADIUS)
        else:
            values = np.where(load_scene(spec).blocked[::-1], 100, 0).astype(np.int8)
            yield Source(spec, values, GENERATED_RESOLUTION, 0.0)


def travel_of(costs):
    """Return the travel table as Trainer.travel forms it (trainer_arrays.travel_costs)."""
    if costs is None or not costs.any():
        return np.zeros((1, 1))
    return MULTIPLIER * costs.astype(np.float64) / MAX_COST


def timed(function, *args):
    """Return (seconds, result) of one call, by CLOCK."""
    began = CLOCK[0]()
    result = function(*args)
    return CLOCK[0]() - began, result


def alternated(repeats, baseline, candidate):
    """
    Time ``baseline`` and ``candidate`` in turns, ``repeats`` times each.

    A shared machine's load then falls on both alike. Each returns (seconds, result); return
    (the baseline's median seconds and last result, the candidate's).
    """
    runs = ([], []), ([], [])
    for _ in range(repeats):
        for (times, results), function in zip(runs, (baseline, candidate)):
            seconds, result = function()
            times.append(seconds)
            results.append(result)
    return tuple((statistics.median(times), results[-1]) for times, results in runs)


def first_answer(blocked, costs, goal, start):
    """Make a tree, plan and read the path: a first request."""
    tree = GoalTree(blocked, costs, MULTIPLIER, MOVES, goal)
    status = tree.plan(start)
    return tree, status, tree.path(start)


def answer(tree, start):
    """Answer one request: plan, then read the path."""
    status = tree.plan(start)
    return status, tree.path(start)


def repair_and_answer(tree, blocked, costs, start):
    """Repair the tree for the new map, then answer."""
    summary = tree.update_map(blocked, costs)
    return summary, answer(tree, start)


def index(cols, cell):
    """Return a (row, col) cell's index."""
    return int(cell[0]) * cols + int(cell[1])


def moved_starts(path, resolution, rng, steps):
    """Return the plan's cells 0.5 to 1 m apart (at most ``steps``, before the goal)."""
    starts, at = [], 0
    while len(starts) < steps:
        at += max(1, int(round(rng.uniform(*STEP_M) / resolution)))
        if at >= len(path) - 1:
            break
        starts.append((int(path[at][0]), int(path[at][1])))
    return starts


def drifted(blocked, cells, rng):
    """Move each cell up to DRIFT_CELLS off in each axis, onto a free cell."""
    rows, cols = blocked.shape
    result = []
    for row, col in cells:
        for _ in range(20):
            d_row, d_col = rng.integers(-DRIFT_CELLS, DRIFT_CELLS + 1, 2)
            cell = (min(rows - 1, max(0, row + int(d_row))),
                    min(cols - 1, max(0, col + int(d_col))))
            if not blocked[cell]:
                break
        else:
            cell = (row, col)
        result.append(cell)
    return result


def box_map(source, planning, path, start, goal):
    """
    Return (blocked, costs) of the map with a 0.5 m box on the plan ahead.

    The first place (halfway first) that leaves a path, else the first that leaves start and
    goal free (a perfect maze has one path only).
    """
    rows = planning.blocked.shape[0]
    factor = planning.factor
    half = max(1, int(round(BOX_M / 2 / source.resolution)))
    disconnected = None
    for fraction in (0.5, 0.4, 0.6, 0.3, 0.7, 0.2, 0.8):
        row, col = path[int(fraction * (len(path) - 1))]
        map_row = (rows - 1 - int(row)) * factor + factor // 2
        map_col = int(col) * factor + factor // 2
        values = source.values.copy()
        values[max(0, map_row - half):map_row + half, max(0, map_col - half):map_col + half] = 100
        changed = source.planning(values)
        if changed.blocked[start] or changed.blocked[goal]:
            continue
        travel = travel_of(changed.costs)
        cols = changed.blocked.shape[1]
        if np.isfinite(astar(changed.blocked, travel, index(cols, start), index(cols, goal),
                             MOVES)):
            return changed.blocked, changed.costs
        disconnected = disconnected or (changed.blocked, changed.costs)
    if disconnected is None:
        raise RuntimeError(f'{source.name}: every box on the plan covers the start or the goal')
    return disconnected


def same_cost(cost, optimum):
    """Whether a cost is the optimum within 1e-9 (relative), inf included."""
    return cost == optimum or abs(cost - optimum) <= 1e-9 * optimum


def ratio(seconds, baseline):
    """Format seconds in ms with their ratio to the baseline."""
    return f'{seconds * 1e3:8.3f} ms {seconds / baseline:6.3f}x'


def measure(source, repeats, steps, rng):
    """Measure one map; print its lines."""
    planning = source.planning()
    grid = far_apart_grid(planning.blocked, source.name, planning.costs)
    blocked, costs, start, goal = planning.blocked, planning.costs, grid.start, grid.goal
    cols = blocked.shape[1]
    travel = travel_of(costs)
    resolution = planning.geometry.resolution
    (astar_s, optimum), (first_s, (tree, status, path)) = alternated(
        repeats, lambda: timed(astar, blocked, travel, index(cols, start), index(cols, goal),
                               MOVES),
        lambda: timed(first_answer, blocked, costs, goal, start))
    checked = least_cost_path(Grid(blocked, start, goal, source.name, costs), MOVES,
                              None if costs is None else travel)[0]
    assert abs(optimum - checked) <= 1e-9 * checked, (optimum, checked)
    assert status == CERTAIN and abs(tree.cost(start) - optimum) <= 1e-9 * optimum
    starts = moved_starts(path, resolution, rng, steps)
    moving, moving_astar = [], []
    for cell in starts:
        moving.append(timed(answer, tree, cell)[0])
        moving_astar.append(timed(astar, blocked, travel, index(cols, cell), index(cols, goal),
                                  MOVES)[0])
    drift, drift_astar = [], []
    for cell in drifted(blocked, starts, rng):
        seconds, (status, _) = timed(answer, tree, cell)
        drift_astar_s, drift_optimum = timed(astar, blocked, travel, index(cols, cell),
                                             index(cols, goal), MOVES)
        assert abs(tree.cost(cell) - drift_optimum) <= 1e-9 * max(1.0, drift_optimum)
        drift.append(seconds)
        drift_astar.append(drift_astar_s)
    robot = starts[len(starts) // 3] if starts else start
    ahead = tree.path(robot)
    new_blocked, new_costs = box_map(source, planning, ahead, robot, goal)
    new_travel = travel_of(new_costs)

    def repaired():
        copied = copy.deepcopy(tree)
        seconds, (summary, _) = timed(repair_and_answer, copied, new_blocked, new_costs, robot)
        return seconds, (summary, copied.cost(robot))

    (box_astar_s, box_optimum), (box_s, (summary, box_cost)) = alternated(
        repeats, lambda: timed(astar, new_blocked, new_travel, index(cols, robot),
                               index(cols, goal), MOVES), repaired)
    assert same_cost(box_cost, box_optimum)
    (goal_astar_s, _), (goal_s, _) = alternated(
        repeats, lambda: timed(astar, blocked, travel, index(cols, robot), index(cols, start),
                               MOVES),
        lambda: timed(first_answer, blocked, costs, start, robot))
    moving_s, moving_astar_s = statistics.median(moving), statistics.median(moving_astar)
    drift_s, drift_astar_s = statistics.median(drift), statistics.median(drift_astar)
    free = int((~blocked).sum())
    print(f'{source.name}: {cols} x {blocked.shape[0]} cells at {resolution:g} m, {free} free, '
          f'optimum {optimum:.2f} cells')
    print(f'  A* from scratch    {astar_s * 1e3:8.3f} ms')
    print(f'  first answer       {ratio(first_s, astar_s)}')
    print(f'  moving start       {ratio(moving_s, moving_astar_s)}  ({len(moving)} starts, '
          f'A* {moving_astar_s * 1e3:.3f} ms)')
    print(f'  drifted start      {ratio(drift_s, drift_astar_s)}  (A* {drift_astar_s * 1e3:.3f}'
          f' ms)')
    print(f'  0.5 m box on plan  {ratio(box_s, box_astar_s)}  (A* {box_astar_s * 1e3:.3f} ms; '
          f'{summary.changed_cells} cells changed, {summary.dropped} of '
          f'{summary.dropped + summary.kept} certain dropped)')
    print(f'  new goal           {ratio(goal_s, goal_astar_s)}  (A* {goal_astar_s * 1e3:.3f} ms)')
    print(f'  bytes a cell       {tree.nbytes / blocked.size:8.2f}')
    return {'name': source.name, 'free': free, 'astar': astar_s, 'first': first_s / astar_s,
            'moving': moving_s, 'moving_ratio': moving_s / moving_astar_s,
            'box': box_s / box_astar_s, 'goal': goal_s / goal_astar_s}


def memory(sides, rng):
    """Print the bytes a cell of trees on square random maps."""
    for side in sides:
        blocked = rng.random((side, side)) < 0.1
        costs = rng.integers(0, MAX_COST + 1, (side, side)).astype(np.uint8)
        tree = GoalTree(blocked, costs, MULTIPLIER, MOVES, (side - 1, side - 1))
        tree.plan((side - 1, side - 8))
        print(f'memory: {side * side} cells, tree {tree.nbytes / 2 ** 20:.1f} MiB, '
              f'{tree.nbytes / blocked.size:.2f} bytes a cell (map included)')
        del tree


def main() -> None:
    """Run the benchmark; print one block a map, then the memory lines."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--steps', type=int, default=20)
    parser.add_argument('--quick', action='store_true', help='two small maps, 3 repeats')
    parser.add_argument('--wall', action='store_true', help='wall time, not CPU time')
    options = parser.parse_args()
    if options.wall:
        CLOCK[0] = time.perf_counter
    repeats = 3 if options.quick else options.repeats
    rng = np.random.default_rng(0)
    warm = Source('warm-up', np.zeros((30, 30), dtype=np.int8), 0.05, 0.0)
    warm.values[10:20, 15] = 100
    measure(warm, 1, 3, rng)  # loads every compiled function
    print()
    rows = [measure(source, repeats, options.steps, rng) for source in sources(options.quick)]
    print()
    print('map: free cells, A* ms, first x A*, moving-start ms and x A*, box x A*, new goal x A*')
    for row in rows:
        print(f"{row['name']}: {row['free']}, {row['astar'] * 1e3:.2f}, {row['first']:.2f}x, "
              f"{row['moving'] * 1e3:.3f} ms {row['moving_ratio']:.4f}x, {row['box']:.3f}x, "
              f"{row['goal']:.2f}x")
    memory(MEMORY_SIDES[:1] if options.quick else MEMORY_SIDES, rng)


if __name__ == '__main__':
    main()
