"""results/prose_check.py on a synthetic page (CI: pytest results/tests)."""

import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import prose_check  # noqa: E402 (results/prose_check.py)

PAGE = """# A page

<!-- begin:t (written by a script) -->
| k | runs | slot error, m (median [IQR]) | settle time, s (median [IQR]) | runs with a contact |
|---|---|---|---|---|
| 0.0 | 30 | 0.232 [0.1 – 0.4] | 120 [110 – ≥ 300] (9 never) | 2 |
| 0.4 | 30 | 1.71 [1.5 – 1.9] | ≥ 300 [≥ 300 – ≥ 300] (30 never) | 17 |

- k = 0.4: more runs with a contact (17/30 against 2/30, Holm 0.003)
<!-- end:t -->

{prose}
"""


def problems(tmp_path, prose):
    page = tmp_path / "README.md"
    page.write_text(PAGE.format(prose=prose))
    return prose_check.check(str(page))


def test_numbers_the_tables_show_pass(tmp_path):
    # Rounded as written (0.23 ← 0.232), as a percentage (40 % ← 0.4), counts of runs
    # (17 of 30 ← 17/30, 9 of 30 ← "(9 never)" in a row of 30), references (Eq. 27, 2018).
    prose = ("At 40 % loss the slot error is 1.71 m against 0.23 m, 17 of 30 runs have a contact "
             "and 9 of 30 never settle (Eq. 27; Wu 2018).")
    assert problems(tmp_path, prose) == []


def test_a_stale_number_or_count_fails_until_declared(tmp_path):
    bad = problems(tmp_path, "The slot error is 1.83 m, and 14 of 30 runs have a contact.")
    assert len(bad) == 2, bad
    assert any("1.83 is in no table" in b for b in bad) and any("14 of 30 is not a count" in b for b in bad)
    declared = "The slot error is 1.83 m.\n\n<!-- not from the tables: 1.83 (an earlier list) -->"
    assert problems(tmp_path, declared) == []
