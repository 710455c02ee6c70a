"""Prose that cannot go stale (issue 53, point 4): every number written in a results/ page's
hand-written text must be one its generated tables show, or be declared as not from them.

A page's tables are its marked blocks (`<!-- begin:NAME` … `<!-- end:NAME -->`, written by
the scripts). Its prose is every other line but code, headings and figures. A number of the
prose matches a table's number when the table's, rounded to the prose's decimals, is the
same (`0.23 m` matches `0.232`), or as a percentage (`40 %` matches `0.4`). A count of runs,
"N of M" (or "A, B and C of M"), is held tighter: the tables must show N runs of M — as
"N/M", "(N never)" in a row of M runs, or a count in a row of M runs. A number that is
not from the tables — a design constant (`0.28 s` on the air), a count of the setup (`840
runs`), a value quoted from an earlier seed list — must be listed in the page, in a comment
the reader does not see:

    <!-- not from the tables: 0.28 (a frame's airtime), 840 (runs), 8.8 (the earlier list) -->

so a quoted number that a rerun changes fails here until the sentence is rewritten.

    python3 results/prose_check.py          # exit 1 naming each page, line and number

Run from the repository root; `bash results/experiments.sh --check` runs it.
"""

import glob
import re
import sys

COUNTS = re.compile(r"((?:\d+, )*\d+(?:,? and \d+)?) of (\d[\d,]*)(?![\d.])")
NUMBER = re.compile(r"(?<![\w.\-/=±⁻^_])(\d[\d,]*(?:\.\d+)?)(?![\w\-/_]|\.\d)")
DECLARED = re.compile(r"<!-- not from the tables:(.*?)-->", re.S)


def numbers(text):
    """(value, decimals) of every number in the text (thousands separators dropped)."""
    out = []
    for m in NUMBER.finditer(text):
        t = m.group(1).rstrip(",").replace(",", "")
        try:
            out.append((float(t), len(t.partition(".")[2])))
        except ValueError:
            pass
    return out


def split(text):
    """The page's table text, and its prose lines (number, text)."""
    tables, prose = [], []
    in_block = in_code = False
    for i, line in enumerate(text.splitlines(), 1):
        if line.startswith("<!-- begin:"):
            in_block = True
            continue
        if line.startswith("<!-- end:"):
            in_block = False
            continue
        if line.startswith("```"):
            in_code = not in_code
            continue
        if in_block:
            tables.append(line)
        elif not (in_code or line.startswith("#") or line.startswith("![") or line.startswith("<!--")):
            prose.append((i, line))
    return "\n".join(tables), prose


def counts_shown(tables):
    """Every (N, M) the tables show: N/M, and per row of M runs its whole-number cells and
    its "(N never)"."""
    shown = {(int(a), int(b)) for a, b in re.findall(r"(?<![\d.])(\d+)/(\d+)(?![\d.])", tables)}
    runs_at = None
    for line in tables.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if "runs" in cells:
            runs_at = cells.index("runs")
            continue
        if runs_at is None or len(cells) <= runs_at or not cells[runs_at].isdigit():
            continue
        m = int(cells[runs_at])
        for c in cells:
            if c.isdigit():
                shown.add((int(c), m))
            for k in re.findall(r"\((\d+) never\)", c):
                shown.add((int(k), m))
    return shown


def check(path):
    """The prose's numbers that neither the tables show nor the page declares."""
    text = open(path).read()
    tables, prose = split(DECLARED.sub("", text))
    shown = [v for v, _ in numbers(tables)]
    pairs = counts_shown(tables)
    declared = {v for m in DECLARED.finditer(text) for v, _ in numbers(re.sub(r"\([^)]*\)", "", m.group(1)))}

    def from_tables(v, decimals):
        return any(round(t, decimals) == v or round(100 * t, decimals) == v for t in shown)
    bad = []
    for line, words in prose:
        # Inline code and links name files and keys, and references (Eq. 27, issue 48,
        # Wu 2018, [26]) name sources, not results.
        words = re.sub(r"`[^`]*`|\]\([^)]*\)|\[\d+\]", "", words)
        words = re.sub(r"\b(?:Eqs?\.|[Ii]ssues?|Tables?|Figs?\.|Theorem|§) ?\d+(?:[–-]\d+)?|\b(?:19|20)\d\d\b", "", words)
        for m in COUNTS.finditer(words):
            of = int(m.group(2).replace(",", ""))
            for n in re.findall(r"\d+", m.group(1)):
                if (int(n), of) not in pairs and float(n) not in declared:
                    bad.append(f"{path}:{line}: {n} of {of} is not a count of runs any table of the page shows")
        words = COUNTS.sub("", words)
        for v, decimals in numbers(words):
            if v not in declared and not from_tables(v, decimals):
                bad.append(f"{path}:{line}: {v:g} is in no table of the page and not declared")
    return bad


def main():
    pages = [p for p in sorted(glob.glob("results/**/*.md", recursive=True)) if "<!-- begin:" in open(p).read()]
    bad = [b for p in pages for b in check(p)]
    if bad:
        sys.exit("\n".join(bad) + "\n(quote the table as it reads now, or declare the number in the page's "
                 "`<!-- not from the tables: ... -->`; results/prose_check.py)")
    print(f"the prose of {len(pages)} pages quotes only what their tables show (or declares it)")


if __name__ == "__main__":
    main()
