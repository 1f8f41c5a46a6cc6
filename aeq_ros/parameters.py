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

"""ROS parameters from the core's settings dataclasses: descriptors, ranges and validation."""

from dataclasses import replace
from typing import Any, Dict, List, Optional, Tuple, Type, TypeVar

from aeq_ros.core.config import check_value, settings
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

Settings = TypeVar('Settings')
_TYPES = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
          float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING,
          list: ParameterType.PARAMETER_DOUBLE_ARRAY}


class SettingsError(ValueError):
    """Parameters a node cannot start with; the message names each problem."""


def parameter_overrides(node: Node) -> Dict[str, Parameter]:
    """
    Return the parameters the node was given (command line and parameter files), by name.

    rclpy 7.1 (Jazzy) has no public getter for them; Node keeps them in _parameter_overrides.
    """
    return dict(getattr(node, '_parameter_overrides', {}))


def undeclared_parameters(node: Node) -> List[str]:
    """List the parameters given to the node that it does not declare (a mistyped name)."""
    return sorted(name for name in parameter_overrides(node) if not node.has_parameter(name))


def _start_up_problem(name: str, default: Any, meta: Dict[str, Any],
                      given: Optional[Parameter]) -> Optional[str]:
    """Say, in this package's words, why a value given at start-up cannot be used."""
    value = None if given is None else given.value
    if value is None:  # not given, or given without a type (an empty list in YAML)
        return None
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        return f'{name} must be written as a floating-point number ({value}.0, not {value})'
    if isinstance(default, list) and isinstance(value, (list, tuple)) and \
            any(isinstance(item, int) for item in value):
        return f'{name} must be a list of floating-point numbers ([1.0, 2.0], not [1, 2])'
    return check_value(name, value, meta, type(default))


def _rclpy_words(name: str, error: Exception) -> str:
    """Return rclpy's reason without the parameter name it appends (': gamma')."""
    text = str(error)
    return text[:-len(name) - 2] if text.endswith(f': {name}') else text


def descriptor(name: str, default: Any, meta: Dict[str, Any]) -> ParameterDescriptor:
    """Build a ParameterDescriptor with the setting's description, type and range."""
    kind = type(default)
    result = ParameterDescriptor(name=name, type=_TYPES[kind], description=meta['description'])
    bounds = []
    if meta.get('open_low'):
        bounds.append('exclusive lower bound')
    if meta.get('open_high'):
        bounds.append('exclusive upper bound')
    if meta.get('choices'):
        bounds.append('one of ' + ', '.join(repr(choice) for choice in meta['choices']))
    if meta.get('read_only'):  # rclpy then refuses every change at run time
        result.read_only = True
        bounds.append('set at start-up only')
    result.additional_constraints = '; '.join(bounds)
    if meta.get('low') is not None and kind is float:
        result.floating_point_range = [FloatingPointRange(
            from_value=float(meta['low']), to_value=float(meta['high']), step=0.0)]
    elif meta.get('low') is not None and kind is int:
        result.integer_range = [IntegerRange(
            from_value=int(meta['low']), to_value=int(meta['high']), step=1)]
    return result


def declare_settings(node: Node, settings_class: Type[Settings]) -> Settings:
    """
    Declare one parameter per field and return the values they start with.

    Raises SettingsError, naming every problem, when a start-up value is out of range or the
    values break a rule across settings (the dataclass's own ``problems()``).
    """
    values, problems, given = {}, [], parameter_overrides(node)
    for name, default, meta in settings(settings_class):
        problem = _start_up_problem(name, default, meta, given.get(name))
        if problem:  # said once, in the words of the range check, not rclpy's
            problems.append(problem)
            continue
        try:
            if isinstance(default, list) and not default:
                # An empty list has no type of its own in ROS: declare the type, unset.
                node.declare_parameter(name, Parameter.Type.DOUBLE_ARRAY,
                                       descriptor(name, default, meta))
                try:
                    values[name] = list(node.get_parameter(name).value)
                except ParameterUninitializedException:
                    # Set it to an empty list of its type, so that it reads back as one.
                    node.set_parameters([Parameter(name, Parameter.Type.DOUBLE_ARRAY, [])])
                    values[name] = []
            else:
                values[name] = node.declare_parameter(
                    name, default, descriptor(name, default, meta)).value
        except Exception as error:  # rclpy raises several types for a bad start-up value
            problems.append(f'{name}: {_rclpy_words(name, error)}')
            continue
        if isinstance(default, list):
            values[name] = [float(item) for item in values[name]]
        problem = check_value(name, values[name], meta, type(default))
        if problem:
            problems.append(problem)
    if problems:
        raise SettingsError('; '.join(problems))
    result = settings_class(**values)
    extra = getattr(result, 'problems', lambda: [])()
    if extra:
        raise SettingsError('; '.join(extra))
    return result


def current_settings(node: Node, settings_class: Type[Settings]) -> Settings:
    """
    Return the settings of a node's parameters as they are now (declared by declare_settings).

    Raises SettingsError when they break a rule across settings (``problems()``).
    """
    result = settings_class(**{name: node.get_parameter(name).value
                               for name, _, _ in settings(settings_class)})
    extra = getattr(result, 'problems', lambda: [])()
    if extra:
        raise SettingsError('; '.join(extra))
    return result


def apply_changes(current: Settings, parameters: List[Parameter]) -> Tuple[Settings, List[str]]:
    """Apply ``parameters``; return the new settings and why they are refused (or [])."""
    known = {name: (default, meta) for name, default, meta in settings(type(current))}
    changes, problems = {}, []
    for parameter in parameters:
        if parameter.name not in known:
            continue
        default, meta = known[parameter.name]
        value = parameter.value
        if meta.get('read_only') and value != getattr(current, parameter.name):
            problems.append(f'{parameter.name} is set at start-up only, not at run time')
        if isinstance(default, list) and value is not None:
            value = [float(item) for item in value]
        problem = check_value(parameter.name, value, meta, type(default))
        if problem:
            problems.append(problem)
        changes[parameter.name] = value
    candidate = replace(current, **changes)
    if not problems:
        problems = getattr(candidate, 'problems', lambda: [])()
    return candidate, problems


def refusal(problems: List[str]) -> SetParametersResult:
    """Answer a set-parameters request: accepted without problems, else refused with them."""
    return SetParametersResult(successful=not problems, reason='; '.join(problems))


class SettingsNode:
    """
    A Node mixin whose parameters are settings dataclasses of the core, kept current.

    :meth:`declare_all_settings` declares each class's parameters and sets an attribute to its
    values. A change is checked against the ranges and rules of its class and the node's own
    :meth:`check_settings`, and refused with the reason or taken; :meth:`settings_changed` then
    applies what was taken.
    """

    def declare_all_settings(self, **classes: type) -> None:
        """Declare the parameters of each settings class; ``attribute=SettingsClass``."""
        for attribute, settings_class in classes.items():
            setattr(self, attribute, declare_settings(self, settings_class))
        self._settings_attributes = tuple(classes)
        self._taken_settings: Dict[str, Any] = {}
        self.add_on_set_parameters_callback(self._check_settings_change)
        self.add_post_set_parameters_callback(self._take_settings_change)

    def check_settings(self, candidates: Dict[str, Any]) -> List[str]:
        """Say why the settings ``candidates`` (by attribute) cannot be used; [] if they can."""
        return []

    def settings_changed(self, previous: Dict[str, Any]) -> None:
        """Apply settings just taken; ``previous`` holds the ones before, by attribute."""

    def _check_settings_change(self, parameters: List[Parameter]) -> SetParametersResult:
        candidates, problems = {}, []
        for attribute in self._settings_attributes:
            candidates[attribute], found = apply_changes(getattr(self, attribute), parameters)
            problems += found
        problems = problems or self.check_settings(candidates)
        self._taken_settings = {} if problems else candidates
        return refusal(problems)

    def _take_settings_change(self, parameters: List[Parameter]) -> None:
        previous = {attribute: getattr(self, attribute) for attribute in self._settings_attributes}
        for attribute, value in self._taken_settings.items():
            setattr(self, attribute, value)
        self._taken_settings = {}
        self.settings_changed(previous)
