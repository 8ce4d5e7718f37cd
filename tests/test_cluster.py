"""Sweeps on a real dask.distributed cluster on loopback (skipped without dask installed)."""

import os
import signal

import numpy as np
import pytest

from common import PA10
from ftw import FtwInputError
from ftw.sweep import Lattice, sweep

distributed = pytest.importorskip("distributed")

pytestmark = [
    pytest.mark.filterwarnings("ignore::DeprecationWarning"),
    pytest.mark.filterwarnings("ignore::ResourceWarning"),
    pytest.mark.filterwarnings("ignore::UserWarning"),
    pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning"),
]

SMALL = Lattice((10.0, 20.0, 25.0), (20.0, 45.0), (20.0, 40.0))


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True
    ) as local:
        yield local


def test_cluster_results_equal_local_to_the_last_digit(cluster, tmp_path):
    address = cluster.scheduler_address
    for method, options in (("grid", {"resolution": 60}), ("exact", {})):
        remote = sweep(PA10, SMALL, method=method, scheduler=address, journal=tmp_path / method, **options)
        local = sweep(PA10, SMALL, method=method, workers=1, **options)
        assert np.array_equal(remote.areas, local.areas), method
        assert np.array_equal(remote.pareto, local.pareto)


def test_a_worker_lost_mid_sweep_costs_only_its_own_work(tmp_path):
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True
    ) as local:
        pids = [worker.process.pid for worker in local.workers.values()]
        killed = []

        def progress(done, total):
            if done == 1 and not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        result = sweep(
            PA10,
            SMALL,
            resolution=60,
            scheduler=local.scheduler_address,
            progress=progress,
            journal=tmp_path / "j",
        )
    assert killed
    assert np.array_equal(result.areas, sweep(PA10, SMALL, resolution=60, workers=1).areas)


def test_unreachable_scheduler_is_a_user_error():
    with pytest.raises(FtwInputError, match="scheduler"):
        sweep(PA10, SMALL, resolution=20, scheduler="tcp://127.0.0.1:9")
