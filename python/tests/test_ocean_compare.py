"""results/ocean/compare.py's Mann–Whitney U test against values worked by hand."""

import importlib.util
import math
from pathlib import Path

spec = importlib.util.spec_from_file_location(
    "compare", Path(__file__).resolve().parents[2] / "results" / "ocean" / "compare.py"
)
compare = importlib.util.module_from_spec(spec)
spec.loader.exec_module(compare)


def test_separated_samples():
    # U = 0 for two samples of 5 that do not overlap: mean 12.5, variance 5·5·11/12, so
    # z = (12.5 − 0.5)/√(275/12) = 2.5067 and p = erfc(z/√2) = 0.01219.
    p = compare.mann_whitney_p([1, 2, 3, 4, 5], [6, 7, 8, 9, 10])
    assert math.isclose(p, math.erfc(12 / math.sqrt(275 / 12) / math.sqrt(2)), rel_tol=1e-12)
    assert abs(p - 0.01219) < 1e-5


def test_identical_and_constant_samples():
    assert compare.mann_whitney_p([1, 2, 3], [1, 2, 3]) == 1.0
    assert compare.mann_whitney_p([4, 4, 4], [4, 4, 4]) == 1.0


def test_ties_shrink_the_variance():
    # Ranks 1.5, 1.5, 3 against 4, 5.5, 5.5: U = 0; ties t = 2 twice: Σ(t³ − t) = 12,
    # variance 9/12·(7 − 12/30) = 4.95.
    p = compare.mann_whitney_p([1, 1, 2], [3, 4, 4])
    assert math.isclose(p, math.erfc((4.5 - 0.5) / math.sqrt(4.95) / math.sqrt(2)), rel_tol=1e-12)
