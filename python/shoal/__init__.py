"""shoal from Python: run the simulator's scenarios, sweeps and plans and get pandas DataFrames.

    import shoal
    r = shoal.run("scenarios/paper-formation.toml")
    r.summary["formation_error_final_m"]   # the value summary.csv holds
    r.timeseries.plot(x="t_s", y="err_x_m")  # timeseries.csv's columns, units in their names

Tables cross from Rust as column buffers (numpy.frombuffer), never row by row. Numbers are
at full precision; the CLI's CSV files print 6 decimals.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Optional, Union

import numpy as np
import pandas as pd

from . import _shoal
from ._shoal import ConfigError, Scenario

__all__ = ["ConfigError", "Scenario", "Result", "load", "run", "sweep", "plan", "tl", "table"]

_TABLES = ("timeseries", "topology", "links", "latency", "plan", "agents")


def _sets(set: Optional[Mapping[str, object]]) -> list:
    """`{"channel.range_m": 40}` as `--set` expressions (strings are quoted as TOML)."""
    out = []
    for key, value in (set or {}).items():
        if isinstance(value, bool):
            text = "true" if value else "false"
        elif isinstance(value, str):
            text = '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
        else:
            text = repr(value)
        out.append(f"{key}={text}")
    return out


def _value(text: str):
    """A summary value as a number where it is one."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _frame(columns) -> pd.DataFrame:
    return pd.DataFrame({name: np.frombuffer(data, dtype="<" + kind) for name, kind, data in columns})


@dataclass
class Result:
    """One run: `summary` (summary.csv's row as a dict) and its tables as DataFrames
    (`agents`: agents.csv, each modem's energy)."""

    summary: dict
    timeseries: pd.DataFrame
    topology: pd.DataFrame
    links: pd.DataFrame
    latency: pd.DataFrame
    plan: pd.DataFrame = field(default_factory=pd.DataFrame)
    agents: pd.DataFrame = field(default_factory=pd.DataFrame)


def load(path: Union[str, os.PathLike], set: Optional[Mapping[str, object]] = None) -> Scenario:
    """A validated scenario; a refused file raises `shoal.ConfigError` (with `file`, `line`,
    `column`, `key` and `allowed`), as the CLI exits 2."""
    return _shoal.load(str(path), _sets(set))


def run(
    scenario: Union[Scenario, str, os.PathLike],
    seed: Optional[int] = None,
    set: Optional[Mapping[str, object]] = None,
    out: Optional[Union[str, os.PathLike]] = None,
    progress: bool = False,
) -> Result:
    """Runs a scenario (a `Scenario` or a path). Nothing is written unless `out` names a
    folder, which then receives the files `shoal run --out` writes. The GIL is released while
    it runs; Ctrl-C stops it (KeyboardInterrupt)."""
    sets = dict(set or {})
    if seed is not None:
        sets["seed"] = int(seed)
    if not isinstance(scenario, Scenario):
        scenario = load(scenario, sets)
    elif sets:
        scenario = load(scenario.path, sets)
    r = _shoal.run(scenario, None if out is None else str(out), progress)
    summary = {k: _value(v) for k, v in r["summary"]}
    summary["scenario"], summary["error"] = str(summary["scenario"]), str(summary["error"])
    if out is None:
        tables = {name: _frame(r["tables"][name]) for name in _TABLES}
    else:
        d = Path(out)
        tables = {name: pd.read_csv(d / f"{name}.csv") for name in _TABLES if (d / f"{name}.csv").exists()}
    return Result(summary=summary, **tables)


def sweep(
    path: Union[str, os.PathLike],
    jobs: Optional[int] = None,
    out: Optional[Union[str, os.PathLike]] = None,
    resume: bool = False,
    client=None,
    shards: Optional[int] = None,
) -> pd.DataFrame:
    """Runs a sweep as `shoal sweep` does (same rows, ids and seeds) and returns runs.csv as
    a DataFrame. Without `out` the sweep's files go to a temporary folder.

    With a `dask.distributed` client the sweep is split into `shards` (default: one per
    worker) as `shoal sweep --shard I/N` splits it, one task per shard with `jobs` runs in
    parallel on its worker; the shards come back to this process and are merged as `shoal
    merge` merges them, so runs.csv is the same as without a client. The workers need shoal
    installed and the sweep's files at the same path; they need no shared output folder
    (each returns its shard's files). `resume` applies without a client only."""
    if client is None:
        if shards is not None:
            raise ValueError("shards= splits a sweep over a Dask client: give client= too")
        if out is None:
            with tempfile.TemporaryDirectory() as tmp:
                _shoal.sweep(str(path), tmp, jobs, False)
                return pd.read_csv(Path(tmp) / "runs.csv")
        _shoal.sweep(str(path), str(out), jobs, resume)
        return pd.read_csv(Path(out) / "runs.csv")
    if resume:
        raise ValueError("resume=True resumes a sweep run without a client (its folder holds the runs)")
    n = shards if shards is not None else len(client.scheduler_info()["workers"])
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"shards={shards!r}: a whole number of at least 1 is needed")
    path = os.path.abspath(path)
    futures = [client.submit(_sweep_shard, path, i, n, jobs, pure=False) for i in range(n)]
    with tempfile.TemporaryDirectory() as tmp:
        dirs = []
        for i, files in enumerate(client.gather(futures)):
            d = Path(tmp) / f"shard-{i}-of-{n}"
            d.mkdir()
            for name, text in files.items():
                (d / name).write_text(text)
            dirs.append(str(d))
        if out is None:
            _shoal.merge(dirs, str(Path(tmp) / "merged"))
            return pd.read_csv(Path(tmp) / "merged" / "runs.csv")
        _shoal.merge(dirs, str(out))
    return pd.read_csv(Path(out) / "runs.csv")


def _sweep_shard(path: str, index: int, count: int, jobs: Optional[int]) -> dict:
    """On a worker: shard `index` of `count` of the sweep, as the text of its runs.csv and
    manifest.json (what `merge` reads)."""
    with tempfile.TemporaryDirectory() as tmp:
        _shoal.sweep(path, tmp, jobs, False, (index, count))
        return {name: (Path(tmp) / name).read_text() for name in ("runs.csv", "manifest.json")}


def plan(
    map: Union[str, os.PathLike],
    scen: Union[str, os.PathLike],
    agents: int,
    planner: str = "dpc",
    pi: Optional[float] = None,
    pi_graph: str = "chain",
    connectivity: int = 4,
):
    """Plans a MovingAI instance as `shoal plan --map --scen --agents` does: returns
    (summary dict, plan DataFrame with plan.csv's columns)."""
    summary, columns = _shoal.plan(str(map), str(scen), int(agents), planner, pi, pi_graph, int(connectivity))
    return {k: _value(v) if v not in ("true", "false") else v == "true" for k, v in summary}, _frame(columns)


def tl(
    channel: Union[str, os.PathLike],
    source_depth: float,
    receiver_depths,
    ranges,
    frequency_hz: Optional[float] = None,
    out: Optional[Union[str, os.PathLike]] = None,
):
    """Transmission loss and arrivals through a channel file's ocean, as `shoal tl` computes
    them: returns (tl DataFrame, arrivals DataFrame) with tl.csv's and arrivals.csv's columns.
    `ranges` is a list of metres or "START:STOP:N"; with `out` the two CSV files are kept
    there (the figures are `shoal tl`'s)."""
    if not isinstance(ranges, str):
        ranges = ",".join(repr(float(r)) for r in ranges)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(out) if out is not None else Path(tmp)
        _shoal.tl(str(channel), float(source_depth), [float(z) for z in receiver_depths], ranges, str(folder),
                  frequency_hz)
        return pd.read_csv(folder / "tl.csv"), pd.read_csv(folder / "arrivals.csv")


def table(
    folder: Union[str, os.PathLike],
    by,
    against=None,
    metrics: Optional[list] = None,
    format: str = "dataframe",
):
    """A sweep's comparison table, as `shoal table FOLDER --by BY` makes it (docs/sweeps.md):
    a DataFrame of `--format csv`'s columns (one row per comparison), or with format
    "markdown", "latex" or "csv" the text. `metrics`: names, or "NAME>X" for the runs where
    NAME exceeds X (X a number or a metric; "A|B>X": any of them); `against`: the baseline
    value of `by` (default: the first). Several comparisons tested as one table: `by` and
    `against` as lists of the same length."""
    import io

    def listed(v):
        return [] if v is None else [str(x) for x in v] if isinstance(v, (list, tuple)) else [str(v)]

    text = _shoal.table(str(folder), listed(by), listed(against), list(metrics or []),
                        "csv" if format == "dataframe" else format)
    return pd.read_csv(io.StringIO(text)) if format == "dataframe" else text
