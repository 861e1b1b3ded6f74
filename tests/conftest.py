"""Helpers shared by the test files: the camera, small meshes, eye rays through the pixel
centres, image comparison, the lecture's replays, and the GL twin for tests outside
tests/gl/ (GL-only helpers stay in tests/gl/conftest.py and tests/gl/twin_helpers.py).

tests/ is a package, so this module is ``tests.conftest`` and its plain functions are
imported as ``from tests.conftest import set_camera``; pytest finds its fixtures itself.

Tests marked ``slow`` (pyproject.toml) are left out by ``python -m pytest -m "not slow"``,
the quick run; CI runs everything but the long fuzzing profile, the tests marked
``fuzz``, which run only when ``-m`` names them (``python -m pytest -m fuzz``).
"""

from __future__ import annotations

import functools
import os
import sys

import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import mirror, procedural_environment, render_cube_map, shadow
from softpipe.textures import CubeMap
from softpipe.transforms import planar_reflection

ALL_BUFFERS = sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT | sp.STENCIL_BUFFER_BIT


def pytest_collection_modifyitems(config, items):
    """Leave out the long fuzzing profile unless ``-m`` asks for it."""
    if "fuzz" not in (config.getoption("markexpr") or ""):
        skip = pytest.mark.skip(reason="the long fuzzing profile: python -m pytest -m fuzz")
        for item in items:
            if "fuzz" in item.keywords:
                item.add_marker(skip)


def pytest_terminal_summary(terminalreporter):
    """How much the fuzz tests (tests/test_fuzz.py) did, when they ran."""
    fuzz = sys.modules.get("tests.test_fuzz")
    if fuzz is not None and fuzz.COUNTS["draws"]:
        terminalreporter.write_line(
            "fuzz: {draws} draws, {refused} calls refused by name, {programs} user "
            "programs in subprocesses; 0 crashes".format(**fuzz.COUNTS))


# -- the camera -------------------------------------------------------------------------
def set_camera(ctx, eye, fovy: float = 40.0, near: float = 0.5, far: float = 10.0,
               center=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0)) -> None:
    """gluPerspective(fovy, width / height, near, far) on a fresh PROJECTION matrix, then
    gluLookAt(eye, center, up) on a fresh MODELVIEW matrix, which is left current."""
    ctx.matrix_mode(sp.PROJECTION)
    ctx.load_identity()
    ctx.perspective(fovy, ctx.width / ctx.height, near, far)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.load_identity()
    ctx.look_at(eye, center, up)


def unproject(matrix: np.ndarray, width: int, height: int, ndc_z: float = 1.0) -> np.ndarray:
    """(height, width, 3): the points that ``matrix`` (a projection, or projection @ view)
    takes to the pixel centres at NDC depth ``ndc_z`` (1: the far plane). Row j is window
    row j, y up (bottom row first): ``[::-1]`` gives the read-back's order."""
    x = (np.arange(width) + 0.5) / width * 2.0 - 1.0
    y = (np.arange(height) + 0.5) / height * 2.0 - 1.0
    x, y = np.meshgrid(x, y)
    ndc = np.stack([x, y, np.full_like(x, ndc_z), np.ones_like(x)], axis=-1)
    points = ndc @ np.linalg.inv(matrix).T
    return points[..., :3] / points[..., 3:]


def eye_rays(matrix: np.ndarray, eye, width: int, height: int) -> np.ndarray:
    """(height, width, 3) unit directions from ``eye`` through the pixel centres, rows as
    :func:`unproject` (``matrix`` is projection @ view)."""
    d = unproject(matrix, width, height) - eye
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def unit_sphere_hit(eye: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first hit of the rays ``eye + t d`` (``d`` unit, (..., 3)) on the unit sphere at
    the origin: the hit mask and the point, which is the normal there (meaningless where
    there is no hit)."""
    b = d @ eye
    disc = b * b - (eye @ eye - 1.0)
    hit = disc > 0.0
    t = -b - np.sqrt(np.where(hit, disc, 0.0))
    return hit, eye + t[..., None] * d


# -- meshes -----------------------------------------------------------------------------
def quad(x0: float = -1.0, y0: float = -1.0, x1: float = 1.0, y1: float = 1.0,
         z: float = 0.0, **fields) -> sp.Mesh:
    """A counter-clockwise rectangle at NDC depth z (window depth (z + 1) / 2 with
    identity matrices), two triangles, the whole viewport by default; ``fields`` are the
    Mesh's others (normals, texcoords, colors)."""
    positions = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], dtype=float)
    return sp.Mesh(positions, np.array([[0, 1, 2], [0, 2, 3]]), **fields)


FULL_SCREEN = quad()


@functools.cache
def environment_cube(size: int) -> CubeMap:
    """The lecture's procedural environment as a ``size`` x ``size`` cube map seen from the
    origin, rendered once per size and run (read it, never write it)."""
    return render_cube_map(procedural_environment, (0.0, 0.0, 0.0), size)


# -- image comparison -------------------------------------------------------------------
def pixel_difference(ours: np.ndarray, theirs: np.ndarray) -> np.ndarray:
    """(H, W) int: the largest channel difference of each pixel of two 8-bit images."""
    return np.abs(ours.astype(int) - theirs).max(axis=-1)


def agreement(ours: np.ndarray, theirs: np.ndarray, tolerance: int = 2,
              where: np.ndarray | None = None) -> float:
    """The fraction of pixels (of those in ``where``) whose channels all differ by at most
    ``tolerance``/255."""
    close = pixel_difference(ours, theirs) <= tolerance
    return float((close if where is None else close[where]).mean())


# -- the lecture's replays --------------------------------------------------------------
def mirror_replay(ctx, **options):
    """The planar-mirror listing (softpipe.lecture.mirror) drawn into ``ctx`` (a Context,
    a GLContext or a Recorder) under its camera; ``options`` go to ``mirror.mirror``."""
    mirror.set_up_view(ctx)
    mirror.mirror(ctx, **options)
    return ctx


def mirror_part(draw, size, hdr: bool = False, reflected: bool = False, plane=None):
    """One scene function of the mirror listing drawn alone, with depth test, under the
    replay's camera and lights; with ``reflected`` through M = planar_reflection(normal,
    point) of the mirror's plane (the floor by default). Returns the context."""
    ctx = sp.Context(*size, hdr=hdr)
    mirror.set_up_view(ctx)
    ctx.enable(sp.DEPTH_TEST)
    if reflected:
        ctx.mult_matrix(planar_reflection(*(plane or ((0.0, 1.0, 0.0), (0.0, 0.0, 0.0)))))
    mirror.setLightSourcePositions(ctx)
    draw(ctx)
    return ctx


def shadow_replay(order, size, light=shadow.LIGHT_POSITION, context_type=sp.Context):
    """One of the projected-shadow listing's orders (``shadow.ORDERS``), ``order(ctx,
    light)``, drawn under its camera into a new ``context_type``."""
    ctx = context_type(*size)
    shadow.set_up_view(ctx)
    order(ctx, light)
    return ctx


def shadow_coverage(draw, size, light=shadow.LIGHT_POSITION) -> np.ndarray:
    """The pixels (top row first) that one part of the shadow scene, ``draw(ctx, light)``,
    covers alone (no depth test) under the listing's camera."""
    ctx = sp.Context(*size)
    shadow.set_up_view(ctx)
    ctx.disable(sp.DEPTH_TEST)
    ctx.clear_color(0, 0, 0, 0)
    ctx.clear(sp.COLOR_BUFFER_BIT)
    draw(ctx, np.asarray(light, dtype=float))
    return ctx.read_pixels()[..., 3] > 0


# -- the GL twin ------------------------------------------------------------------------
def require_gl():
    """The shared GL device (softpipe.gl.shared); skips the test where moderngl or an
    OpenGL context is missing, unless the environment variable CI is set: there it fails."""
    gl = pytest.importorskip("softpipe.gl")
    try:
        return gl.shared.shared_context()
    except gl.GLUnavailableError as error:
        if os.environ.get("CI"):
            pytest.fail(f"CI is set, so the GL twin's tests must run: {error}")
        pytest.skip(f"no OpenGL context here: {error}")


def ci_requires(extra: str) -> bool:
    """Whether this CI job must run the tests of ``extra``: the environment variable CI is
    set and the job installed that extra (SOFTPIPE_CI_EXTRAS, comma-separated, set by
    .ci/run; unset means every extra)."""
    if not os.environ.get("CI"):
        return False
    installed = os.environ.get("SOFTPIPE_CI_EXTRAS")
    return installed is None or bool({extra, "test"} & set(installed.split(",")))


def require_dask():
    """dask.distributed (the extra ``dask``); skips the test where it is missing, unless
    this CI job installed the extra (:func:`ci_requires`): there it fails."""
    try:
        import dask.distributed
    except ImportError as error:
        if ci_requires("dask"):
            pytest.fail(f"CI is set, so the Dask tests must run: {error}")
        pytest.skip(f"dask.distributed is not installed (pip install 'softpipe[dask]'): "
                    f"{error}")
    return dask.distributed


@pytest.fixture
def gl_twin():
    """softpipe.gl.GLContext, to draw the same calls with llvmpipe (see :func:`require_gl`)."""
    require_gl()
    from softpipe.gl import GLContext
    return GLContext


def refused(main, argv, capsys, *words) -> str:
    """Run a command line's ``main(argv)``: it must exit 2, before any work, with one
    line naming ``words``; returns that line."""
    with pytest.raises(SystemExit) as exit_:
        main(argv)
    assert exit_.value.code == 2
    message = capsys.readouterr().err.split("error: ", 1)[1]
    assert message.count("\n") == 1, message
    for word in words:
        assert word in message, message
    return message


@pytest.fixture
def no_rendering(monkeypatch):
    """A Context may not even be made: the checks come before any work."""
    def refuse(*args, **kwargs):
        raise AssertionError("a Context was made before the arguments were checked")
    monkeypatch.setattr(sp, "Context", refuse)
