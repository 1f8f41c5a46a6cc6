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
A TF buffer as tf2 keeps one, without ROS: transforms by frame, looked up through a chain.

Fed the transforms of ``/tf`` (dynamic: the samples of the last ``cache_time`` seconds of each
frame, 10 s as tf2's default) and ``/tf_static`` (static: kept, valid at every time). A lookup
composes the chain from the source frame up to the common ancestor and down to the target,
each link interpolated at the requested time (translation linearly, rotation by slerp) and
never extrapolated: a time outside a link's samples is refused with tf2's words. Time 0 asks
for the latest time every link of the chain has, as tf2's ``TimePointZero``.

``transform_tolerance`` is nav2's (costmap's default 0.3 s): nav2 waits that long for the sample
a pose's stamp needs; here, where nothing waits, a stamp at most that much newer than the
newest sample of a link is answered with the newest sample.
"""

import bisect
from dataclasses import dataclass, field
import math
import threading
from typing import Dict, List, Optional, Sequence, Tuple

Vector = Tuple[float, float, float]
Quaternion = Tuple[float, float, float, float]  # x, y, z, w, as geometry_msgs has it

CACHE_TIME = 10.0  # seconds of samples kept per frame (tf2's default cache time)


class TransformError(Exception):
    """A lookup that cannot be answered; ``kind``: tf2's lookup, connectivity, extrapolation."""

    NAV2_PREFIX = {'lookup': 'No Transform available Error looking up target frame: ',
                   'connectivity': 'Connectivity Error looking up target frame: ',
                   'extrapolation': 'Extrapolation Error looking up target frame: '}

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind

    def nav2_message(self) -> str:
        """Return the error as nav2's transformPoseInTargetFrame logs it."""
        return self.NAV2_PREFIX[self.kind] + str(self)


@dataclass(frozen=True)
class Transform:
    """A rigid transform: a point p of the child frame is ``rotation * p + translation``."""

    translation: Vector = (0.0, 0.0, 0.0)
    rotation: Quaternion = (0.0, 0.0, 0.0, 1.0)

    def __mul__(self, other: 'Transform') -> 'Transform':
        """Return self after other: the transform of other's child into self's parent."""
        moved = rotate(self.rotation, other.translation)
        return Transform(tuple(a + b for a, b in zip(self.translation, moved)),
                         quaternion_product(self.rotation, other.rotation))

    def inverse(self) -> 'Transform':
        """Return the transform back."""
        x, y, z, w = self.rotation
        conjugate = (-x, -y, -z, w)
        moved = rotate(conjugate, self.translation)
        return Transform(tuple(-value for value in moved), conjugate)

    @property
    def yaw(self) -> float:
        """Return the rotation's angle about z (radians), as tf2::getYaw gives it."""
        x, y, z, w = self.rotation
        return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def quaternion_product(a: Quaternion, b: Quaternion) -> Quaternion:
    """Return the Hamilton product a b (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def rotate(q: Quaternion, v: Vector) -> Vector:
    """Return the vector v rotated by the unit quaternion q."""
    x, y, z, _ = quaternion_product(quaternion_product(q, (v[0], v[1], v[2], 0.0)),
                                    (-q[0], -q[1], -q[2], q[3]))
    return (x, y, z)


def yaw_quaternion(yaw: float) -> Quaternion:
    """Return the quaternion of a rotation by ``yaw`` about z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def normalized(q: Sequence[float]) -> Quaternion:
    """Return q scaled to unit length; raise ValueError for a zero or non-finite one."""
    norm = math.sqrt(sum(value * value for value in q))
    if not math.isfinite(norm) or norm < 1e-9:
        raise ValueError(f'a rotation must be a non-zero finite quaternion, not {tuple(q)}')
    return tuple(value / norm for value in q)


def slerp(a: Quaternion, b: Quaternion, ratio: float) -> Quaternion:
    """Return the spherical interpolation from a (ratio 0) to b (ratio 1), the short way."""
    dot = sum(p * q for p, q in zip(a, b))
    if dot < 0.0:
        b, dot = tuple(-value for value in b), -dot
    if dot > 0.9995:  # nearly the same: a normalized straight line is as good
        return normalized([p + ratio * (q - p) for p, q in zip(a, b)])
    angle = math.acos(dot)
    wa, wb = math.sin((1.0 - ratio) * angle), math.sin(ratio * angle)
    return normalized([wa * p + wb * q for p, q in zip(a, b)])


def interpolate(a: Transform, b: Transform, ratio: float) -> Transform:
    """Return the transform a fraction ``ratio`` of the way from a to b."""
    return Transform(tuple(p + ratio * (q - p) for p, q in zip(a.translation, b.translation)),
                     slerp(a.rotation, b.rotation, ratio))


def _time(seconds: float) -> str:
    return f'{seconds:.6f}'


@dataclass
class _Link:
    """One frame's transform to its parent: a static one, or samples in time order."""

    parent: str
    static: Optional[Transform] = None
    stamps: List[float] = field(default_factory=list)
    samples: List[Transform] = field(default_factory=list)


class TfBuffer:
    """The transforms received, by child frame, and lookups through them."""

    def __init__(self, cache_time: float = CACHE_TIME):
        if not cache_time > 0:
            raise ValueError(f'cache_time must be above 0 s, not {cache_time}')
        self.cache_time = cache_time
        self.links: Dict[str, _Link] = {}
        self.lock = threading.RLock()  # fed by subscriptions, read by goals' threads

    def set_transform(self, parent: str, child: str, stamp: float, transform: Transform,
                      static: bool = False) -> None:
        """Add one transform of ``child`` into ``parent`` at ``stamp`` (seconds)."""
        with self.lock:
            self._set(parent, child, stamp, transform, static)

    def _set(self, parent: str, child: str, stamp: float, transform: Transform,
             static: bool) -> None:
        parent, child = parent.lstrip('/'), child.lstrip('/')
        if not parent or not child or parent == child:
            raise ValueError(f'a transform needs two different frames, not {parent!r} -> '
                             f'{child!r}')
        transform = Transform(tuple(float(v) for v in transform.translation),
                              normalized(transform.rotation))
        if not all(math.isfinite(v) for v in transform.translation) or \
                not math.isfinite(stamp):
            raise ValueError(f'the transform {parent} -> {child} is not finite')
        link = self.links.get(child)
        if link is None or link.parent != parent or static:  # a new parent starts anew
            link = self.links[child] = _Link(parent)
        if static:
            link.static = transform
            return
        if link.static is not None:
            link.static = None
        index = bisect.bisect_left(link.stamps, stamp)
        if index < len(link.stamps) and link.stamps[index] == stamp:
            link.samples[index] = transform
        else:
            link.stamps.insert(index, stamp)
            link.samples.insert(index, transform)
        keep = bisect.bisect_left(link.stamps, link.stamps[-1] - self.cache_time)
        del link.stamps[:keep], link.samples[:keep]

    def _chain(self, frame: str) -> List[str]:
        chain = [frame]
        while chain[-1] in self.links and len(chain) <= len(self.links) + 1:
            chain.append(self.links[chain[-1]].parent)
        return chain

    def has_frame(self, frame: str) -> bool:
        """Say whether a frame appears in any transform received."""
        return frame in self.links or any(link.parent == frame for link in self.links.values())

    def lookup(self, target: str, source: str, stamp: float = 0.0,
               tolerance: float = 0.0) -> Transform:
        """
        Return the transform of ``source`` into ``target`` at ``stamp`` (0: the latest).

        Raise TransformError (tf2's words) when a frame is unknown, the two are not connected,
        or a link has no sample for the time.
        """
        with self.lock:
            return self._lookup(target, source, stamp, tolerance)

    def _lookup(self, target: str, source: str, stamp: float, tolerance: float) -> Transform:
        target, source = target.lstrip('/'), source.lstrip('/')
        for frame, argument in ((target, 'target_frame'), (source, 'source_frame')):
            if not self.has_frame(frame):
                raise TransformError('lookup', f'"{frame}" passed to lookupTransform argument '
                                               f'{argument} does not exist. ')
        if target == source:
            return Transform()
        up, down = self._chain(source), self._chain(target)
        common = next((frame for frame in up if frame in down), None)
        if common is None:
            raise TransformError('connectivity', 'Could not find a connection between '
                                 f"'{target}' and '{source}' because they are not part of "
                                 'the same tree.Tf has two or more unconnected trees.')
        links = up[:up.index(common)] + down[:down.index(common)]
        if stamp == 0.0:
            dynamic = [self.links[frame].stamps[-1] for frame in links
                       if self.links[frame].static is None]
            stamp = min(dynamic) if dynamic else 0.0
        source_up = Transform()
        for frame in reversed(up[:up.index(common)]):
            source_up = source_up * self._at(frame, stamp, tolerance)
        target_up = Transform()
        for frame in reversed(down[:down.index(common)]):
            target_up = target_up * self._at(frame, stamp, tolerance)
        return target_up.inverse() * source_up

    def _at(self, child: str, stamp: float, tolerance: float) -> Transform:
        link = self.links[child]
        if link.static is not None or stamp == 0.0:
            return link.static if link.static is not None else link.samples[-1]
        stamps = link.stamps
        where = f', when looking up transform from frame [{child}] to frame [{link.parent}]'
        if stamp > stamps[-1]:
            if stamp - stamps[-1] <= tolerance:
                return link.samples[-1]
            raise TransformError('extrapolation', 'Lookup would require extrapolation into '
                                 f'the future.  Requested time {_time(stamp)} but the latest '
                                 f'data is at time {_time(stamps[-1])}' + where)
        if stamp < stamps[0]:
            raise TransformError('extrapolation', 'Lookup would require extrapolation into '
                                 f'the past.  Requested time {_time(stamp)} but the earliest '
                                 f'data is at time {_time(stamps[0])}' + where)
        index = bisect.bisect_left(stamps, stamp)
        if stamps[index] == stamp:
            return link.samples[index]
        before, after = stamps[index - 1], stamps[index]
        return interpolate(link.samples[index - 1], link.samples[index],
                           (stamp - before) / (after - before))


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: metres and radians in ``frame_id`` at ``stamp`` (seconds)."""

    x: float
    y: float
    yaw: float
    frame_id: str
    stamp: float = 0.0


def robot_pose(buffer: TfBuffer, global_frame: str, robot_base_frame: str,
               tolerance: float) -> Pose2D:
    """
    Return the robot's latest pose, ``robot_base_frame`` in ``global_frame``.

    As nav2's Costmap2DROS::getRobotPose; raise TransformError.
    """
    where = buffer.lookup(global_frame, robot_base_frame, 0.0, tolerance)
    return Pose2D(where.translation[0], where.translation[1], where.yaw, global_frame)


def transform_pose(buffer: TfBuffer, pose: Pose2D, target_frame: str,
                   tolerance: float) -> Pose2D:
    """Return a pose in ``target_frame`` at its stamp (0: the latest); raise TransformError."""
    if pose.frame_id.lstrip('/') == target_frame.lstrip('/'):
        return Pose2D(pose.x, pose.y, pose.yaw, target_frame, pose.stamp)
    moved = buffer.lookup(target_frame, pose.frame_id, pose.stamp, tolerance) * \
        Transform((pose.x, pose.y, 0.0), yaw_quaternion(pose.yaw))
    return Pose2D(moved.translation[0], moved.translation[1], moved.yaw, target_frame,
                  pose.stamp)
