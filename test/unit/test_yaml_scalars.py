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

"""Tests of the YAML scalars read as yaml-cpp reads them (aeq_ros.core.maps.yaml_scalars)."""

import math

from aeq_ros.core.maps.yaml_scalars import as_bool_word, as_double, as_int, INT_MAX
import pytest


@pytest.mark.parametrize('value,number', [
    (5, 5.0), (0.25, 0.25), ('5e-2', 0.05), (' 5E2 ', 500.0), ('.5', 0.5), ('-3.', -3.0),
    ('.inf', math.inf), ('-.inf', -math.inf), (True, None), ('fine', None), ('1e999', None),
    (None, None), ([1], None), (10 ** 400, None)])
def test_doubles(value, number):
    assert as_double(value) == number
    assert math.isnan(as_double('.nan'))


@pytest.mark.parametrize('value,number', [
    (0, 0), ('0', 0), (' -7 ', -7), (INT_MAX, INT_MAX), (INT_MAX + 1, None),
    (str(-INT_MAX - 5), None), (True, None), (1.0, None), ('1.0', None), ('one', None)])
def test_ints(value, number):
    assert as_int(value) == number


@pytest.mark.parametrize('text,meaning', [
    ('y', True), ('Yes', True), ('TRUE', True), ('on', True), ('n', False), ('No', False),
    ('FALSE', False), ('off', False), ('tRue', None), ('1', None), ('maybe', None)])
def test_bool_words(text, meaning):
    assert as_bool_word(text) is meaning
