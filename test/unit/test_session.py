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

"""The learner's decisions without ROS: warm starts, checkpoints, unchanged inputs."""

from aeq_ros.core.config import LearnerConfig, LearnerNodeConfig
from aeq_ros.core.learning.trainer import new_trainer
from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.maps.scenes import load_scene
from aeq_ros.core.serving.session import MapInput, PlanningSession
from aeq_ros.core.storage.checkpoint import save_checkpoint
import numpy as np

SCENE1 = load_scene('scene1')
MOVED_WALL = SCENE1.blocked.copy()
MOVED_WALL[:10, 6] = False
MOVED_WALL[:10, 5] = True


def session(checkpoint_path='', seed=3):
    """Return a session on scene1 with a checkpoint path."""
    made = PlanningSession(LearnerConfig(seed=seed),
                           LearnerNodeConfig(checkpoint_path=checkpoint_path, checkpoint_every=20))
    made.blocked, made.start, made.goal = SCENE1.blocked, SCENE1.start, SCENE1.goal
    return made


def test_a_warm_run_resumes_warm_after_a_restart(tmp_path):
    path = str(tmp_path / 'learner.npz')
    first = session(path)
    assert not first.begin().warm
    first.trainer.train()
    first.blocked = MOVED_WALL
    assert first.begin().warm
    first.train_for(10.0, max_episodes=40)  # checkpoints at episodes 20 and 40
    learned = first.trainer.q.copy()
    first.release()  # the node stops: its claim on the path ends with it
    again = session(path)  # the node starts again, on the moved wall
    again.blocked = MOVED_WALL
    run = again.begin()
    assert (run.resumed_from, run.warm, run.checkpoint_note) == (40, True, '')
    assert np.array_equal(again.trainer.q, learned)
    assert again.trainer.config.schedule == 'constant'


def test_only_the_first_run_resumes(tmp_path):
    path = str(tmp_path / 'learner.npz')
    earlier = new_trainer(SCENE1, LearnerConfig(seed=3))
    earlier.train(60)
    save_checkpoint(path, earlier)
    made = session(path)
    assert made.begin().resumed_from == 60
    made.goal = (11, 11)  # an RViz goal: a new run, fresh, and the checkpoint is not touched
    run = made.begin()
    assert (run.resumed_from, run.checkpoint_note) == (None, '')
    assert not (tmp_path / 'learner.npz.rejected').exists()


def test_a_checkpoint_with_wrongly_typed_arrays_is_set_aside(tmp_path):
    path = tmp_path / 'learner.npz'
    trainer = new_trainer(SCENE1, LearnerConfig(seed=3))
    trainer.train(30)
    save_checkpoint(str(path), trainer)
    with np.load(path, allow_pickle=False) as archive:
        arrays = {name: archive[name] for name in archive.files}
    for damage in ({'episode': np.array([1, 2])}, {'rng_state': np.array('[1, 2]')},
                   {'q': arrays['q'].astype(np.float32)}):
        np.savez(path, **{**arrays, **damage})
        made = session(str(path))
        run = made.begin()
        assert run.resumed_from is None and 'damaged' in run.checkpoint_note
        assert made.trainer.episode == 0 and not made.trainer.q.any()
        made.release()
        (tmp_path / 'learner.npz.rejected').replace(path)


def test_unchanged_inputs_are_recognised():
    made = session()
    made.begin()
    assert made.unchanged()
    made.blocked = MOVED_WALL.copy()
    assert not made.unchanged()
    made.blocked = SCENE1.blocked.copy()  # equal values, another array
    assert made.unchanged()
    made.config = LearnerConfig(seed=4)
    assert not made.unchanged()


def test_a_new_map_at_a_freed_maps_address_is_planned_on_afresh():
    made = session()
    geometry = GridGeometry(1.0, 0.0, 0.0, 0.0, 1, 3)
    first = MapInput(np.zeros((1, 3), dtype=np.int8), geometry, 'map')
    made.set_inputs(first, None, None)
    assert not made.blocked.any()
    address = id(first)
    del first
    # CPython gives a freed object's address to the next one of its size: a session keyed on
    # id() would take such a map for the one before.
    for _ in range(100):
        second = MapInput(np.array([[0, 100, 0]], dtype=np.int8), geometry, 'map')
        if id(second) == address:
            break
    made.set_inputs(second, None, None)
    assert made.blocked.tolist() == [[False, True, False]]


def test_a_map_input_with_costs_is_planned_on_as_the_costmap_says():
    made = session()
    geometry = GridGeometry(1.0, 0.0, 0.0, 0.0, 1, 4)
    values = np.zeros((1, 4), dtype=np.int8)  # the map says free; the costmap knows better
    costs = np.array([[0, 254, 120, 253]], dtype=np.uint8)
    made.set_inputs(MapInput(values, geometry, 'map', costs), None, None)
    assert made.blocked.tolist() == [[False, True, False, True]]
    assert made.planning.costs.tolist() == [[0, 0, 120, 0]]
    made.set_inputs(MapInput(values, geometry, 'map'), None, None)  # no costs: the map
    assert not made.blocked.any()
