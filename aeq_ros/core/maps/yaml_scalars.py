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
YAML scalars read as yaml-cpp reads them (map_server's YAML reader), from what PyYAML gives.

PyYAML resolves scalars by YAML 1.1: '1e-3' and '5E2' stay strings (a float wants a dot), and
'"0"' is a string where map_server's ``as<int>()`` reads 0. These read such values as
``as<double>()``, ``as<int>()`` and ``as<bool>()`` do, or return None where those would fail.
"""

import math
import re
from typing import Any, Optional

INT_MAX = 2 ** 31 - 1
# A number as yaml-cpp's as<double>() reads it from a scalar that PyYAML leaves a string.
_NUMBER_TEXT = re.compile(r'[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?')
_NUMBER_SPECIAL = {'.inf': math.inf, '+.inf': math.inf, '-.inf': -math.inf, '.nan': math.nan}
_INT_TEXT = re.compile(r'[-+]?\d+')
# The spellings yaml-cpp's as<bool>() accepts (each in lower case, Capitalised or UPPER case).
_BOOL_WORDS = {'y': True, 'yes': True, 'true': True, 'on': True,
               'n': False, 'no': False, 'false': False, 'off': False}


def as_double(value: Any) -> Optional[float]:
    """Return ``value`` as yaml-cpp's ``as<double>()`` would read it, or None if it would fail."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        try:
            return float(value)
        except OverflowError:
            return None
    if isinstance(value, str):
        text = value.strip()
        if text.lower() in _NUMBER_SPECIAL:
            return _NUMBER_SPECIAL[text.lower()]
        if _NUMBER_TEXT.fullmatch(text):
            number = float(text)
            return None if math.isinf(number) else number
    return None


def as_int(value: Any) -> Optional[int]:
    """Return ``value`` as yaml-cpp's ``as<int>()`` would read it (32 bits), or None."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int):
        return value if abs(value) <= INT_MAX else None
    if isinstance(value, str):
        text = value.strip()
        if _INT_TEXT.fullmatch(text) and abs(int(text)) <= INT_MAX:
            return int(text)
    return None


def as_bool_word(text: str) -> Optional[bool]:
    """Return the boolean a word means to yaml-cpp's ``as<bool>()`` ('On', 'no'...), or None."""
    word = text.strip()
    if word.lower() in _BOOL_WORDS and word in (word.lower(), word.capitalize(), word.upper()):
        return _BOOL_WORDS[word.lower()]
    return None
