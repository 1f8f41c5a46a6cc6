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
A sweep's results file (JSON lines, one object a run) and its summary per map and bucket.

Only the sweep's client writes it, one line a finished run, flushed as it comes, so a run is
there once or not at all; a line cut short by a kill is dropped when the file is opened again,
and the runs not in it are the ones a resumed sweep runs.
"""

import json
import os
import statistics
from typing import Any, Dict, IO, Iterable, List, Optional

from aeq_ros.core.files import open_regular


class ResultsFile:
    """The runs finished so far, by key, and the file the new ones are appended to."""

    def __init__(self, path: Optional[str]):
        self.path = path
        self.records: Dict[str, Dict[str, Any]] = {}
        self._out: Optional[IO[str]] = None
        if path and os.path.exists(path):
            self._read()
        if path:  # opened now, so that a file that cannot be written is said before any run
            self._out = os.fdopen(open_regular(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND),
                                  'a', encoding='utf-8')

    def _read(self) -> None:
        with open(self.path, 'rb') as stream:
            raw = stream.read()
        whole = raw[:raw.rfind(b'\n') + 1]  # a last line without its newline was cut short
        for line in whole.decode('utf-8', errors='replace').splitlines():
            try:
                record = json.loads(line)
            except ValueError:
                continue
            if isinstance(record, dict) and isinstance(record.get('key'), str):
                self.records.setdefault(record['key'], record)
        if len(whole) != len(raw):
            with open(self.path, 'r+b') as stream:
                stream.truncate(len(whole))

    def __contains__(self, key: str) -> bool:
        """Say whether the run of this key is in the file."""
        return key in self.records

    def add(self, record: Dict[str, Any]) -> None:
        """Keep a finished run and append it to the file at once (a run already kept: not)."""
        if record['key'] in self.records:
            return
        self.records[record['key']] = record
        if self._out is None:
            return
        self._out.write(json.dumps(record, sort_keys=True) + '\n')
        self._out.flush()

    def close(self) -> None:
        """Close the file."""
        if self._out is not None:
            self._out.close()
            self._out = None


def _median(values: List[float]) -> Optional[float]:
    return statistics.median(values) if values else None


def summarize(records: Iterable[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """
    Return one row per map, bucket and algorithm.

    Each row: runs, successes, optimal runs (by length, the benchmark's octile measure), the
    median suboptimality (path length / optimal length - 1, of the successful runs with a
    positive optimum) and the median setup + run time.
    """
    groups: Dict[tuple, List[Dict[str, Any]]] = {}
    for record in records:
        groups.setdefault((record['map'], record['bucket'], record['algorithm']),
                          []).append(record)
    rows = []
    for (map_name, bucket, algorithm), runs in sorted(groups.items()):
        reached = [run for run in runs if run['success']]
        rows.append({
            'map': map_name, 'bucket': bucket, 'algorithm': algorithm, 'runs': len(runs),
            'success': len(reached), 'optimal': sum(1 for run in runs if run['optimal']),
            # At least 0: the files' lengths are rounded (8 decimals in the benchmark's).
            'median_suboptimality': _median([max(0.0, run['path_length'] / run['optimal_length']
                                                 - 1.0)
                                             for run in reached if run['optimal_length'] > 0]),
            'median_time_s': _median([run['setup_s'] + run['run_time_s'] for run in runs]),
        })
    return rows


def format_summary(rows: List[Dict[str, Any]]) -> str:
    """Format the summary as a Markdown table."""
    lines = ['| map | bucket | algorithm | runs | reached the goal | optimal (octile length) | '
             'median suboptimality | median setup + run time |', '|' + '---|' * 8]
    for row in rows:
        suboptimality = row['median_suboptimality']
        lines.append(
            f"| {row['map']} | {row['bucket']} | {row['algorithm']} | {row['runs']} | "
            f"{row['success']} | {row['optimal']}/{row['runs']} | "
            f"{'-' if suboptimality is None else f'{suboptimality:.2%}'} | "
            f"{row['median_time_s'] * 1e3:.3f} ms |")
    return '\n'.join(lines)
