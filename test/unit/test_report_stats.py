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

"""The statistics helpers, against tables and hand counts."""

import math

from aeq_ros.report.stats import (bootstrap_ci, format_p, mann_whitney, mean_ci, t_quantile,
                                  wilson_ci)
import pytest


def test_mean_ci_matches_the_t_table():
    # 1..5: mean 3, s = sqrt(2.5); t(0.975, 4 df) = 2.776 from a t table;
    # half-width 2.776 * sqrt(2.5) / sqrt(5) = 2.776 / sqrt(2) = 1.963.
    interval = mean_ci([1, 2, 3, 4, 5])
    assert interval.mean == 3.0 and interval.n == 5
    assert interval.low == pytest.approx(3 - 1.9632, abs=1e-3)
    assert interval.high == pytest.approx(3 + 1.9632, abs=1e-3)
    assert t_quantile(0.975, 4) == pytest.approx(2.776, abs=1e-3)
    assert t_quantile(0.975, 29) == pytest.approx(2.045, abs=1e-3)
    assert interval.text('{:.2f}') == '3.00 [1.04, 4.96]'


def test_mean_ci_small_samples():
    assert mean_ci([]).mean is None and mean_ci([]).text() == '-'
    single = mean_ci([7.0])
    assert (single.mean, single.low, single.high) == (7.0, None, None)
    constant = mean_ci([2.0, 2.0, 2.0])
    assert constant.low == constant.high == 2.0


def test_mann_whitney_exact_p_values_by_counting():
    # Completely separated samples: U = 0, and of the C(6, 3) = 20 equally likely rank sets only
    # the two extremes are as far out, so the two-sided p is 2 / 20.
    test = mann_whitney([1, 2, 3], [4, 5, 6])
    assert (test.u, test.p) == (0.0, pytest.approx(0.1))
    test = mann_whitney([1, 2, 3, 4], [5, 6, 7, 8])
    assert test.p == pytest.approx(2 / 70)
    # U counts the pairs where x is larger: here 9 of 9, and U(x, y) + U(y, x) = n1 n2.
    assert mann_whitney([4, 5, 6], [1, 2, 3]).u == 9.0
    assert mann_whitney([4, 5, 6], [1, 2, 3]).effect == 1.0


def test_mann_whitney_normal_approximation_with_ties():
    # The textbook large-sample formula with the tie correction and continuity correction,
    # written out here independently of scipy.
    x = [3, 4, 2, 6, 2, 5, 8, 9, 4, 7, 7, 1]
    y = [9, 7, 5, 10, 6, 8, 12, 11, 8, 9, 13, 7]
    values = sorted(x + y)
    ranks = {}
    for value in set(values):
        first = values.index(value) + 1
        last = len(values) - values[::-1].index(value)
        ranks[value] = (first + last) / 2
    n1, n2 = len(x), len(y)
    u = sum(ranks[value] for value in x) - n1 * (n1 + 1) / 2
    counts = [values.count(value) for value in set(values)]
    n = n1 + n2
    variance = n1 * n2 / 12 * ((n + 1) - sum(t ** 3 - t for t in counts) / (n * (n - 1)))
    z = (abs(u - n1 * n2 / 2) - 0.5) / math.sqrt(variance)
    p = math.erfc(z / math.sqrt(2))
    test = mann_whitney(x, y)
    assert test.u == u
    assert test.p == pytest.approx(p, rel=1e-9)
    assert 0.001 < test.p < 0.01


def test_mann_whitney_all_tied_and_empty():
    assert mann_whitney([5, 5], [5, 5, 5]).p == 1.0
    with pytest.raises(ValueError):
        mann_whitney([], [1])


def test_wilson_and_bootstrap():
    # Wilson at 0 of 10: [0, z^2 / (n + z^2)] = [0, 3.8415 / 13.8415].
    interval = wilson_ci(0, 10)
    assert interval.low == 0.0 and interval.high == pytest.approx(0.2775, abs=1e-4)
    assert wilson_ci(10, 10).high == 1.0 and wilson_ci(10, 10).low == pytest.approx(0.7225,
                                                                                    abs=1e-4)
    boot = bootstrap_ci(range(20), seed=1)
    assert boot.mean == 9.5 and boot.low < 9.5 < boot.high
    assert bootstrap_ci(range(20), seed=1) == boot
    assert format_p(1e-12) == '< 1e-10' and format_p(0.0314) == '0.031'
