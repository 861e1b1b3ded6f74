"""Issue 15: the whole suite checked with softpipe's GLSL twins (``check --twins``) gives
the same verdicts, class maps and images in this process, in 2 local worker processes and
on a 2-worker Dask LocalCluster (softpipe.parallel.run_all). Skips without GL or dask,
except in a CI job that installed them."""

from __future__ import annotations

import numpy as np
import pytest

from softpipe.oracle.check import CheckTask, run_check
from softpipe.oracle.scenes import SCENES
from softpipe.parallel import run_all
from tests.conftest import require_dask, require_gl

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def tasks() -> list[CheckTask]:
    require_gl()
    return [CheckTask(name, gl=True) for name in SCENES]


@pytest.fixture(scope="module")
def serial(tasks):
    return run_all(run_check, tasks)


def same(results, expected) -> None:
    assert len(results) == len(expected)
    for result, reference in zip(results, expected, strict=True):
        name = reference.verdict.scene
        assert result.verdict.as_dict() == reference.verdict.as_dict(), name
        np.testing.assert_array_equal(result.verdict.class_map, reference.verdict.class_map,
                                      err_msg=name)
        np.testing.assert_array_equal(result.reference, reference.reference, err_msg=name)
        np.testing.assert_array_equal(result.variant, reference.variant, err_msg=name)


def test_the_twins_pass_every_scene(serial):
    failed = [r.verdict.as_dict() for r in serial if not r.verdict.passed]
    assert not failed, failed


def test_two_worker_processes_give_the_same_verdicts_and_images(tasks, serial):
    same(run_all(run_check, tasks, workers=2), serial)


def test_a_dask_cluster_gives_the_same_verdicts_and_images(tasks, serial):
    distributed = require_dask()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        same(run_all(run_check, tasks, scheduler=cluster.scheduler_address), serial)
