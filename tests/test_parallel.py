"""softpipe.parallel.run_all: the same images in this process, in 2 local worker
processes and on a 2-worker Dask LocalCluster; a failing item named; bad workers and
schedulers refused (by the function and by the command line); and the report's scores
the same with --workers 2 as with --workers 1. The Dask tests skip where dask is not
installed, and fail under CI as the GL tests do."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import shadow
from softpipe.parallel import WorkerError, run_all
from softpipe.report import __main__ as report
from tests.conftest import refused

LIGHTS = [(x, 120.0, -40.0, 1.0) for x in (-120.0, -60.0, 0.0, 60.0, 120.0)]
"""Five point lights for the shadow listing's scene: five shadows, five images."""


def shadow_image(light) -> np.ndarray:
    """A real softpipe rendering: the projected-shadow scene, 32 x 32, lit from ``light``."""
    ctx = sp.Context(32, 32)
    shadow.set_up_view(ctx)
    shadow.render_scene_done_right(ctx, light)
    return ctx.read_pixels()


class Named:
    def __init__(self, name: str):
        self.name = name


def fails_on_bad(item: Named) -> str:
    if item.name == "bad-scene":
        raise ZeroDivisionError("the scene divides by zero")
    return item.name


def require_dask():
    """dask.distributed; skips the test where it is missing, fails it under CI."""
    try:
        import dask.distributed
    except ImportError as error:
        if os.environ.get("CI"):
            pytest.fail(f"CI is set, so the Dask tests must run: {error}")
        pytest.skip(f"dask.distributed is not installed (pip install 'softpipe[dask]'): "
                    f"{error}")
    return dask.distributed


@pytest.fixture(scope="module")
def cluster_address():
    """The scheduler address of a 2-worker, 1-thread-each LocalCluster, in processes."""
    distributed = require_dask()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        yield cluster.scheduler_address


@pytest.fixture(scope="module")
def in_this_process():
    """The reference: the images drawn one after another in this process, no executor."""
    return [shadow_image(light) for light in LIGHTS]


def test_the_images_differ_so_a_mix_up_would_show(in_this_process):
    for a, b in zip(in_this_process[:-1], in_this_process[1:], strict=True):
        assert not np.array_equal(a, b)


class Seen:
    def __init__(self):
        self.calls = []

    def show(self, done, label):
        self.calls.append((done, label))


@pytest.mark.parametrize("workers", [1, 2])
def test_local_runs_give_the_same_images_in_order(workers, in_this_process):
    seen = Seen()
    images = run_all(shadow_image, LIGHTS, workers=workers, progress=seen)
    assert len(images) == len(LIGHTS)
    for ours, reference in zip(images, in_this_process, strict=True):
        assert np.array_equal(ours, reference)
    assert [done for done, _ in seen.calls] == list(range(len(LIGHTS) + 1))


def test_a_dask_cluster_gives_the_same_images_in_order(cluster_address, in_this_process):
    seen = Seen()
    images = run_all(shadow_image, LIGHTS, scheduler=cluster_address, progress=seen)
    for ours, reference in zip(images, in_this_process, strict=True):
        assert np.array_equal(ours, reference)
    assert sorted(label for _, label in seen.calls[1:]) == sorted(map(str, LIGHTS))


@pytest.mark.parametrize("where", ["here", "processes", "dask"])
def test_a_failing_item_is_named_in_the_callers_error(where, request):
    options = {"here": {}, "processes": {"workers": 2},
               "dask": {"scheduler": request.getfixturevalue("cluster_address")
                        if where == "dask" else None}}[where]
    items = [Named("good-scene"), Named("bad-scene"), Named("other-scene")]
    with pytest.raises(WorkerError, match="bad-scene: ZeroDivisionError: the scene divides"):
        run_all(fails_on_bad, items, **options)
    assert run_all(fails_on_bad, items[:1], **options) == ["good-scene"]


@pytest.mark.parametrize("options, error, words", [
    ({"workers": 0}, ValueError, "workers: at least 1"),
    ({"workers": -3}, ValueError, "workers"),
    ({"workers": 2.0}, TypeError, "workers: expected an int"),
    ({"workers": True}, TypeError, "workers"),
    ({"scheduler": 8786}, TypeError, "scheduler: expected an address str"),
    ({"workers": 2, "scheduler": "tcp://127.0.0.1:8786"}, ValueError, "workers: leave it"),
])
def test_bad_workers_and_schedulers_are_refused_before_any_work(options, error, words):
    calls = []
    with pytest.raises(error, match=words):
        run_all(calls.append, [1, 2], **options)
    assert calls == []


def test_a_scheduler_address_without_a_port_is_refused():
    require_dask()
    with pytest.raises(ValueError, match="scheduler: expected an address"):
        run_all(str, [1], scheduler="nonsense")


def test_a_scheduler_without_dask_names_the_extra(monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "dask.distributed", None)
    with pytest.raises(ImportError, match=r"softpipe\[dask\]"):
        run_all(str, [1], scheduler="tcp://127.0.0.1:8786")


# -- the command line -------------------------------------------------------------------

@pytest.fixture
def no_report(monkeypatch):
    calls = []
    monkeypatch.setattr(report, "write_report", lambda *args: calls.append(args) or 0)
    return calls


@pytest.mark.parametrize("argv, words, needs_dask", [
    (["--workers", "0"], ("--workers", "at least 1"), False),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], ("--workers and --scheduler",),
     False),
    (["--scheduler", "nonsense"], ("--scheduler", "tcp://host:8786", "'nonsense'"), True),
    (["--scheduler", "tcp://127.0.0.1:1"], ("--scheduler tcp://127.0.0.1:1", "cannot connect"),
     True),                                                 # nothing listens on port 1
])
def test_the_report_refuses_bad_executor_options_before_any_work(argv, words, needs_dask,
                                                                  tmp_path, capsys, no_report):
    if needs_dask:
        require_dask()
    refused(report.main, argv + ["--out", str(tmp_path / "r")], capsys, *words)
    assert no_report == [] and list(tmp_path.iterdir()) == []


def test_the_report_names_the_dask_extra_when_dask_is_missing(tmp_path, capsys, no_report,
                                                              monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "dask.distributed", None)
    refused(report.main, ["--scheduler", "tcp://127.0.0.1:8786", "--out", str(tmp_path)],
            capsys, "--scheduler", "softpipe[dask]")
    assert no_report == []


def test_the_report_takes_a_reachable_scheduler(cluster_address, tmp_path, no_report):
    assert report.main(["--scheduler", cluster_address, "--out", str(tmp_path)]) == 0
    (executor,) = [args[-1] for args in no_report]
    assert executor.scheduler == cluster_address and executor.workers == 1


SCORES = ("rmse", "max_error", "share_off", "iou")


@pytest.mark.slow                       # two report runs
def test_the_report_scores_the_same_with_2_workers(tmp_path, capsys):
    runs = {}
    for workers in (1, 2):
        out = tmp_path / f"w{workers}"
        assert report.main(["fresnel", "planar-mirror", "--size",
                            f"{report.MIN_SIDE}x{report.MIN_SIDE}", "--workers",
                            str(workers), "--quiet", "--out", str(out)]) == 0
        runs[workers] = json.loads((out / "report.json").read_text())
        assert runs[workers]["workers"] == workers and runs[workers]["scheduler"] is None
    scores = {workers: [(t["name"], row["variant"], [row[s] for s in SCORES])
                        for t in run["techniques"] for row in t["rows"]]
              for workers, run in runs.items()}
    assert [name for name, *_ in scores[1]][0] == "fresnel" and len(scores[1]) >= 4
    assert scores[2] == scores[1]
    assert "comparable within this run only" in (tmp_path / "w2" / "report.md").read_text()
    for name in ("fresnel", "planar-mirror"):
        assert ((tmp_path / "w1" / f"{name}-reference.png").read_bytes()
                == (tmp_path / "w2" / f"{name}-reference.png").read_bytes())
