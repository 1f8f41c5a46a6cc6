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

"""map_server's LoadMap result for each part of a map file that fails."""

from aeq_ros.core.maps.mapfile import IMAGE, MapFileError, METADATA, MISSING
from aeq_ros.messages.load_map import load_map_result
from nav_msgs.srv import LoadMap
import pytest


@pytest.mark.parametrize('part, result', [
    (MISSING, LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST),
    (METADATA, LoadMap.Response.RESULT_INVALID_MAP_METADATA),
    (IMAGE, LoadMap.Response.RESULT_INVALID_MAP_DATA),
    ('something else', LoadMap.Response.RESULT_UNDEFINED_FAILURE),
])
def test_load_map_result_of_each_failing_part(part, result):
    assert load_map_result(MapFileError('m.yaml', 'broken', part)) == result
