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

"""A node's state on the diagnostics topic: a one-status DiagnosticArray."""

from typing import Dict

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue


def word(value) -> str:
    """Write a value as the diagnostics keys hold it: true/false, '' for None, 6 digits."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if value is None:
        return ''
    if isinstance(value, float):
        return f'{value:.6g}'
    return str(value)


def state_array(node_name: str, level: bytes, message: str, values: Dict[str, object],
                stamp) -> DiagnosticArray:
    """Build a one-status DiagnosticArray for the diagnostics topic."""
    array = DiagnosticArray()
    array.header.stamp = stamp
    array.status.append(DiagnosticStatus(
        level=level, name=node_name, message=message, hardware_id='',
        values=[KeyValue(key=key, value=word(value)) for key, value in values.items()]))
    return array
