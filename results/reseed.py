"""A copy of a sweep file on another seed list (issue 53): its `master_seed` replaced, its
base scenario's path made absolute (so the copy runs from anywhere), and optionally some axes
narrowed to the values given.

    python3 results/reseed.py SWEEP.toml MASTER_SEED OUT.toml [KEY=V1,V2 ...]

The copy keeps the sweep's name, replications, pairing and `set` list. Paired sweeps draw
replication k's seed from (master seed, k) alone, so narrowing an axis leaves the seeds of
the points kept as they were.
"""

import json
import os
import sys
import tomllib


def toml_value(v):
    """A TOML value: numbers, strings, booleans and arrays of them (JSON spells them alike)."""
    return json.dumps(v, ensure_ascii=False)


def axis_values(a):
    """An axis's values: its list, or start, start + step, ... up to stop."""
    if "values" in a:
        return a["values"]
    n = int(round((a["stop"] - a["start"]) / a["step"]))
    return [round(a["start"] + i * a["step"], 12) for i in range(n + 1)]


def kept(sweep, axis, wanted):
    """The axis's values named in `wanted` (as runs.csv writes them), in the axis's order."""
    def same(v, w):
        try:
            return str(v) == w or float(v) == float(w)
        except (TypeError, ValueError):
            return False
    out = [v for v in axis_values(axis) if any(same(v, w) for w in wanted)]
    if len(out) != len(wanted):
        sys.exit(f"{sweep}: {axis['key']} takes {axis_values(axis)}, not all of {wanted}")
    return out


def reseed(sweep, master_seed, out, narrow=None):
    """Writes the copy of `sweep` to `out`; `narrow`: {key: [values as text]}."""
    with open(sweep, "rb") as f:
        d = tomllib.load(f)
    narrow = narrow or {}
    unknown = set(narrow) - {a["key"] for a in d["axes"]}
    if unknown:
        sys.exit(f"{sweep}: no axis {', '.join(sorted(unknown))}")
    lines = [
        f"name = {toml_value(d['name'])}",
        f"scenario = {toml_value(os.path.abspath(os.path.join(os.path.dirname(sweep), d['scenario'])))}",
        f"replications = {d['replications']}",
        f"master_seed = {int(master_seed)}",
    ]
    if "paired" in d:
        lines.append(f"paired = {toml_value(d['paired'])}")
    if "set" in d:
        lines.append(f"set = {toml_value(d['set'])}")
    for a in d["axes"]:
        lines.append("[[axes]]")
        lines.append(f"key = {toml_value(a['key'])}")
        if a["key"] in narrow:
            lines.append(f"values = {toml_value(kept(sweep, a, narrow[a['key']]))}")
        else:
            lines += [f"{k} = {toml_value(v)}" for k, v in a.items() if k != "key"]
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    sweep, master_seed, out = sys.argv[1:4]
    narrow = {}
    for kv in sys.argv[4:]:
        key, _, values = kv.partition("=")
        narrow[key] = values.split(",")
    reseed(sweep, master_seed, out, narrow)


if __name__ == "__main__":
    main()
