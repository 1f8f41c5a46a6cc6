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

import os

from aeq_ros.core.learning import compiled_cache, kernel
from aeq_ros.core.learning.trainer import warm_up
import numba


def test_the_folder_follows_every_core_source(tmp_path):
    sources = tmp_path / 'core'
    sources.mkdir()
    (sources / 'kernel.py').write_text('x = 1\n')
    (sources / 'schedules.py').write_text('y = 2\n')
    environ = {'AEQ_ROS_CACHE_DIR': str(tmp_path / 'cache')}
    before = compiled_cache.cache_folder(environ, str(sources))
    assert before.startswith(str(tmp_path / 'cache' / 'numba'))
    assert os.path.isdir(before)
    assert compiled_cache.cache_folder(environ, str(sources)) == before
    (sources / 'schedules.py').write_text('y = 3\n')  # a module the kernel calls, not its own
    assert compiled_cache.cache_folder(environ, str(sources)) != before


def test_the_users_cache_by_default_never_the_source_tree(tmp_path):
    folder = compiled_cache.cache_folder({'XDG_CACHE_HOME': str(tmp_path)})
    assert folder == str(tmp_path / 'aeq_ros' / 'numba' / compiled_cache.sources_digest())


def test_the_kernel_is_cached_in_the_folder_of_these_sources():
    folder = compiled_cache.cache_folder()
    assert os.environ['NUMBA_CACHE_DIR'] == numba.config.CACHE_DIR == folder
    compiled = [each for each in vars(kernel).values() if hasattr(each, '_cache')]
    assert compiled and all(each._cache._cache_path.startswith(folder + os.sep)
                            for each in compiled)
    assert not folder.startswith(os.path.dirname(compiled_cache.CORE) + os.sep)


def test_a_cold_cache_is_announced_once_and_then_warm(tmp_path, monkeypatch):
    # The marker's folder only: numba keeps its own cache folder, read at its import.
    monkeypatch.setenv('NUMBA_CACHE_DIR', str(tmp_path))
    assert not compiled_cache.is_warm()
    said = []
    warm_up(said.append)
    assert said == [compiled_cache.COMPILING_NOTICE.format(folder=str(tmp_path))]
    assert 'compiling the learners, about a minute, once' in said[0]
    assert compiled_cache.is_warm()
    warm_up(said.append)
    assert len(said) == 1
