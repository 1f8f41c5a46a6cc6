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

"""core/serving/tf_buffer.py: chains, interpolation, no extrapolation, static and dynamic."""

import math

from aeq_ros.core.serving.tf_buffer import (Pose2D, robot_pose, TfBuffer, Transform,
                                            transform_pose, TransformError, yaw_quaternion)
import pytest


def planar(x, y, yaw=0.0):
    return Transform((x, y, 0.0), yaw_quaternion(yaw))


def nav2_tree():
    """Return map -> odom (static here) -> base_link (moving along x) -> laser (static)."""
    buffer = TfBuffer()
    buffer.set_transform('map', 'odom', 0.0, planar(1.0, 2.0, math.pi / 2), static=True)
    buffer.set_transform('base_link', 'laser', 0.0, planar(0.2, 0.0), static=True)
    for second in range(5):
        buffer.set_transform('odom', 'base_link', 100.0 + second, planar(float(second), 0.0))
    return buffer


def test_a_chain_is_composed_through_the_common_ancestor():
    buffer = nav2_tree()
    # base_link at odom (3, 0), odom turned a quarter and moved (1, 2) in map: (1, 5) in map.
    where = buffer.lookup('map', 'base_link', 103.0)
    assert where.translation[:2] == pytest.approx((1.0, 5.0))
    assert where.yaw == pytest.approx(math.pi / 2)
    laser = buffer.lookup('map', 'laser', 103.0)
    assert laser.translation[:2] == pytest.approx((1.0, 5.2))
    # Down and up: the laser seen from odom, and odom seen from the laser (the inverse).
    back = buffer.lookup('laser', 'odom', 103.0) * buffer.lookup('odom', 'laser', 103.0)
    assert back.translation == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert back.yaw == pytest.approx(0.0, abs=1e-12)


def test_between_samples_translation_and_yaw_are_interpolated():
    buffer = TfBuffer()
    buffer.set_transform('odom', 'base_link', 10.0, planar(0.0, 0.0, 0.0))
    buffer.set_transform('odom', 'base_link', 12.0, planar(2.0, 4.0, math.pi / 2))
    where = buffer.lookup('odom', 'base_link', 10.5)
    assert where.translation[:2] == pytest.approx((0.5, 1.0))
    assert where.yaw == pytest.approx(math.pi / 8)
    # Across +-pi, the short way round (slerp), not through 0.
    buffer.set_transform('odom', 'other', 0.0, planar(0.0, 0.0, math.pi - 0.1))
    buffer.set_transform('odom', 'other', 1.0, planar(0.0, 0.0, -math.pi + 0.1))
    assert abs(buffer.lookup('odom', 'other', 0.5).yaw) == pytest.approx(math.pi)


def test_a_time_outside_the_samples_is_refused_with_tf2s_and_nav2s_words():
    buffer = nav2_tree()
    with pytest.raises(TransformError) as future:
        buffer.lookup('map', 'base_link', 104.5)
    assert future.value.kind == 'extrapolation'
    assert str(future.value).startswith(
        'Lookup would require extrapolation into the future.  Requested time 104.500000 but '
        'the latest data is at time 104.000000')
    assert future.value.nav2_message().startswith(
        'Extrapolation Error looking up target frame: Lookup would require extrapolation')
    with pytest.raises(TransformError, match='extrapolation into the past'):
        buffer.lookup('map', 'base_link', 99.0)
    # Within transform_tolerance of the newest sample, the newest answers.
    assert buffer.lookup('map', 'base_link', 104.2, tolerance=0.3).translation[1] == \
        pytest.approx(6.0)


def test_time_zero_is_the_latest_time_the_whole_chain_has():
    buffer = nav2_tree()
    assert buffer.lookup('map', 'laser').translation[:2] == pytest.approx((1.0, 6.2))
    buffer.set_transform('map', 'odom', 103.0, planar(0.0, 0.0))  # now dynamic, older
    # The chain's latest common time is 103: base_link at 3, odom at the origin.
    assert buffer.lookup('map', 'base_link').translation[:2] == pytest.approx((3.0, 0.0))


def test_static_transforms_stay_and_dynamic_ones_age_out():
    buffer = TfBuffer(cache_time=10.0)
    buffer.set_transform('map', 'odom', 0.0, planar(1.0, 0.0), static=True)
    for second in range(30):
        buffer.set_transform('odom', 'base_link', float(second), planar(float(second), 0.0))
    assert buffer.lookup('map', 'odom', 1e9).translation[0] == pytest.approx(1.0)
    assert buffer.lookup('odom', 'base_link', 19.0).translation[0] == pytest.approx(19.0)
    with pytest.raises(TransformError, match='into the past'):
        buffer.lookup('odom', 'base_link', 18.5)


def test_unknown_and_unconnected_frames_say_which():
    buffer = nav2_tree()
    with pytest.raises(TransformError, match='"earth" passed to lookupTransform argument '
                                             'target_frame does not exist') as unknown:
        buffer.lookup('earth', 'base_link')
    assert unknown.value.kind == 'lookup'
    buffer.set_transform('world', 'camera', 0.0, planar(0.0, 0.0), static=True)
    with pytest.raises(TransformError, match="between 'map' and 'camera'") as apart:
        buffer.lookup('map', 'camera')
    assert apart.value.kind == 'connectivity'


def test_bad_transforms_are_refused():
    buffer = TfBuffer()
    with pytest.raises(ValueError, match='two different frames'):
        buffer.set_transform('map', 'map', 0.0, planar(0.0, 0.0))
    with pytest.raises(ValueError, match='non-zero finite quaternion'):
        buffer.set_transform('map', 'odom', 0.0, Transform((0, 0, 0), (0, 0, 0, 0)))
    with pytest.raises(ValueError, match='not finite'):
        buffer.set_transform('map', 'odom', 0.0, planar(math.nan, 0.0))


def test_the_robot_pose_and_a_pose_from_odom_into_map():
    buffer = nav2_tree()
    pose = robot_pose(buffer, 'map', 'base_link', 0.3)
    assert (pose.x, pose.y, pose.yaw) == pytest.approx((1.0, 6.0, math.pi / 2))
    goal = transform_pose(buffer, Pose2D(2.0, 0.0, 0.0, 'odom', 101.0), 'map', 0.3)
    assert (goal.x, goal.y, goal.yaw) == pytest.approx((1.0, 4.0, math.pi / 2))
    assert goal.frame_id == 'map' and goal.stamp == 101.0
    with pytest.raises(TransformError, match='into the future'):
        transform_pose(buffer, Pose2D(2.0, 0.0, 0.0, 'base_link', 200.0), 'map', 0.3)
