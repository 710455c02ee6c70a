"""The Python package against the command line: same numbers, same errors.

Run from the repository root after installing the wheel (docs/python.md):
    SHOAL_BIN=target/release/shoal python -m pytest python/tests
"""

import io
import math
import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import shoal

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("SHOAL_BIN", str(ROOT / "target" / "release" / "shoal"))


def cli(*args, cwd=ROOT):
    r = subprocess.run([BIN, *args], cwd=cwd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


def same_value(a, csv_text):
    """A Python summary value against summary.csv's text for it."""
    if isinstance(a, float) and math.isnan(a):
        return csv_text in ("NaN", "nan", "")
    return str(a) == csv_text or (isinstance(a, (int, float)) and float(csv_text) == a)


@pytest.mark.parametrize(
    "scenario,sets",
    [
        ("paper-formation.toml", {}),
        ("policy-lossy.toml", {"duration_s": 60}),
        ("bench-uan-50.toml", {"duration_s": 300}),
        ("paper-dpc.toml", {"duration_s": 60}),
    ],
)
def test_run_gives_the_cli_numbers(tmp_path, scenario, sets):
    args = [f"--set={k}={v}" for k, v in sets.items()]
    cli("run", f"scenarios/{scenario}", "--out", str(tmp_path), "--quiet", *args)
    r = shoal.run(ROOT / "scenarios" / scenario, set=sets)
    row = pd.read_csv(tmp_path / "summary.csv", dtype=str, keep_default_na=False).iloc[0]
    assert list(r.summary) == list(row.index)
    for key, text in row.items():
        assert same_value(r.summary[key], text), (key, r.summary[key], text)
    # Tables: the CLI's columns, and its values to the 6 decimals it prints.
    for name in ["timeseries", "topology", "links", "agents"]:
        csv = pd.read_csv(tmp_path / f"{name}.csv")
        df = getattr(r, name)
        assert list(df.columns) == list(csv.columns), name
        assert len(df) == len(csv), name
        if len(csv):
            np.testing.assert_allclose(df.to_numpy(float), csv.to_numpy(float), rtol=0, atol=6e-7, err_msg=name)


def test_the_same_seed_gives_the_same_run_and_a_seed_changes_it():
    a = shoal.run(ROOT / "scenarios/policy-lossy.toml", set={"duration_s": 30})
    b = shoal.run(ROOT / "scenarios/policy-lossy.toml", set={"duration_s": 30})
    c = shoal.run(ROOT / "scenarios/policy-lossy.toml", seed=7, set={"duration_s": 30})
    text = lambda r: {k: str(v) for k, v in r.summary.items()}  # NaN ≠ NaN; their text is equal
    assert text(a) == text(b)
    pd.testing.assert_frame_equal(a.timeseries, b.timeseries)
    assert c.summary["seed"] == 7 and c.summary["packets_delivered"] != a.summary["packets_delivered"]


def test_a_refused_value_raises_with_its_key_line_and_range(tmp_path):
    with pytest.raises(shoal.ConfigError) as e:
        shoal.load(ROOT / "scenarios/paper-formation.toml", set={"physics.dt_s": 2})
    assert e.value.key == "physics.dt_s" and "0.000001 ≤ x ≤ 1" in e.value.allowed
    # Named as Python knows it, and pointing at Python's `set=`, not the CLI's `--set`.
    assert type(e.value).__module__ == "shoal" and type(e.value).__name__ == "ConfigError"
    assert str(e.value).startswith("set={physics.dt_s=2}:") and "--set" not in str(e.value), str(e.value)
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "b"\nduration_s = -5\n')
    with pytest.raises(shoal.ConfigError) as e:
        shoal.load(bad)
    assert (e.value.line, e.value.column, e.value.key) == (2, 14, "duration_s"), str(e.value)


def test_a_sweep_gives_the_cli_rows(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(
        f'name = "s"\nscenario = "{ROOT}/scenarios/policy-lossy.toml"\nreplications = 2\n'
        'set = ["duration_s=20"]\n[[axes]]\nkey = "channel.p"\nvalues = [0.0, 0.3]\n'
    )
    cli("sweep", str(spec), "--out", str(tmp_path / "cli"), "--quiet")
    df = shoal.sweep(spec, jobs=2)
    want = pd.read_csv(tmp_path / "cli" / "runs.csv")
    pd.testing.assert_frame_equal(df, want)
    assert list(df["status"]) == ["ok"] * 4


def test_plan_gives_the_cli_summary(tmp_path):
    seeds = ROOT / "fuzz" / "seeds"
    cli("plan", "--map", str(seeds / "tiny.map"), "--scen", str(seeds / "tiny.scen"), "--agents", "3",
        "--out", str(tmp_path))
    want = pd.read_csv(tmp_path / "plan_summary.csv", dtype=str).iloc[0]
    summary, paths = shoal.plan(seeds / "tiny.map", seeds / "tiny.scen", 3)
    for key, text in want.items():
        if key != "runtime_s":
            assert str(summary[key]).lower() == text.lower(), key
    np.testing.assert_allclose(paths.to_numpy(float), pd.read_csv(tmp_path / "plan.csv").to_numpy(float))


def test_tl_gives_the_cli_tables(tmp_path):
    channel = ROOT / "channel-models" / "ocean-summer.toml"
    cli("tl", str(channel), "--source-depth", "20", "--receiver-depths", "10,150", "--ranges", "200:2000:10",
        "--out", str(tmp_path))
    got_tl, got_arrivals = shoal.tl(channel, 20, [10, 150], "200:2000:10")
    pd.testing.assert_frame_equal(got_tl, pd.read_csv(tmp_path / "tl.csv"))
    pd.testing.assert_frame_equal(got_arrivals, pd.read_csv(tmp_path / "arrivals.csv"))
    assert list(got_tl.columns) == ["source_depth_m", "receiver_depth_m", "range_m", "tl_db", "first_arrival_s",
                                    "strongest_arrival_s", "arrivals"]


def test_table_gives_the_cli_table():
    folder = ROOT / "results" / "dpc" / "loss"
    args = ["--by", "planner.kind", "--metrics", "pi_broken_s,collisions>0"]
    want = cli("table", str(folder), *args, "--format", "csv").stdout
    got = shoal.table(folder, "planner.kind", metrics=["pi_broken_s", "collisions>0"])
    pd.testing.assert_frame_equal(got, pd.read_csv(io.StringIO(want)))
    assert shoal.table(folder, "planner.kind", metrics=["pi_broken_s"], format="markdown").startswith("| channel.p |")
    with pytest.raises(ValueError, match="not a swept key"):
        shoal.table(folder, "nope")
    # Two comparisons, one family: as the command line's repeated --by/--against.
    both = shoal.table(folder, ["planner.kind", "channel.p"], ["independent", "0.0"], metrics=["pi_broken_s"])
    want = cli("table", str(folder), "--by", "planner.kind", "--against", "independent", "--by", "channel.p",
               "--against", "0.0", "--metrics", "pi_broken_s", "--format", "csv").stdout
    pd.testing.assert_frame_equal(both, pd.read_csv(io.StringIO(want)))
    assert set(both["by"]) == {"planner.kind", "channel.p"}


def test_ctrl_c_stops_a_long_run():
    # scale-10000 runs for tens of seconds; a SIGINT after one second ends it at once.
    import signal
    import threading
    import time

    threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        shoal.run(ROOT / "scenarios/scale-10000.toml")
    assert time.monotonic() - t0 < 10
