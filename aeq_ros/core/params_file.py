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
ROS 2 parameters files (``--params-file``), read as the nodes read them, without ROS.

The layout is rcl's: a mapping of node keys to ``ros__parameters``. A key names a node
(``learner``), a node in a namespace (``/r1/learner``) or a wildcard (``/**``, ``*``,
``/**/learner``); every key that matches a node gives it its parameters, later keys winning.
The one reader of that layout: bringup, the experiment command and the real-maps presets use it.
"""

from typing import Any, Dict, Optional

from aeq_ros.core.files import cannot_read_as, NO_FILE, read_named_file, UnreadableFile
import yaml

PARAMETERS_KEY = 'ros__parameters'
WILDCARDS = ('*', '**')


class ParamsFileError(ValueError):
    """A parameters file that cannot be read, or whose layout is not rcl's; names the file."""


def read_params_file(path: str) -> Dict[str, Any]:
    """Return a parameters file's node keys and what each holds; raise ParamsFileError."""
    # What YAML quotes of a file, and whether it is there, stay out of the refusal.
    try:
        text = read_named_file(path, 'a parameters file').decode('utf-8')
    except (UnreadableFile, UnicodeDecodeError):
        raise ParamsFileError(cannot_read_as(path, 'a parameters file', f'{NO_FILE} (UTF-8 '
                                             'text)')) from None
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError:
        raise ParamsFileError(cannot_read_as(path, 'a parameters file',
                                             'it is not valid YAML')) from None
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise ParamsFileError(f'{path} is not a parameters file: its top level is not a mapping '
                              'of node names')
    return {str(key): value for key, value in document.items()}


def key_matches(key: str, node: str) -> bool:
    """Whether a file's node key gives ``node`` (a name without namespace) its parameters."""
    return key.split('/')[-1] in (node,) + WILDCARDS


def node_parameters(document: Dict[str, Any], node: str) -> Dict[str, Any]:
    """Return the parameters a read parameters file gives ``node``: every matching key's."""
    found: Dict[str, Any] = {}
    for key, value in document.items():
        if key_matches(key, node) and isinstance(value, dict):
            given = value.get(PARAMETERS_KEY) or {}
            found.update(given if isinstance(given, dict) else {})
    return found


def node_parameters_of(path: Optional[str], node: str) -> Dict[str, Any]:
    """
    Return the parameters the file ``path`` gives ``node`` ({} without a file).

    Raises ParamsFileError when the file cannot be read or gives ``node`` nothing at all.
    """
    if not path:
        return {}
    document = read_params_file(path)
    if not any(key_matches(key, node) for key in document):
        raise ParamsFileError(f'{path} gives the node {node!r} no parameters (no key '
                              f"'{node}: {PARAMETERS_KEY}:' or '/**: {PARAMETERS_KEY}:')")
    return node_parameters(document, node)


def under_namespace(document: Dict[str, Any], namespace: str) -> Dict[str, Any]:
    """
    Return the file's keys made absolute under ``namespace`` ('/r1'), as a node there reads them.

    A key ``learner`` matches only the node /learner; in /r1 it has to say /r1/learner. Keys
    that are absolute already or hold wildcards are kept as they are.
    """
    return {key if key.startswith('/') or '*' in key else f'{namespace}/{key}': value
            for key, value in document.items()}
