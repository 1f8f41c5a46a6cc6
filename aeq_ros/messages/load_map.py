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

"""map_server's LoadMap result codes for a map file that failed to load."""

from aeq_ros.core.maps import mapfile
from nav_msgs.srv import LoadMap

# map_server's LoadMap results for each part of a map file that can fail (map_io.cpp: an empty
# name gives MAP_DOES_NOT_EXIST, the YAML's content INVALID_MAP_METADATA, the image's
# INVALID_MAP_DATA). A missing YAML file gives MAP_DOES_NOT_EXIST here, as its name says;
# map_server reports it as INVALID_MAP_METADATA (yaml-cpp's BadFile).
LOAD_MAP_RESULTS = {mapfile.MISSING: LoadMap.Response.RESULT_MAP_DOES_NOT_EXIST,
                    mapfile.METADATA: LoadMap.Response.RESULT_INVALID_MAP_METADATA,
                    mapfile.IMAGE: LoadMap.Response.RESULT_INVALID_MAP_DATA}


def load_map_result(error: mapfile.MapFileError) -> int:
    """Return the LoadMap result code of a map file that failed to load."""
    return LOAD_MAP_RESULTS.get(error.part, LoadMap.Response.RESULT_UNDEFINED_FAILURE)
