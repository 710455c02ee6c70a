"""A sweep over a Dask cluster: the same runs.csv as the command line's, byte for byte.

Needs dask[distributed]; CI installs it and sets SHOAL_REQUIRE_DASK=1, so that the test
cannot be skipped there.
"""

import os
import subprocess
from pathlib import Path

import pytest

import shoal

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("SHOAL_BIN", str(ROOT / "target" / "release" / "shoal"))

if os.environ.get("SHOAL_REQUIRE_DASK"):
    import dask.distributed as distributed
else:
    distributed = pytest.importorskip("dask.distributed")


def test_a_sweep_on_a_local_cluster_equals_the_cli(tmp_path):
    sweep = ROOT / "scenarios" / "loss-sweep.toml"
    cli = tmp_path / "cli"
    r = subprocess.run([BIN, "sweep", str(sweep), "--out", str(cli), "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            df = shoal.sweep(sweep, jobs=1, out=tmp_path / "dask", client=client)
            # Three shards over two workers: a shard count that is not the worker count.
            three = shoal.sweep(sweep, jobs=1, client=client, shards=3)
    assert (tmp_path / "dask" / "runs.csv").read_bytes() == (cli / "runs.csv").read_bytes()
    assert len(df) == 1200 and list(df.columns) == list(three.columns)
    assert df.equals(three)


def test_shards_without_a_client_are_refused():
    with pytest.raises(ValueError, match="client"):
        shoal.sweep(ROOT / "scenarios" / "loss-sweep.toml", shards=2)
