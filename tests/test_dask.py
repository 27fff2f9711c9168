"""The Dask executor gives the rows the process pool gives (a local cluster of 2 workers)."""

from __future__ import annotations

import pytest

from asvtraj.batch.compare import TIMING_COLUMNS, batch_jobs, run_batch

from .conftest import PAPER, PAPER_FIXED

pytest.importorskip("distributed")


def test_dask_local_cluster_matches_the_process_pool(tmp_path) -> None:
    jobs = batch_jobs([PAPER_FIXED, PAPER], seeds=2, objectives=("min_control",))
    pool = run_batch(jobs, tmp_path / "pool", workers=2, figures=False)
    dask = run_batch(jobs, tmp_path / "dask", workers=2, figures=False, executor="dask")
    assert len(pool) == len(dask) == 4
    for a, b in zip(pool, dask, strict=True):
        assert a["status"] == "ok"
        for key in a:
            if key not in TIMING_COLUMNS:
                assert a[key] == b[key], key
    for row in dask:
        assert (tmp_path / "dask" / row["folder"] / row["objective"] / "trajectory.csv").is_file()


def test_scheduler_needs_the_dask_executor(cli, tmp_path) -> None:
    result = cli("compare", PAPER_FIXED, "--scheduler", "tcp://127.0.0.1:1", "--out", tmp_path)
    assert result.exit_code == 2 and "--executor dask" in result.output
