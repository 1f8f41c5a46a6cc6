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
The global costmap node's decisions without ROS: what it holds between callbacks, what each does.

It makes the costmap of the layers at configure (or says why not: the global costmap needs a
static layer), keeps each observation source's latest scan until the next update and marks it
there; a scan whose transform has not come yet waits for the next update unless a newer scan
comes first (nav2's tf2 message filter waits likewise), one whose transform failed otherwise
is dropped, to be warned about. A clear forgets the scans waiting, so that a scan taken
before the clear is not marked after it. The map callback runs beside the updates (a new map
must reach a goal that plans now): ``lock`` guards the costmap.
"""

import threading
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from aeq_ros.core.maps.planning_grid import GridGeometry
from aeq_ros.core.serving.costmap import CostmapSettings, GlobalCostmap, Layers, layers_of
from aeq_ros.core.serving.obstacle_layer import ObservationSource
from aeq_ros.core.serving.tf_buffer import robot_pose, TfBuffer, TransformError
import numpy as np

# A source's scan, as received (the core reads nothing of it: ``points_of`` does).
Scan = Any
# Where a scan's sensor was and the end points of its beams, in the costmap's frame.
ScanPoints = Tuple[Tuple[float, float], np.ndarray]


def layers_or_problem(plugins: Sequence[str], read: Callable[[str, Any], Any]
                      ) -> Tuple[Layers, str]:
    """Return the layers ``plugins`` ask for and '', or no layers and why they cannot be used."""
    try:
        return layers_of(plugins, read), ''
    except ValueError as error:  # refused at configure, with the reason
        return layers_of([], read), str(error)


def transform_not_yet_come(error: TransformError) -> bool:
    """Whether a scan's transform failed only because TF has not reached its stamp yet."""
    return error.kind == 'extrapolation' and 'future' in str(error)


class CostmapUpdates:
    """The global costmap (None until configured) and the scans waiting for its next update."""

    def __init__(self):
        self.costmap: Optional[GlobalCostmap] = None
        self.scans: Dict[str, Tuple[ObservationSource, Scan]] = {}
        self.lock = threading.Lock()

    def configure(self, settings: CostmapSettings, layers: Layers, problem: str = '') -> str:
        """Make the costmap of ``layers``; return why it cannot be made ('' when it is)."""
        if not problem and layers.static is None:
            problem = 'the global costmap needs static_layer'
        if not problem:
            try:
                self.costmap = GlobalCostmap(settings, layers.inflation, layers.sources,
                                             layers.static)
            except ValueError as error:
                problem = str(error)
        return problem

    def cleanup(self) -> None:
        """Forget the costmap and the scans (the node's cleanup)."""
        self.costmap, self.scans = None, {}

    @property
    def ready(self) -> bool:
        """Whether there is a costmap yet (configured, and a map received)."""
        return self.costmap is not None and self.costmap.geometry is not None

    def take_scan(self, source: ObservationSource, scan: Scan) -> None:
        """Keep ``scan`` as its source's latest, for the next update."""
        self.scans[source.name] = (source, scan)

    def set_map(self, values_bottom_up: np.ndarray, geometry: GridGeometry) -> None:
        """Take a new map (already checked) into the static layer."""
        with self.lock:
            self.costmap.set_map(values_bottom_up, geometry)

    def update(self, points_of: Callable[[ObservationSource, Scan], ScanPoints]
               ) -> Optional[List[Tuple[ObservationSource, TransformError]]]:
        """
        Mark the scans waiting; return those dropped and why (None: there was nothing to do).

        ``points_of(source, scan)`` gives a scan in the costmap's frame or raises the
        TransformError of its lookup.
        """
        if not self.ready or not self.scans:
            return None
        scans, self.scans, dropped = list(self.scans.values()), {}, []
        with self.lock:
            for source, scan in scans:
                try:
                    origin, points = points_of(source, scan)
                except TransformError as error:
                    if transform_not_yet_come(error):
                        self.scans.setdefault(source.name, (source, scan))
                    else:
                        dropped.append((source, error))
                    continue
                self.costmap.refresh(self.costmap.add_scan(origin, points, source))
        return dropped

    def snapshot(self) -> Tuple[np.ndarray, GridGeometry, np.ndarray]:
        """Return the map's values, its geometry and a copy of the costs (no update changes it)."""
        with self.lock:
            return self.costmap.map_values, self.costmap.geometry, self.costmap.costs.copy()

    def clear_all(self) -> None:
        """Clear the whole costmap to the static layer (nav2's clear_entirely)."""
        with self.lock:
            self.costmap.clear()
            self.scans = {}

    def clear_around_robot(self, buffer: TfBuffer, side: float, invert: bool
                           ) -> Optional[TransformError]:
        """
        Clear the square of ``side`` metres around the robot, or all but it (``invert``).

        Return why the robot's pose is unknown (then nothing is cleared), or None.
        """
        settings = self.costmap.settings
        try:
            pose = robot_pose(buffer, settings.global_frame, settings.robot_base_frame,
                              settings.transform_tolerance)
        except TransformError as error:
            return error
        with self.lock:
            self.costmap.clear(self.costmap.square_around(pose.x, pose.y, side), invert)
        return None
