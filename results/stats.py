"""The statistics behind every comparison in results/ (issue 28): one place, SciPy's tests.

- `summary(x)`: median and interquartile range (the metrics are skewed).
- `median_ci(x)`, `difference(x, y, paired)`: percentile-bootstrap 95 % intervals of a median
  and of a difference of medians (scipy.stats.bootstrap; 9,999 resamples; a fixed seed, so a
  table is the same each time it is written).
- `compare(x, y, paired)`: the difference of medians x − y, its interval and the p value of
  the paired Wilcoxon signed-rank test (runs that share seeds) or of the Mann–Whitney U test.
- `compare_events(a, b, paired)`: runs with an event in each of two settings: Fisher's exact
  test, or for runs that share seeds the exact McNemar test (a binomial test on the pairs
  where only one of the two had the event).
- `holm(ps)`: Holm's step-down correction of a family of p values (one table).

Two-sided tests at ALPHA throughout. Needs numpy and scipy (results/requirements.txt pins the
versions the committed tables were made with; another version may move a bootstrap interval
in its last digit).
"""

import math

import numpy as np
from scipy import stats

ALPHA = 0.05
RESAMPLES = 9999
SEED = 28


def finite(x):
    return np.array([v for v in x if not math.isnan(v)], dtype=float)


def mean(x):
    """The mean of the finite values (NaN if none)."""
    x = finite(x)
    return float(np.mean(x)) if len(x) else math.nan


def summary(x):
    """(median, lower quartile, upper quartile) of the finite values (NaN if none)."""
    x = finite(x)
    if len(x) == 0:
        return (math.nan, math.nan, math.nan)
    q1, med, q3 = np.percentile(x, [25, 50, 75])
    return (float(med), float(q1), float(q3))


def _interval(samples, statistic, paired):
    if all(len(s) < 2 for s in samples):
        value = statistic(*samples)
        return (value, value)
    # Every sample constant: the statistic cannot vary (SciPy would warn and give NaN).
    if all(np.ptp(s) == 0 for s in samples):
        value = statistic(*samples)
        return (value, value)
    res = stats.bootstrap(
        samples,
        statistic,
        paired=paired,
        vectorized=True,
        n_resamples=RESAMPLES,
        confidence_level=1 - ALPHA,
        method="percentile",
        rng=np.random.default_rng(SEED),
    )
    return (float(res.confidence_interval.low), float(res.confidence_interval.high))


def median_ci(x):
    """The bootstrap 95 % interval of the median of the finite values of x."""
    x = finite(x)
    if len(x) == 0:
        return (math.nan, math.nan)
    return _interval((x,), lambda a, axis=-1: np.median(a, axis=axis), paired=False)


def _pairs(x, y):
    """Pairs (x_i, y_i) with both values finite."""
    keep = [(a, b) for a, b in zip(x, y) if not (math.isnan(a) or math.isnan(b))]
    return np.array([a for a, _ in keep]), np.array([b for _, b in keep])


def difference(x, y, paired):
    """median(x) − median(y) and its bootstrap 95 % interval; paired: x[i] and y[i] share a
    seed, resampled together (NaN pairs left out)."""
    if paired:
        x, y = _pairs(x, y)
    else:
        x, y = finite(x), finite(y)
    if len(x) == 0 or len(y) == 0:
        return (math.nan, (math.nan, math.nan))
    d = float(np.median(x) - np.median(y))
    lo, hi = _interval((x, y), lambda a, b, axis=-1: np.median(a, axis=axis) - np.median(b, axis=axis), paired)
    return (d, (lo, hi))


def compare(x, y, paired):
    """(difference of medians, its interval, p): Wilcoxon signed-rank when paired, else
    Mann–Whitney U. p = 1 when the two samples cannot differ (every difference zero)."""
    d, ci = difference(x, y, paired)
    if math.isnan(d):
        return (d, ci, math.nan)
    if paired:
        a, b = _pairs(x, y)
        if np.all(a == b):
            return (d, ci, 1.0)
        p = stats.wilcoxon(a, b, zero_method="wilcox", alternative="two-sided").pvalue
    else:
        a, b = finite(x), finite(y)
        if np.all(a == a[0]) and np.all(b == a[0]):
            return (d, ci, 1.0)
        p = stats.mannwhitneyu(a, b, alternative="two-sided").pvalue
    return (d, ci, float(p))


def compare_events(a, b, paired):
    """p that runs with an event (True) are as frequent in a as in b."""
    if paired:
        only_a = sum(1 for u, v in zip(a, b) if u and not v)
        only_b = sum(1 for u, v in zip(a, b) if v and not u)
        if only_a + only_b == 0:
            return 1.0
        return float(stats.binomtest(only_a, only_a + only_b, 0.5).pvalue)
    table = [[sum(a), len(a) - sum(a)], [sum(b), len(b) - sum(b)]]
    return float(stats.fisher_exact(table).pvalue)


def holm(ps):
    """Holm-adjusted p values, in the order given (NaN left as it is)."""
    order = sorted((p, i) for i, p in enumerate(ps) if not math.isnan(p))
    out = list(ps)
    m, running = len(order), 0.0
    for rank, (p, i) in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p))
        out[i] = running
    return out


def significant(p_adjusted):
    return not math.isnan(p_adjusted) and p_adjusted < ALPHA


def runs_needed(p1, p2, power=0.8, alpha=ALPHA):
    """Runs per setting for a two-sided test at `alpha` to tell event rates p1 and p2 apart
    with the given power (the normal approximation to two proportions; Fleiss 1981)."""
    if p1 == p2:
        return math.inf
    za, zb = stats.norm.ppf(1 - alpha / 2), stats.norm.ppf(power)
    pbar = (p1 + p2) / 2
    n = (za * math.sqrt(2 * pbar * (1 - pbar)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))) ** 2
    return math.ceil(n / (p1 - p2) ** 2)
