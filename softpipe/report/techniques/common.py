"""What several chapters of the report share: a technique's :class:`Setup` and its
:class:`Variant` rows, the helpers every scene draws and scores with (camera state, read
back, box filter, coverage masks, the 16-against-64-rays check of a reference), and the
sphere scene of environment mapping (section 1) and refraction (sections 3b, 3c): the unit
sphere in the analytic environment, its camera, its cube map and its setup."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

import softpipe as sp
from softpipe.shapes import uv_sphere
from softpipe.textures import CubeMap, Texture2D, cube_texel_directions

from .. import references as ref
from ..metrics import image_errors

Image = np.ndarray


@dataclass(frozen=True)
class Variant:
    """One row of a technique's table: ``run()`` draws the technique's frames."""

    name: str
    run: Callable[[], list[Image]]
    note: str = ""


@dataclass
class Setup:
    """What a technique scores its variants against.

    - ``reference``: one image per frame, (H, W, 4) float, top row first
    - ``mask``: (H, W) bool, the pixels that count
    - ``variants``: the rows, in table order
    - ``shadow_masks``: for a shadow technique, a function of a frame's image (and its
      frame index) giving the shadowed pixels, and the reference's: scored by IoU
    - ``check``: the reference against a second independent computation, if one is run
    """

    reference: list[Image]
    mask: np.ndarray
    variants: list[Variant]
    shadow_masks: tuple[Callable[[Image, int], np.ndarray], list[np.ndarray]] | None = None
    check: dict[str, object] | None = None


def read_image(ctx: sp.Context) -> Image:
    return ctx.read_pixels_float().astype(np.float64)


def downsample(image: Image, k: int) -> Image:
    """The mean of each k x k block: a supersampled render box-filtered to its size."""
    h, w = image.shape[0] // k, image.shape[1] // k
    return image.reshape(h, k, w, k, -1).mean(axis=(1, 3))


def camera_state(ctx: sp.Context, camera: ref.Camera, near: float, far: float) -> None:
    """gluPerspective and gluLookAt of ``camera`` on a fresh context."""
    ctx.matrix_mode(sp.PROJECTION)
    ctx.load_identity()
    ctx.perspective(camera.fovy, ctx.width / ctx.height, near, far)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.load_identity()
    ctx.look_at(camera.eye, camera.center, camera.up)


def coverage_mask(reference: Image) -> np.ndarray:
    """The pixels any of the reference's rays hit (alpha > 0)."""
    return reference[..., 3] > 0.0


def covered_wholly(reference: Image) -> np.ndarray:
    """The pixels all of the reference's rays hit (alpha 1): the object's outline, whose
    anti-aliasing no variant here attempts, is left out."""
    return reference[..., 3] >= 1.0


def reference_check(reference: Callable[[int], Image], bound: float) -> dict[str, object]:
    """A reference (a function of rays per pixel side) at 16 rays per pixel against the
    same at 64: RMSE and max difference over every pixel either touches."""
    usual, denser = reference(ref.DEFAULT_SAMPLES), reference(2 * ref.DEFAULT_SAMPLES)
    errors = image_errors(usual, denser, coverage_mask(usual) | coverage_mask(denser))
    return {"method": "16 against 64 rays per pixel", "rmse": errors["rmse"],
            "max_error": errors["max_error"], "bound_rmse": bound}


# -- environment maps of the analytic environment ---------------------------------------
def environment_rgb(directions: np.ndarray) -> np.ndarray:
    """The analytic environment along ``directions``, float32 RGB (a map's texels)."""
    return ref.environment(directions).astype(np.float32)


@lru_cache(maxsize=16)
def cube_map(size: int, seamless: bool = True) -> CubeMap:
    """The report's environment as a cube map: each texel the environment along its
    centre's direction (point-sampled), LINEAR."""
    return CubeMap(environment_rgb(cube_texel_directions(size)), seamless=seamless)


@lru_cache(maxsize=1)
def white_texture() -> Texture2D:
    return Texture2D(np.ones((1, 1, 3), np.float32), min_filter=sp.NEAREST,
                     mag_filter=sp.NEAREST)


# -- the sphere scenes (sections 1 and 3b, 3c) ----------------------------------------
def sphere_camera(size: tuple[int, int]) -> ref.Camera:
    return ref.Camera((0.0, 0.4, 3.2), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 40.0, *size)


@lru_cache(maxsize=4)
def _sphere_mesh(rings: int) -> sp.Mesh:
    return uv_sphere(1.0, rings, 2 * rings)


def sphere_run(size, program, textures, uniforms, rings=48, k=1,
               samples=1) -> Callable[[], list[Image]]:
    """A frame of the unit sphere drawn with ``program`` at ``k`` x the size, box-filtered,
    into a framebuffer of ``samples`` samples per pixel (resolved by the read-back)."""
    camera = sphere_camera(size)
    mesh = _sphere_mesh(rings)
    ctx = sp.Context(size[0] * k, size[1] * k, samples=samples)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.CULL_FACE)
    camera_state(ctx, camera, 0.5, 10.0)
    f, s, u = camera.basis()
    uniforms = {"modelToWorld": np.eye(4), "eyePositionW": np.array(camera.eye),
                "sphereMapBasis": np.stack([s, u, -f]), **uniforms}

    def run():
        ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
        ctx.draw(mesh, program, uniforms=uniforms, textures=textures)
        image = read_image(ctx)
        return [downsample(image, k) if k > 1 else image]
    return run


def sphere_setup(reference: Image, variants, check=None, edges=False) -> Setup:
    """The sphere's ``reference``; scored on the pixels it covers wholly, or with ``edges``
    on every pixel it touches (the silhouette's anti-aliasing counts)."""
    mask = coverage_mask(reference) if edges else covered_wholly(reference)
    return Setup([reference], mask, variants, check=check)
