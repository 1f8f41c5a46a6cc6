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
Statistics for the results report: means with confidence intervals, rank tests, quantiles.

Intervals are two-sided. :func:`mean_ci` uses Student's t with n - 1 degrees of freedom;
:func:`bootstrap_ci` the percentile bootstrap; :func:`wilson_ci` the Wilson score interval of a
proportion. :func:`mann_whitney` is scipy's two-sided Mann-Whitney U test (exact for small
samples without ties, else the normal approximation with tie and continuity corrections).
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy import stats as scipy_stats


@dataclass(frozen=True)
class Interval:
    """A mean (or proportion) and its confidence interval; ``low``/``high`` None when n < 2."""

    mean: Optional[float]
    low: Optional[float]
    high: Optional[float]
    n: int
    confidence: float = 0.95

    def text(self, pattern: str = '{:.1f}', scale: float = 1.0) -> str:
        """Write it as ``mean [low, high]``; '-' without values, the mean alone when n < 2."""
        if self.mean is None:
            return '-'
        text = pattern.format(self.mean * scale)
        if self.low is None or self.high is None:
            return text
        return f'{text} [{pattern.format(self.low * scale)}, {pattern.format(self.high * scale)}]'


@dataclass(frozen=True)
class RankTest:
    """The result of a two-sided Mann-Whitney U test of x against y."""

    u: float  # U of the first sample: pairs (x_i, y_j) with x_i > y_j, ties counting one half
    p: float
    n_x: int
    n_y: int

    @property
    def effect(self) -> float:
        """Return U / (n_x n_y): the probability that an x exceeds a y (ties count half)."""
        return self.u / (self.n_x * self.n_y)


def mean_ci(values: Sequence[float], confidence: float = 0.95) -> Interval:
    """Return the mean and its t-distribution confidence interval (mean only when n < 2)."""
    data = np.asarray(list(values), dtype=np.float64)
    n = int(data.size)
    if n == 0:
        return Interval(None, None, None, 0, confidence)
    mean = float(data.mean())
    if n < 2:
        return Interval(mean, None, None, n, confidence)
    half = t_quantile(0.5 + confidence / 2.0, n - 1) * float(data.std(ddof=1)) / math.sqrt(n)
    return Interval(mean, mean - half, mean + half, n, confidence)


def t_quantile(probability: float, degrees_of_freedom: int) -> float:
    """Return the quantile of Student's t distribution (2.776 for 0.975 and 4 degrees)."""
    return float(scipy_stats.t.ppf(probability, degrees_of_freedom))


def bootstrap_ci(values: Sequence[float], confidence: float = 0.95, resamples: int = 2000,
                 seed: int = 0, statistic=np.mean) -> Interval:
    """Return a statistic (the mean by default) and its percentile-bootstrap interval."""
    data = np.asarray(list(values), dtype=np.float64)
    n = int(data.size)
    if n == 0:
        return Interval(None, None, None, 0, confidence)
    centre = float(statistic(data))
    if n < 2:
        return Interval(centre, None, None, n, confidence)
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, n, size=(resamples, n))
    replicates = np.array([statistic(data[row]) for row in draws])
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(replicates, [tail, 1.0 - tail])
    return Interval(centre, float(low), float(high), n, confidence)


def wilson_ci(successes: int, trials: int, confidence: float = 0.95) -> Interval:
    """Return a proportion and its Wilson score interval (sound at 0 and at n of n)."""
    if trials <= 0:
        return Interval(None, None, None, 0, confidence)
    z = float(scipy_stats.norm.ppf(0.5 + confidence / 2.0))
    share = successes / trials
    denominator = 1.0 + z * z / trials
    centre = (share + z * z / (2 * trials)) / denominator
    half = z * math.sqrt(share * (1 - share) / trials + z * z / (4 * trials * trials)) / \
        denominator
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == trials else min(1.0, centre + half)
    return Interval(share, low, high, trials, confidence)


def mann_whitney(x: Sequence[float], y: Sequence[float]) -> RankTest:
    """Two-sided Mann-Whitney U test of x against y (scipy.stats.mannwhitneyu)."""
    x_values = np.asarray(list(x), dtype=np.float64)
    y_values = np.asarray(list(y), dtype=np.float64)
    if x_values.size == 0 or y_values.size == 0:
        raise ValueError('the Mann-Whitney test needs at least one value in each sample')
    if np.all(x_values == x_values[0]) and np.all(y_values == x_values[0]):
        # Every value tied: no evidence either way (scipy returns nan here).
        return RankTest(x_values.size * y_values.size / 2.0, 1.0, int(x_values.size),
                        int(y_values.size))
    result = scipy_stats.mannwhitneyu(x_values, y_values, alternative='two-sided')
    return RankTest(float(result.statistic), float(result.pvalue), int(x_values.size),
                    int(y_values.size))


def median(values: Sequence[float]) -> Optional[float]:
    """Return the median, or None for no values."""
    data = list(values)
    return float(np.median(data)) if data else None


def quartiles(values: Sequence[float]) -> Tuple[Optional[float], Optional[float]]:
    """Return the first and third quartile by numpy's linear interpolation, or Nones."""
    data = list(values)
    if not data:
        return None, None
    low, high = np.quantile(data, [0.25, 0.75])
    return float(low), float(high)


def format_p(p: float) -> str:
    """Write a p-value as a report does: three significant digits, '< 1e-10' below that."""
    if p < 1e-10:
        return '< 1e-10'
    if p < 0.001:
        return f'{p:.2e}'
    return f'{p:.3f}'
