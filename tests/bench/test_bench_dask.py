"""Sweeps on a real Dask distributed cluster give the sequential results."""

from __future__ import annotations

import pytest

from wolfnav.bench import run_sweep
from wolfnav.bench.results import TIMING_FIELDS

distributed = pytest.importorskip(
    "distributed", reason="dask.distributed is not installed (pip install 'wolfnav[dask]')"
)


def without_timings(records):
    return [{k: v for k, v in r.items() if k not in TIMING_FIELDS} for r in records]


def test_local_cluster_results_equal_the_sequential_ones(tmp_path, tiny):
    kwargs = {"max_steps": 40, "progress": False, "figures": False}
    sequential = run_sweep(tiny, "mgwo,apf", 3, out=tmp_path / "seq", **kwargs)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        on_dask = run_sweep(
            tiny,
            "mgwo,apf",
            3,
            out=tmp_path / "dask",
            scheduler=cluster.scheduler_address,
            **kwargs,
        )
        with distributed.Client(cluster) as client:
            again = run_sweep(
                tiny, "mgwo,apf", 3, out=tmp_path / "dask", scheduler=client, **kwargs
            )
    assert len(on_dask) == 6
    assert without_timings(on_dask) == without_timings(sequential)
    assert again == on_dask
    assert len((tmp_path / "dask" / "results.jsonl").read_text().splitlines()) == 6
