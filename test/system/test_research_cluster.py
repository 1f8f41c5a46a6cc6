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


"""Sweeps on a real Dask LocalCluster (worker processes on 127.0.0.1): same as serial, no loss."""

import json
import os
import signal

from aeq_ros.core.maps.generators import random_map
from aeq_ros.core.maps.movingai import write_map, write_scen
from aeq_ros.core.maps.search import least_cost_path
from aeq_ros.research.cluster import run_tasks
from aeq_ros.research.command import sweep
from aeq_ros.research.results import ResultsFile
from aeq_ros.research.tasks import make_tasks, TIMING_FIELDS
import psutil
import pytest

ALGORITHMS = ['go_explore', 'qlearning']


def without_timings(records):
    return sorted(json.dumps({name: value for name, value in record.items()
                              if name not in TIMING_FIELDS}, sort_keys=True)
                  for record in records)


@pytest.fixture
def benchmark(tmp_path):
    """Write a 40 x 40 random map of the project's as .map, with 8 scenarios in 2 buckets."""
    grid = random_map(40, 40, 0.2, 3)
    write_map(str(tmp_path / 'r.map'), grid.blocked)
    rows, cols = grid.blocked.shape
    pairs = []
    for index in range(8):
        start, goal = (index, 0), (rows - 1 - index, cols - 1)
        for cell in (start, goal):
            grid.blocked[cell] = False
        found = least_cost_path(type(grid)(grid.blocked, start, goal), 8)
        if found is not None:
            pairs.append((index // 4, start, goal, found[0]))
    write_map(str(tmp_path / 'r.map'), grid.blocked)
    write_scen(str(tmp_path / 'r.scen'), 'r.map', grid.blocked.shape, pairs)
    return str(tmp_path / 'r.scen')


def children():
    """Return this process's children but multiprocessing's resource tracker (it ends with us)."""
    return {child.pid for child in psutil.Process().children(recursive=True)
            if 'resource_tracker' not in ' '.join(child.cmdline())}


def test_a_local_cluster_gives_the_serial_records(benchmark):
    before = children()
    tasks = make_tasks([benchmark], ALGORITHMS, range(2), {'episodes': 100})
    serial = list(run_tasks(tasks, workers=0))
    listening = []

    def bound_addresses(client):
        for process in [psutil.Process()] + psutil.Process().children(recursive=True):
            listening.extend(connection.laddr.ip for connection in
                             process.net_connections(kind='inet')
                             if connection.status == psutil.CONN_LISTEN)

    local = list(run_tasks(tasks, workers=2, on_client=bound_addresses))
    assert listening and set(listening) == {'127.0.0.1'}  # the network rule: loopback only
    assert len(local) == len(tasks)
    assert without_timings(local) == without_timings(serial)
    assert children() <= before  # the cluster's processes are gone


def test_a_worker_killed_mid_sweep_loses_no_result(benchmark, tmp_path):
    before = children()
    results_path = str(tmp_path / 'runs.jsonl')
    tasks = make_tasks([benchmark], ALGORITHMS, range(3), {'episodes': 300})
    clients, killed = [], []

    def kill_a_busy_worker(record):
        if killed:
            return
        client = clients[0]
        pids = client.run(os.getpid)
        busy = [address for address, keys in client.processing().items() if keys]
        if busy:  # a worker with a task running: killed by a signal, its task retried
            killed.append((pids[busy[0]], client.processing()[busy[0]]))
            os.kill(pids[busy[0]], signal.SIGKILL)

    records = sweep(tasks, ResultsFile(results_path), workers=2, on_client=clients.append,
                    on_record=kill_a_busy_worker)
    assert killed, 'no worker was busy when the first result came'
    with open(results_path, encoding='utf-8') as stream:
        keys = [json.loads(line)['key'] for line in stream]
    assert sorted(keys) == sorted(task.key for task in tasks)  # each run once, none lost
    assert without_timings(records) == without_timings(run_tasks(tasks, workers=0))
    assert children() <= before
