"""results/stats.py against reference values (CI: pytest results/tests)."""

import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import stats  # noqa: E402 (results/stats.py)


def test_fisher_on_the_lady_tasting_tea():
    # Fisher (1935), The Design of Experiments, §2: the table [[3, 1], [1, 3]], p = 34/70.
    assert math.isclose(stats.compare_events([1, 1, 1, 0], [1, 0, 0, 0], False), 34 / 70)


def test_fisher_on_the_issues_contact_counts():
    # Issue 28: 0 of 50 runs with a contact against 6 of 50, and 0 against 2.
    assert math.isclose(stats.compare_events([0] * 50, [1] * 6 + [0] * 44, False), 0.0267, abs_tol=1e-4)
    assert math.isclose(stats.compare_events([0] * 50, [1] * 2 + [0] * 48, False), 0.4949, abs_tol=1e-4)


def test_exact_mcnemar_counts_only_the_discordant_pairs():
    # 6 pairs where only b had the event, none the other way: 2 · 0.5⁶.
    a = [0] * 10
    b = [1] * 6 + [0] * 4
    assert math.isclose(stats.compare_events(a, b, True), 2 * 0.5**6)
    assert stats.compare_events([1, 0], [1, 0], True) == 1.0


def test_mann_whitney_exact_on_separated_samples():
    # Every x below every y, n = m = 3: the one most extreme of C(6,3) = 20 orders each way.
    d, _, p = stats.compare([1, 2, 3], [4, 5, 6], False)
    assert d == -3 and math.isclose(p, 0.1)


def test_wilcoxon_exact_when_every_pair_moves_one_way():
    # Six positive differences: 2 / 2⁶.
    x = [2.0, 3.1, 4.2, 5.3, 6.4, 7.5]
    y = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    d, (lo, hi), p = stats.compare(x, y, True)
    assert math.isclose(p, 2 / 64)
    assert lo <= d <= hi and lo > 0


def test_identical_samples_do_not_differ():
    assert stats.compare([0, 0, 0], [0, 0, 0], True) == (0.0, (0.0, 0.0), 1.0)
    assert stats.compare([0, 0, 0], [0, 0, 0], False)[2] == 1.0


def test_holm_on_a_textbook_family():
    # Holm (1979): sorted 0.01·3, 0.03·2, then 0.04·1 held up to the running maximum.
    assert [round(p, 10) for p in stats.holm([0.01, 0.04, 0.03])] == [0.03, 0.06, 0.06]
    assert stats.holm([0.5, math.nan])[0] == 0.5


def test_summary_quartiles_and_nan():
    assert stats.summary([7, 1, 2, 3, 4, 5, 6, math.nan]) == (4.0, 2.5, 5.5)
    assert all(math.isnan(v) for v in stats.summary([math.nan]))


def test_bootstrap_interval_holds_the_median_and_repeats():
    x = [0.1, 0.4, 0.2, 0.9, 0.3, 0.5, 0.7, 0.6, 0.8, 1.0]
    lo, hi = stats.median_ci(x)
    assert lo < 0.55 < hi
    assert stats.median_ci(x) == (lo, hi)
    assert stats.median_ci([2.0, 2.0, 2.0]) == (2.0, 2.0)


def test_runs_needed_for_two_rates():
    # 5 % against 10 %, α = 0.05, power 0.8: about 435 per group (Fleiss 1981, Table A.4
    # gives 474 with the continuity correction, which this leaves out).
    assert 430 <= stats.runs_needed(0.05, 0.10) <= 440


def test_runs_needed_grows_at_a_stricter_level():
    assert stats.runs_needed(0.05, 0.10, alpha=0.05 / 20) > stats.runs_needed(0.05, 0.10)
