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

"""Planning problems on real maps: where the obstacles a clearance is measured from lie."""

from aeq_ros.core.maps.map_problems import (drawn_map_problem, map_file_problem, MapProblem,
                                            obstacle_centres)
from aeq_ros.core.maps.map_saver import save_map
from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.maps.scenes import load_scene
import numpy as np


def test_obstacles_of_a_map_file_are_its_occupied_and_unknown_cells(tmp_path):
    values = np.zeros((20, 30), dtype=np.int8)
    values[4, 7] = 100  # occupied: row 4 from the bottom, column 7
    values[12, 20] = -1  # unknown counts, as the planning grid reads it
    save_map(values, 0.1, (-1.0, 2.0, 0.0), str(tmp_path / 'm.yaml'))
    problem = map_file_problem(str(tmp_path / 'm.yaml'), name='m')
    centres = sorted(map(tuple, np.round(obstacle_centres(problem), 6)))
    assert centres == [(-0.25, 2.45), (1.05, 3.25)]


def test_obstacles_of_a_drawn_map_and_of_a_scene():
    problem = drawn_map_problem('office:300x260:4')
    assert problem.data.resolution == 0.05 and not problem.data.values.flags.writeable
    assert len(obstacle_centres(problem)) == int((problem.data.values == 100).sum())
    assert problem.planning.costs is not None
    scene = load_scene('scene1')
    geometry = GridGeometry(1.0, 0.0, 0.0, 0.0, scene.rows, scene.cols)
    assert len(obstacle_centres(MapProblem(scene, geometry))) == int(scene.blocked.sum())
