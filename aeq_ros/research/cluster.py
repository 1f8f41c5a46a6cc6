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
Where a sweep's tasks run: in this process, on a local Dask cluster, or on a running one.

Serial (``workers`` 0 or 1) calls :func:`tasks.run_task` here. Otherwise a Dask
``LocalCluster`` of ``workers`` processes (one thread each) bound to 127.0.0.1, or the cluster
at ``scheduler`` (``tcp://HOST:8786``). Dask retries the tasks of a worker that died; only this
process (the client) writes the results file, so every run lands there once. Results come in
as they finish, in any order: the records do not depend on it (seeds, not timings).
"""

import logging
import os
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence

from aeq_ros.research.tasks import run_task, Task

# Retries of a task that raised (a worker that died is retried by Dask whatever this is).
RETRIES = 2
# Runs go to Dask in batches: a Dask task costs the scheduler some 10 to 30 ms here, more than
# a small run. At least BATCHES_PER_WORKER batches a worker (the load stays shared), at most
# MAX_BATCH runs a batch (what a killed worker's batch reruns, and how often results come).
BATCHES_PER_WORKER = 8
MAX_BATCH = 32
LOCALHOST = '127.0.0.1'


def default_workers() -> int:
    """Return the local cluster's size by default: the cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else \
        (os.cpu_count() or 1)


def run_serial(tasks: Sequence[Task]) -> Iterator[Dict[str, Any]]:
    """Run the tasks one after another in this process, yielding each record."""
    for task in tasks:
        yield run_task(task)


def local_cluster(workers: int) -> Any:
    """Start a Dask LocalCluster of ``workers`` processes on 127.0.0.1, no dashboard."""
    from distributed import LocalCluster
    # The scheduler serves HTTP (health, metrics) even without a dashboard: on 127.0.0.1 too,
    # at a free port rather than 8787, which another cluster may hold.
    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                        host=LOCALHOST, dashboard_address=None, scheduler_port=0,
                        silence_logs=logging.ERROR,
                        scheduler_kwargs={'dashboard_address': f'{LOCALHOST}:0'})


def run_batch(tasks: Sequence[Task]) -> List[Dict[str, Any]]:
    """Run a batch of tasks on a worker, one after another; their records."""
    return [run_task(task) for task in tasks]


def batch_size(count: int, workers: int) -> int:
    """Return the runs a batch holds for ``count`` runs on ``workers`` workers."""
    return max(1, min(MAX_BATCH, count // max(1, workers * BATCHES_PER_WORKER)))


def run_dask(tasks: Sequence[Task], client: Any) -> Iterator[Dict[str, Any]]:
    """Run the tasks on a Dask client's cluster, yielding each record as its batch finishes."""
    from distributed import as_completed
    size = batch_size(len(tasks), len(client.scheduler_info().get('workers', {})))
    batches = [list(tasks[first:first + size]) for first in range(0, len(tasks), size)]
    futures = client.map(run_batch, batches,
                         key=[f'aeq-runs-{batch[0].key}+{len(batch)}' for batch in batches],
                         pure=False, retries=RETRIES)
    for future in as_completed(futures):
        records = future.result()
        future.release()
        yield from records


def run_tasks(tasks: Sequence[Task], workers: int, scheduler: Optional[str] = None,
              on_client: Optional[Callable[[Any], None]] = None) -> Iterator[Dict[str, Any]]:
    """
    Run the tasks where asked, yielding each record as it finishes.

    ``on_client`` is called with the Dask client once it is connected (the tests use it to
    find the workers).
    """
    if scheduler is None and workers <= 1:
        yield from run_serial(tasks)
        return
    from distributed import Client
    cluster = None if scheduler else local_cluster(workers)
    client = Client(scheduler or cluster)
    try:
        if on_client is not None:
            on_client(client)
        yield from run_dask(tasks, client)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
