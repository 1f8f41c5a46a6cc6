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
The core's rooms: one-way arrows between them, no import cycle, modules of a readable size.

Read from the sources (``ast``, the imports a module runs when it is imported, not those inside
functions), so nothing is imported. The core's own folder (the hall) keeps what every room
reads: the nodes' settings (``config``), the message checks, the parameters-file reader and
the one way files are opened and written (``files``).
"""

import ast
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORE = os.path.join(ROOT, 'aeq_ros', 'core')
ROOMS = ('maps', 'learning', 'serving', 'storage')
HALL = {'__init__', 'config', 'files', 'params_file', 'validation'}
# The arrows allowed between rooms, importer -> imported: maps <- learning <- serving,
# learning <- storage <- serving. Anything else, or any cycle, is a room in the wrong place.
ARROWS = {('learning', 'maps'), ('serving', 'maps'), ('serving', 'learning'),
          ('serving', 'storage'), ('storage', 'learning'), ('storage', 'maps')}
# config (in the hall, read by every room) names the registry's algorithms and the schedules:
# the one way the hall reaches into a room, to modules that import nothing of the core
# (and ``__init__`` sets numba's cache folder, with ``learning.compiled_cache``, first)
HALL_MAY_IMPORT = {'learning.algorithms', 'learning.compiled_cache', 'learning.learned_state',
                   'learning.schedules'}
MAX_LINES = 400
# Modules over MAX_LINES, at their length when found, to be split, never to grow (none now:
# the last were split by issue 25).
KNOWN_LONG = {}
ROS = ('rclpy', 'rosidl', 'nav_msgs', 'geometry_msgs', 'std_msgs', 'nav2_msgs', 'bond',
       'sensor_msgs', 'tf2', 'builtin_interfaces', 'lifecycle_msgs')


def core_modules():
    """Return {name relative to the core ('maps.grid', 'config'): path} of every module."""
    found = {}
    for folder, dirs, files in os.walk(CORE):
        dirs[:] = [name for name in dirs if not name.startswith(('_', '.'))]
        for name in files:
            if name.endswith('.py'):
                relative = os.path.relpath(os.path.join(folder, name[:-3]), CORE)
                found[relative.replace(os.sep, '.')] = os.path.join(folder, name)
    return found


def import_time_imports(path):
    """Return the dotted modules a source imports when run (not in functions or TYPE_CHECKING)."""
    tree = ast.parse(open(path, encoding='utf-8').read(), path)
    pending, found = list(tree.body), []
    while pending:
        node = pending.pop()
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            continue
        if isinstance(node, ast.If) and 'TYPE_CHECKING' in ast.dump(node.test):
            pending += node.orelse
            continue
        if isinstance(node, ast.Import):
            found += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found += [node.module + '.' + alias.name for alias in node.names]
        else:
            pending += list(ast.iter_child_nodes(node))
    return found


def core_graph():
    """Return {module: set of core modules it imports at import time}, names as core_modules."""
    modules = core_modules()
    graph = {}
    for name, path in modules.items():
        edges = set()
        for dotted in import_time_imports(path):
            if not dotted.startswith('aeq_ros.core.'):
                continue
            target = dotted[len('aeq_ros.core.'):]
            while target and target not in modules and target + '.__init__' not in modules:
                target = target.rpartition('.')[0]  # a name from a module, not a module
            if target and target != name:
                edges.add(target)
        graph[name] = edges
    return graph


def room_of(module):
    head = module.split('.')[0]
    return head if head in ROOMS else None


def room_arrows(graph):
    """Return {(importer room, imported room): [module -> module, ...]} across rooms."""
    arrows = {}
    for module, targets in graph.items():
        for target in targets:
            pair = (room_of(module), room_of(target))
            if None not in pair and pair[0] != pair[1]:
                arrows.setdefault(pair, []).append('%s -> %s' % (module, target))
    return arrows


def find_cycle(graph):
    """Return a cycle of ``graph`` as a list of nodes, or [] if there is none."""
    state, stack = {}, []

    def visit(node):
        state[node] = 'open'
        stack.append(node)
        for target in sorted(graph.get(node, ())):
            if state.get(target) == 'open':
                return stack[stack.index(target):] + [target]
            if target not in state:
                cycle = visit(target)
                if cycle:
                    return cycle
        state[node] = 'done'
        stack.pop()
        return []

    for node in sorted(graph):
        if node not in state:
            cycle = visit(node)
            if cycle:
                return cycle
    return []


@pytest.mark.linter
def test_the_hall_holds_only_what_every_room_reads():
    loose = sorted(name for name in core_modules() if '.' not in name and name not in HALL)
    assert not loose, 'modules at aeq_ros/core/ that need a room: %s' % loose


@pytest.mark.linter
def test_each_room_says_what_it_is_for():
    for room in ROOMS:
        path = os.path.join(CORE, room, '__init__.py')
        assert os.path.exists(path), path
        tree = ast.parse(open(path, encoding='utf-8').read())
        assert ast.get_docstring(tree), '%s has no docstring' % path
        assert not import_time_imports(path), '%s imports: a room is entered lightly' % path


@pytest.mark.linter
def test_arrows_between_rooms_go_one_way():
    arrows = room_arrows(core_graph())
    wrong = {pair: edges for pair, edges in arrows.items() if pair not in ARROWS}
    assert not wrong, "arrows against the rooms' order: %s" % wrong
    rooms = {}
    for importer, imported in arrows:
        rooms.setdefault(importer, set()).add(imported)
    assert not find_cycle(rooms), find_cycle(rooms)


@pytest.mark.linter
def test_no_import_cycle_between_modules():
    cycle = find_cycle(core_graph())
    assert not cycle, 'import cycle: %s' % ' -> '.join(cycle)


@pytest.mark.linter
def test_the_hall_reaches_only_into_modules_that_import_nothing_else_of_the_core():
    graph = core_graph()
    for module in HALL:
        reached = {target for target in graph.get(module, ()) if room_of(target)}
        assert reached <= HALL_MAY_IMPORT, '%s imports %s' % (module, reached - HALL_MAY_IMPORT)
    for module in HALL_MAY_IMPORT:
        beyond = graph.get(module, set()) - HALL_MAY_IMPORT
        assert not beyond, '%s imports %s' % (module, beyond)


@pytest.mark.linter
def test_the_core_imports_no_ros_and_nothing_of_the_package_outside_it():
    for name, path in core_modules().items():
        for dotted in import_time_imports(path):
            assert dotted.split('.')[0] not in ROS, '%s imports %s' % (name, dotted)
            assert not dotted.startswith('aeq_ros.') or dotted.startswith('aeq_ros.core.'), \
                '%s imports %s' % (name, dotted)


@pytest.mark.linter
def test_modules_stay_within_400_lines():
    lengths = {}
    for name, path in core_modules().items():
        with open(path, encoding='utf-8') as source:
            lengths[name] = sum(1 for _ in source)
    long = {name: count for name, count in lengths.items()
            if count > max(MAX_LINES, KNOWN_LONG.get(name, 0))}
    assert not long, 'over %d lines (or longer than when known): %s' % (MAX_LINES, long)


def test_the_graph_reader_sees_cycles_and_arrows():
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': {'a'}}) == ['a', 'b', 'c', 'a']
    assert find_cycle({'a': {'b'}, 'b': {'c'}, 'c': set()}) == []
    assert room_arrows({'serving.x': {'maps.y', 'serving.z', 'config'}}) == {
        ('serving', 'maps'): ['serving.x -> maps.y']}
