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

"""The aeq/episode protocol: one DiagnosticStatus per episode, its keys as text, and its parser."""

from typing import Dict, Optional

from aeq_ros.messages.diagnostics import word
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

EPISODE_KEYS = ('run_id', 'episode', 'success', 'steps', 'return', 'epsilon', 'alpha',
                'path_length', 'optimal_length', 'converged', 'first_episode', 'episodes')
# The episode a run began at (above 0 when it resumed from a checkpoint) and its budget: what a
# subscriber needs to tell a resume or a lost episode from a gap. Optional, so that a message
# without them (an older learner, a hand-made one) still reads: first 0, budget unknown.
OPTIONAL_EPISODE_KEYS = {'first_episode': '0', 'episodes': ''}


def episode_status(node_name: str, run_id: str, result, optimal_length: Optional[int],
                   algorithm: str, first_episode: int = 0,
                   episodes: Optional[int] = None) -> DiagnosticStatus:
    """One aeq/episode message: the keys of EPISODE_KEYS as strings, and a readable line."""
    values = {
        'run_id': run_id, 'episode': result.episode, 'success': result.success,
        'steps': result.steps, 'return': result.episode_return, 'epsilon': result.epsilon,
        'alpha': result.alpha, 'path_length': result.path_length,
        'optimal_length': optimal_length, 'converged': result.converged,
        'first_episode': first_episode, 'episodes': episodes}
    path = 'no path yet' if result.path_length is None else \
        f'greedy path {result.path_length} moves (optimum {optimal_length})'
    message = (f'{algorithm} run {run_id} episode {result.episode}: '
               f"{'reached the goal' if result.success else 'missed'} in {result.steps} steps, "
               f'epsilon {result.epsilon:.3f}, {path}'
               f"{', converged' if result.converged else ''}")
    return DiagnosticStatus(
        level=DiagnosticStatus.OK, name=node_name, message=message, hardware_id='',
        values=[KeyValue(key=key, value=word(values[key])) for key in EPISODE_KEYS])


def episode_fields(status: DiagnosticStatus) -> Dict[str, object]:
    """Parse an aeq/episode message back into typed values; raises ValueError if malformed."""
    raw = dict(OPTIONAL_EPISODE_KEYS, **{pair.key: pair.value for pair in status.values})
    missing = [key for key in EPISODE_KEYS if key not in raw]
    if missing:
        raise ValueError(f'episode message from {status.name!r} lacks {", ".join(missing)}')

    kinds = {'run_id': str, 'episode': int, 'success': bool, 'steps': int, 'return': float,
             'epsilon': float, 'alpha': float, 'path_length': Optional[int],
             'optimal_length': Optional[int], 'converged': bool, 'first_episode': int,
             'episodes': Optional[int]}
    fields = {}
    for key, kind in kinds.items():
        text = raw[key]
        try:
            if kind is bool:
                if text not in ('true', 'false'):
                    raise ValueError
                fields[key] = text == 'true'
            elif kind is Optional[int]:
                fields[key] = int(text) if text else None
            else:
                fields[key] = kind(text)
        except ValueError:
            raise ValueError(f'episode message from {status.name!r}: {key} {text!r} is not '
                             f'{_KIND_WORDS[kind]}') from None
    return fields


_KIND_WORDS = {str: 'text', int: 'a whole number', bool: "'true' or 'false'",
               float: 'a number', Optional[int]: 'a whole number or empty'}
