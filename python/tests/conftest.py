"""Shared fixtures: the CLI binary (to compare against) and a Dask LocalCluster."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def flpec_cli() -> str:
    """The `flpec` binary: $FLPEC_CLI (set by .ci/run), else the release build in the repo's
    target folder, else `flpec` on PATH."""
    candidates = [
        os.environ.get("FLPEC_CLI"),
        os.path.join(os.environ.get("CARGO_TARGET_DIR", REPO / "target"), "release", "flpec"),
        shutil.which("flpec"),
    ]
    for c in candidates:
        if c and os.access(c, os.X_OK):
            return str(c)
    pytest.skip("no flpec binary: build it with `cargo build --release` or set FLPEC_CLI")


@pytest.fixture(scope="session")
def dask_client():
    """A client of a real LocalCluster: 2 worker processes, 1 thread each."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        yield client
