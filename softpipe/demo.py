"""``python -m softpipe.demo NAME``: render a demo scene to a PNG, or to an animation
(GIF, WebP, APNG or MP4, by the extension of ``--out``).

    python -m softpipe.demo list
    python -m softpipe.demo mirror --size 640x480 --out mirror.png --buffers
    python -m softpipe.demo shadow --frames 24          # shadow.gif: the light circles
    python -m softpipe.demo dispersion --frames 36 --out glass.webp   # exact colours
    python -m softpipe.demo mirror --mesh bunny.ply     # any mesh trimesh loads
    python -m softpipe.demo mirror --samples 4          # multisampled (anti-aliased)

A demo is one function ``draw(ctx, frame)`` registered with ``@demo(name, description)``:
it draws one frame of its scene into ``ctx`` (a Context on any device: softpipe's, or
the GL device), with ``frame.model`` (the loaded ``--mesh``, or None for its own model) at
the animation time ``frame.phase`` in [0, 1). See docs/demos.md.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterator
from contextlib import ExitStack
from dataclasses import dataclass
from functools import lru_cache, partial
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

import softpipe as sp
from softpipe.animation import WRITERS, missing
from softpipe.cli import (
    MAX_FRAMES,
    Progress,
    announce_compiling,
    check_output,
    load_model,
    parse_frames,
    parse_size,
    parser_for,
    replaced_at_end,
)
from softpipe.lecture import mirror, procedural_environment, render_cube_map, shadow
from softpipe.pipeline.framebuffer import framebuffer_bytes, physical_memory
from softpipe.pipeline.samples import SAMPLE_COUNTS
from softpipe.shapes import checkered_floor, uv_sphere, wall
from softpipe.teaching import depth_image, stencil_image
from softpipe.textures import (
    CubeMap,
    Texture2D,
    checker_decal,
    cube_to_latlong,
    cube_to_sphere_map,
    normalization_cube_map,
)
from softpipe.textures.normal_maps import normal_map_from_height
from softpipe.transforms import rotation
from softpipe.validation import integer, positive_finite

if TYPE_CHECKING:
    import trimesh


@dataclass(frozen=True)
class Frame:
    """What one frame of a demo draws: ``model`` (the ``--mesh`` as loaded, or None for
    the demo's own) at ``phase`` in [0, 1), the fraction of the animation gone by (0
    for a still image)."""

    model: trimesh.Trimesh | trimesh.Scene | None = None
    phase: float = 0.0


@dataclass(frozen=True)
class Demo:
    """A registered demo: the line ``list`` prints, the function drawing one frame, the
    image size it is drawn at unless ``--size`` says otherwise and, for a demo that
    cannot draw a ``--mesh``, why not (``--mesh`` is then refused)."""

    description: str
    draw: Callable[[sp.Context, Frame], None]
    size: tuple[int, int] = (640, 480)
    no_mesh: str | None = None


DEMOS: dict[str, Demo] = {}


def demo(name: str, description: str, size: tuple[int, int] = (640, 480),
         no_mesh: str | None = None):
    """Register ``draw(ctx, frame)`` as ``python -m softpipe.demo NAME`` (a decorator);
    ``no_mesh`` says why the demo cannot draw a ``--mesh``, for one that cannot."""
    if not isinstance(name, str) or not name.isidentifier() or name == "list" or name in DEMOS:
        raise ValueError(f"name: expected a new demo name other than 'list', got {name!r}")
    if not isinstance(description, str) or not description:
        raise TypeError(f"description: expected the line `list` prints, got {description!r}")
    size = (integer("size", size[0], minimum=1), integer("size", size[1], minimum=1))
    if no_mesh is not None and (not isinstance(no_mesh, str) or not no_mesh):
        raise TypeError(f"no_mesh: expected why --mesh cannot be drawn, got {no_mesh!r}")

    def register(draw: Callable[[sp.Context, Frame], None]):
        DEMOS[name] = Demo(description, draw, size, no_mesh)
        return draw
    return register


def place(model: trimesh.Trimesh | trimesh.Scene, size: float, centre=(0.0, 0.0, 0.0),
          bottom: float | None = None, rgb=(0.75, 0.78, 0.85)) -> sp.Mesh:
    """A copy of ``model`` scaled so its largest extent is ``size``, its bounding box
    centred on ``centre`` (or, with ``bottom``, standing on y = bottom); a mesh without
    vertex colours gets the colour ``rgb``. Every frame of an animation asks for the same
    placement of the same ``--mesh``: it is made once (for the latest model only)."""
    size = positive_finite("size", size)
    key = (size, tuple(centre), bottom, tuple(rgb))
    placed = _PLACED.get(key)
    if placed is not None and placed[0] is model:
        return placed[1]
    if any(kept is not model for kept, _ in _PLACED.values()):
        _PLACED.clear()
    mesh = _placed(model, size, centre, bottom, rgb)
    _PLACED[key] = (model, mesh)
    return mesh


_PLACED: dict[tuple, tuple[trimesh.Trimesh | trimesh.Scene, sp.Mesh]] = {}

CREASE_ANGLE = 60.0
"""Degrees: a placed model's edges sharper than this are shaded as edges (a box shows
flat faces); smoother ones, such as a scanned or subdivided surface's, stay smooth."""


def _placed(model: trimesh.Trimesh | trimesh.Scene, size: float, centre,
            bottom: float | None, rgb) -> sp.Mesh:
    """:func:`place` without the memo. The model is converted first (normals split at
    :data:`CREASE_ANGLE`) and its positions moved in NumPy: a trimesh copy would convert
    face colours to vertex colours, which needs SciPy."""
    try:
        mesh = sp.as_mesh(model, crease_angle=CREASE_ANGLE)
    except ValueError as error:
        raise ValueError(f"model: {error}") from None
    # An exact power of two first brings every coordinate into [-1, 1], so the extents
    # and the centre below cannot overflow (1e308 - -1e308 would).
    positions = mesh.positions[:, :3].astype(np.float64)
    positions = np.ldexp(positions, -np.frexp(np.abs(positions).max())[1])
    low, high = positions.min(axis=0), positions.max(axis=0)
    positions = (positions - (low + high) / 2) * (size / max((high - low).max(), 1e-12))
    offset = np.array(centre, dtype=float)
    if bottom is not None:
        offset[1] = bottom - positions[:, 1].min()
    colors = mesh.colors if mesh.colors is not None else np.tile(rgb, (len(positions), 1))
    return sp.Mesh(positions + offset, mesh.triangles, normals=mesh.normals,
                   texcoords=mesh.texcoords, colors=colors)


def turned(mesh: sp.Mesh, degrees: float) -> sp.Mesh:
    """``mesh`` turned by ``degrees`` about the y axis (positions and normals)."""
    if degrees == 0.0:
        return mesh
    turn = rotation(degrees, 0.0, 1.0, 0.0)[:3, :3]
    normals = None if mesh.normals is None else mesh.normals @ turn.T
    return sp.Mesh(mesh.positions[:, :3] @ turn.T, mesh.triangles, normals=normals,
                   texcoords=mesh.texcoords, colors=mesh.colors)


# -- the demos --------------------------------------------------------------------------

def look(ctx: sp.Context, eye, target, fovy: float, far: float,
         aspect: float | None = None) -> None:
    """gluPerspective(fovy, aspect, 0.1, far) and gluLookAt(eye, target, +y), both
    matrices loaded afresh; ``aspect`` defaults to the whole image's."""
    ctx.matrix_mode(sp.PROJECTION)
    ctx.load_identity()
    ctx.perspective(fovy, aspect or ctx.width / ctx.height, 0.1, far)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.load_identity()
    ctx.look_at(eye, target, (0.0, 1.0, 0.0))


LIT_BLUE = (0.25, 0.45, 0.85)
"""The lit model's ambient and diffuse colour where the mesh has no colours of its own."""


@demo("lit", "a model lit by two fixed-function lights over a checkered floor; turns")
def _lit_scene(ctx: sp.Context, frame: Frame) -> None:
    """A model lit by two GL 1.x lights above a checkered floor, fixed-function."""
    model = _torus() if frame.model is None else place(frame.model, 1.2, rgb=LIT_BLUE)
    ctx.clear_color(0.08, 0.09, 0.12, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.CULL_FACE)
    look(ctx, (2.2, 1.6, 3.4), (0.0, 0.1, 0.0), 40.0, 50.0)

    ctx.draw(checkered_floor(8, 2.5))                             # unlit, vertex colours

    ctx.enable(sp.LIGHTING)
    ctx.enable(sp.LIGHT0)
    ctx.enable(sp.LIGHT1)
    ctx.enable(sp.NORMALIZE)
    ctx.light(sp.LIGHT0, sp.POSITION, (0.4, 1.0, 0.6, 0.0))          # directional key light
    ctx.light(sp.LIGHT1, sp.POSITION, (-2.0, 1.5, 1.0, 1.0))         # warm positional fill
    ctx.light(sp.LIGHT1, sp.DIFFUSE, (0.6, 0.4, 0.2, 1.0))
    ctx.light(sp.LIGHT1, sp.QUADRATIC_ATTENUATION, 0.1)
    ctx.enable(sp.COLOR_MATERIAL)            # the --mesh's own colours, else LIT_BLUE
    ctx.color(*LIT_BLUE)
    ctx.material(sp.FRONT_AND_BACK, sp.SPECULAR, (0.9, 0.9, 0.9, 1.0))
    ctx.material(sp.FRONT_AND_BACK, sp.SHININESS, 40.0)
    ctx.push_matrix()
    ctx.translate(0.0, 0.7, 0.0)
    ctx.rotate(360.0 * frame.phase, 0.0, 1.0, 0.0)
    ctx.draw(model)
    ctx.pop_matrix()


@lru_cache(maxsize=1)
def _torus() -> sp.Mesh:
    import trimesh  # here, not at import: 0.1 s of every start
    return sp.as_mesh(trimesh.creation.torus(major_radius=0.55, minor_radius=0.22,
                                             major_sections=96, minor_sections=48))


@demo("mirror", "the lecture's stencil-buffer planar mirror (softpipe.lecture.mirror); turns")
def _mirror(ctx: sp.Context, frame: Frame) -> None:
    """The planar-mirror replay (section 3a), the figure turning about its axis."""
    figure = mirror.ninja_mesh() if frame.model is None else place(frame.model, 1.6,
                                                                   bottom=0.05)
    mirror.set_up_view(ctx)
    mirror.mirror(ctx, model=turned(figure, 360.0 * frame.phase))


@demo("shadow", "the projected shadow (softpipe.lecture.shadow): left the listing's order, "
      "right the text's, stencil-clipped; the light circles", size=(960, 400))
def _shadow(ctx: sp.Context, frame: Frame) -> None:
    """The projected-shadow replay (section 4) side by side: the listing's RenderScene,
    whose shadow paints over the jet, and the text's order with the shadow clipped to
    the ground and darkening once; the light circles the vertical axis."""
    jet = None if frame.model is None else place(frame.model, 90.0,
                                                 centre=(0.0, shadow.JET_HEIGHT, 0.0))
    light = rotation(360.0 * frame.phase, 0.0, 1.0, 0.0) @ shadow.LIGHT_POSITION

    def view(scene, aspect: float) -> None:
        shadow.set_up_view(ctx, eye=SHADOW_EYE, aspect=aspect)
        scene(ctx, light, jet)
    side_by_side(ctx, partial(view, shadow.render_scene),
                 partial(view, shadow.render_scene_done_right))


def side_by_side(ctx: sp.Context, left: Callable[[float], None],
                 right: Callable[[float], None]) -> None:
    """``left(aspect)`` drawn into the image's left half and ``right(aspect)`` into its
    right half, each half the viewport and the scissor box in turn and ``aspect`` its
    width / height; the whole image is the viewport again after. An image 1 pixel wide
    has no left half: only ``right`` is drawn."""
    half = ctx.width // 2
    ctx.enable(sp.SCISSOR_TEST)
    for x, width, draw in ((0, half, left), (half, ctx.width - half, right)):
        if width == 0:
            continue
        ctx.viewport(x, 0, width, ctx.height)
        ctx.scissor(x, 0, width, ctx.height)
        draw(width / ctx.height)
    ctx.disable(sp.SCISSOR_TEST)
    ctx.viewport(0, 0, ctx.width, ctx.height)


SHADOW_EYE = (-160.0, 200.0, 120.0)
"""The shadow demo's camera, on the light's side: the shadow lies behind the jet on
screen, so the listing's order paints it over the jet's wing and body."""



# -- the lecture's programs (softpipe.programs, each with its GLSL half for the GL device) -

@lru_cache(maxsize=1)
def _courtyard() -> CubeMap:
    """The procedural courtyard as a cube map seen from the origin (128 x 128 faces)."""
    return render_cube_map(procedural_environment, (0.0, 0.0, 0.0), 128)


@lru_cache(maxsize=1)
def _ball() -> sp.Mesh:
    return uv_sphere(0.9, 48, 96)


@lru_cache(maxsize=1)
def _coarse_ball() -> sp.Mesh:
    """Big triangles, so the lat-long seam's wrong ones are easy to see."""
    return uv_sphere(0.9, 12, 24)


def _environment_view(ctx: sp.Context, frame: Frame, aspect: float | None = None,
                      eye=(0.0, 0.35, 3.0)) -> np.ndarray:
    """The courtyard drawn around the origin from ``eye`` circling the y axis with the
    phase (``aspect``: the viewport's, default the whole image's); returns the eye
    position in world space."""
    eye = rotation(360.0 * frame.phase, 0.0, 1.0, 0.0)[:3, :3] @ np.array(eye)
    look(ctx, eye, (0.0, 0.0, 0.0), 45.0, 100.0, aspect)
    procedural_environment(ctx)                           # clears, depth test on
    return eye


def _model(frame: Frame, default: Callable[[], sp.Mesh]) -> sp.Mesh:
    """The demo's model or the ``--mesh``; one without texture coordinates gets (0, 0)
    at every vertex (GL's current texture coordinate, given explicitly so that the GL
    twin's shaders find the attribute)."""
    mesh = default() if frame.model is None else place(frame.model, 1.8)
    if mesh.texcoords is not None:
        return mesh
    return sp.Mesh(mesh.positions, mesh.triangles, normals=mesh.normals,
                   texcoords=np.zeros((len(mesh.positions), 2)), colors=mesh.colors)


def _environment_mapped(ctx: sp.Context, frame: Frame, program, uniforms: dict,
                        textures: dict, default: Callable[[], sp.Mesh] = _torus,
                        aspect: float | None = None) -> None:
    """The model at the origin drawn with a chapter 7 program in the courtyard."""
    eye = _environment_view(ctx, frame, aspect)
    ctx.draw(_model(frame, default), program,
             uniforms={"modelToWorld": np.eye(4), "eyePositionW": eye, **uniforms},
             textures=textures)


@demo("envmap", "cube-map reflection (C7E1v/C7E2f, R per fragment) in a courtyard; "
      "the camera circles")
def _envmap(ctx: sp.Context, frame: Frame) -> None:
    """A gold-tinted mirror torus: lerp(decal, texCUBE(env, R), 0.8) (slide 1b); the
    torus has no texture coordinates, so its decal is one colour."""
    _environment_mapped(ctx, frame, sp.programs.reflection_program(per_fragment=True),
                        {"reflectivity": 0.8},
                        {"decalMap": _gold(), "environmentMap": _courtyard()})


@lru_cache(maxsize=1)
def _gold() -> Texture2D:
    """A one-texel decal: the torus's tint."""
    return checker_decal(1, 1, colors=((0.9, 0.7, 0.2), (0.9, 0.7, 0.2)))


@lru_cache(maxsize=1)
def _latlong_map() -> Texture2D:
    return cube_to_latlong(_courtyard(), 512, 256)


@demo("latlong", "Blinn-Newell lat-long reflection: left (u, v) per vertex (wrong across "
      "the seam), right per fragment", size=(960, 480))
def _latlong(ctx: sp.Context, frame: Frame) -> None:
    """Two views of one mirror ball (slide 1a): the map's indices interpolated per
    vertex break where a triangle's vertices map across u = 0; per fragment they do not."""
    def view(variant: dict, aspect: float) -> None:
        _environment_mapped(ctx, frame, sp.programs.reflection_program("latlong", **variant),
                            {"reflectivity": 1.0},
                            {"decalMap": checker_decal(8, 2), "environmentMap": _latlong_map()},
                            default=_coarse_ball, aspect=aspect)
    side_by_side(ctx, partial(view, {"vertex_indices": True}),
                 partial(view, {"per_fragment": True}))


@demo("spheremap", "sphere-map reflection: the map remade for each view from the cube map "
      "(view-dependent); the camera circles")
def _spheremap(ctx: sp.Context, frame: Frame) -> None:
    """R in the sphere map's basis (h, u, f) = the view's (slide 1c); the map is
    made again for every frame's view, as the slide says it must be."""
    eye = _environment_view(ctx, frame)
    basis = ctx.get_matrix(sp.MODELVIEW)[:3, :3]
    sphere_map = cube_to_sphere_map(_courtyard(), 256, basis=basis)
    ctx.draw(_model(frame, _ball), sp.programs.reflection_program("spheremap",
                                                                     per_fragment=True),
             uniforms={"modelToWorld": np.eye(4), "eyePositionW": eye, "reflectivity": 1.0,
                       "sphereMapBasis": basis},
             textures={"decalMap": checker_decal(8, 2), "environmentMap": sphere_map})


@demo("refraction", "refraction through the first surface (C7E3v/C7E4f, Cg refract, "
      "eta 1/1.5); the camera circles")
def _refraction(ctx: sp.Context, frame: Frame) -> None:
    """lerp(decal, texCUBE(env, refract(I, N, 1/1.5)), 0.9) (slide 3b)."""
    _environment_mapped(ctx, frame, sp.programs.refraction_program("cg"),
                        {"etaRatio": 1.0 / 1.5, "transmittance": 0.9},
                        {"decalMap": checker_decal(64, 8), "environmentMap": _courtyard()},
                        default=_ball)


DISPERSION_ETAS = (1.0 / 1.45, 1.0 / 1.50, 1.0 / 1.55)
"""n_air / n_glass for red, green, blue, physically ordered (blue bends more) and
exaggerated about ten times over real glass so the fringes show."""


@demo("dispersion", "Fresnel reflection and chromatic dispersion (C7E5v/C7E6f, per "
      "fragment); the camera circles")
def _dispersion(ctx: sp.Context, frame: Frame) -> None:
    """lerp(refracted (one lookup per channel), reflected, empirical Fresnel) (slide 3c)."""
    _environment_mapped(ctx, frame, sp.programs.dispersion_program(per_fragment=True),
                        {"etaRatio": np.array(DISPERSION_ETAS), "fresnelBias": 0.05,
                         "fresnelScale": 0.95, "fresnelPower": 3.0},
                        {"environmentMap": _courtyard()}, default=_ball)


@lru_cache(maxsize=1)
def _bricks() -> Texture2D:
    """A height field of bricks (mortar lines 0, bricks 1, bevelled) as a normal map."""
    j, i = np.mgrid[0:256, 0:256] / 256.0
    rows = j * 8.0
    columns = i * 4.0 + 0.5 * (np.floor(rows) % 2)
    bevel = np.minimum(np.abs(rows - np.round(rows)), np.abs(columns - np.round(columns)) / 2)
    return normal_map_from_height(np.clip(bevel * 12.0, 0.0, 1.0), scale=3.0)


@demo("bump", "a bump-mapped brick wall (C8E1v/C8E2f, normalization cube map, diffuse + "
      "specular); the light circles",
      no_mesh="its program needs the flat wall's tangent space, which a mesh has not")
def _bump(ctx: sp.Context, frame: Frame) -> None:
    """A brick height field's normal map lit per fragment (section 2); the light, a
    small yellow sphere, circles in front of the wall."""
    angle = 2.0 * np.pi * frame.phase
    light = np.array([0.9 * np.cos(angle), 0.9 * np.sin(angle), 0.6])
    eye = np.array([0.0, 0.0, 2.6])
    ctx.clear_color(0.05, 0.05, 0.07, 1.0)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.enable(sp.DEPTH_TEST)
    look(ctx, eye, (0.0, 0.0, 0.0), 45.0, 20.0)
    ctx.draw(wall(1.0), sp.programs.bump_program("cube", specular=True),
             uniforms={"lightPosition": light, "eyePosition": eye, "ambient": 0.1,
                       "diffuseColor": np.array([0.75, 0.35, 0.25]),
                       "specularColor": np.array([0.4, 0.4, 0.35]), "shininess": 24.0},
             textures={"normalMap": _bricks(), "normalizeCube": normalization_cube_map(32)})
    ctx.color(1.0, 0.9, 0.1)
    ctx.push_matrix()
    ctx.translate(*light)
    ctx.draw(_light_marker())
    ctx.pop_matrix()


@lru_cache(maxsize=1)
def _light_marker() -> sp.Mesh:
    return uv_sphere(0.04, 8, 16)


# -- the command line -------------------------------------------------------------------

MAX_ANIMATION_PIXELS = 2**30
"""The most pixels ``--frames`` may draw in all, frames x width x height: 4 frames of
16384 x 16384, 360 of 1726 x 1726. Drawing and encoding ran at 5 to 9 million pixels a
second on 2 cores (docs/demos.md), so that is 2 to 4 minutes and a GIF of 50 to 120 MB;
360 frames of 16384 x 16384 (97 G pixels) would take about 4 hours."""
_PIXELS_BOUND = f"2^{MAX_ANIMATION_PIXELS.bit_length() - 1}"

FRAME_BYTES_PER_PIXEL = {False: 24, True: 48}
"""What a frame needs per pixel beyond its framebuffer, without and with ``--buffers``:
the draw's working arrays, the read-back image, its RGB copy and Pillow's while it is
encoded (with ``--buffers``, also the float64 steps of the depth picture). Peaks
measured at 2048 x 2048 and 4096 x 4096 (lit, mirror, envmap, bump): up to 20 and 44."""

MAX_MESH_COORDINATE = 1e10
"""The largest |coordinate| of a ``--mesh``. trimesh merges a loaded mesh's vertices on
a 1e-8 grid counted in 64-bit integers, which holds |x| < 2^63 * 1e-8 = 9.2e10: beyond,
distinct vertices are merged into one without a word (and at 1e308 the sizes
overflow)."""


STILL_SUFFIXES = (".png", ".jpg", ".jpeg")
"""The image files ``--out`` may name without ``--frames`` (imageio writes them)."""

FRAME_MS = 80
"""How long each frame of an animation shows (12.5 frames a second)."""


def main(argv: list[str] | None = None) -> int:
    parser = parser_for("python -m softpipe.demo", __doc__)
    parser.add_argument("name", choices=[*DEMOS, "list"], help="the demo to render, or list")
    parser.add_argument("--size", type=parse_size, help="WIDTHxHEIGHT (default: the demo's)")
    parser.add_argument("--out", type=Path,
                        help="image path, .png or .jpg (default: NAME.png, or NAME.gif with "
                             "--frames, here); with --frames .gif, .webp (lossless), .apng "
                             "or .mp4 (H.264, needs the extra mp4: pip install "
                             "'softpipe[mp4]')")
    parser.add_argument("--mesh", type=Path,
                        help=f"a mesh file to use instead of the default model (coordinates "
                             f"within +-{MAX_MESH_COORDINATE:g}); not for bump")
    parser.add_argument("--frames", type=parse_frames,
                        help=f"write an animation of this many frames (1..{MAX_FRAMES}, "
                             f"and frames x width x height at most {_PIXELS_BOUND})")
    parser.add_argument("--samples", type=int, choices=SAMPLE_COUNTS, default=1,
                        help="samples per pixel: 4 anti-aliases the edges as a GPU's 4x "
                             "multisampling does (default 1); a frame's memory grows with "
                             "them and must fit in this machine's")
    parser.add_argument("--buffers", action="store_true",
                        help="also write the depth buffer (grey) and the stencil buffer "
                             "(palette colours) next to the image, as NAME-depth, NAME-stencil")
    parser.add_argument("--quiet", action="store_true",
                        help="no compiling notice and no progress bar on stderr")
    args = parser.parse_args(argv)
    if args.name == "list":
        for name, entry in DEMOS.items():
            print(f"{name:12s} {entry.description}")
        return 0
    chosen = DEMOS[args.name]
    if args.mesh is not None and chosen.no_mesh:
        parser.error(f"--mesh: the {args.name} demo cannot draw a mesh: {chosen.no_mesh}")
    width, height = args.size or chosen.size
    paths = _output_paths(parser, args.out, args.name, args.frames, args.buffers,
                          (width, height))
    count = args.frames or 1
    _check_resources(parser, width, height, count, args.samples, args.buffers)
    model = None if args.mesh is None else _model_of(parser, args.mesh)
    announce_compiling(args.quiet)
    _render(chosen, model, (width, height), args.samples, args.frames, paths, args.quiet)
    for path in paths:
        print(path.resolve())
    return 0


def _output_paths(parser: argparse.ArgumentParser, out: Path | None, name: str,
                  frames: int | None, buffers: bool, size: tuple[int, int]) -> list[Path]:
    """The files to write (the image, then with ``buffers`` its depth and stencil
    pictures), each checked before any work (:func:`softpipe.cli.check_output`): exit 2
    for a name without a known extension, a folder, a folder that is missing or cannot
    be written, a format whose writer is not installed, an MP4 of an odd size."""
    out = out or Path(f"{name}.{'gif' if frames else 'png'}")
    suffixes = tuple(WRITERS) if frames else STILL_SUFFIXES
    names = ("", "-depth", "-stencil") if buffers else ("",)
    paths = [out.with_name(f"{out.stem}{extra}{out.suffix}") for extra in names]
    for path in paths:
        check_output(parser, "--out", path, suffixes)
    suffix = out.suffix.lower()
    if frames and missing(suffix):
        parser.error(f"--out {out}: {missing(suffix)}")
    if frames and suffix == ".mp4" and (size[0] % 2 or size[1] % 2):
        parser.error(f"--size: MP4 needs an even width and height, got {size[0]}x{size[1]}")
    return paths


def _check_resources(parser: argparse.ArgumentParser, width: int, height: int, count: int,
                     samples: int, buffers: bool) -> None:
    """Exit 2 before any work if ``count`` frames would draw more than
    :data:`MAX_ANIMATION_PIXELS` or one frame would not fit in this machine's memory."""
    if count * width * height > MAX_ANIMATION_PIXELS:
        parser.error(f"--frames {count} of {width}x{height} would draw "
                     f"{count * width * height:,} pixels; at most {_PIXELS_BOUND} in all")
    needed = (framebuffer_bytes(width, height, False, samples)
              + width * height * FRAME_BYTES_PER_PIXEL[buffers])
    memory = physical_memory()
    if memory is not None and needed > memory:
        parser.error(f"--size, --samples: a {width}x{height} frame of {samples} sample(s) "
                     f"needs about {needed / 2**30:.1f} GiB; this machine has "
                     f"{memory / 2**30:.1f} GiB")


def _render(chosen: Demo, model: trimesh.Trimesh | trimesh.Scene | None,
            size: tuple[int, int], samples: int, frames: int | None, paths: list[Path],
            quiet: bool = False) -> None:
    """Draw the demo into ``paths`` (the image, then with three paths its depth and
    stencil pictures): one image each, or with ``frames`` animations written as the
    frames are drawn (:data:`softpipe.animation.WRITERS`, by extension), with a progress
    bar. Each file appears whole at the end or, if anything fails, not at all."""
    import imageio.v3 as iio
    with ExitStack() as stack:
        files = [stack.enter_context(replaced_at_end(path)) for path in paths]
        writers = [stack.enter_context(WRITERS[path.suffix.lower()](file, FRAME_MS))
                   for path, file in zip(paths, files, strict=True)] if frames else []
        progress = Progress(frames or 1, quiet=quiet or not frames)
        for k in range(frames or 1):
            ctx = sp.Context(*size, samples=samples)
            chosen.draw(ctx, Frame(model, k / (frames or 1)))
            for index, image in enumerate(_images(ctx, len(paths) > 1)):
                if frames:
                    writers[index].append(image)
                else:
                    iio.imwrite(files[index], image)
            del ctx, image              # before the next frame's Context: one at a time
            progress.show(k + 1, "frames")
        progress.close()


def _model_of(parser: argparse.ArgumentParser, path: Path) -> trimesh.Trimesh | trimesh.Scene:
    """The ``--mesh`` loaded, or exit 2 saying why it cannot be used."""
    with np.errstate(over="ignore", invalid="ignore"):   # trimesh on huge coordinates
        try:
            model = load_model(path)
        except ValueError as error:
            parser.exit(2, f"{parser.prog}: error: {error}\n")
    largest = float(np.abs(model.bounds).max())
    if not largest <= MAX_MESH_COORDINATE:
        parser.error(f"--mesh {path}: coordinates reach {largest:g}; at most "
                     f"+-{MAX_MESH_COORDINATE:g} load as they are (trimesh merges vertices "
                     f"on a 1e-8 grid of 64-bit integers)")
    return model


def _images(ctx: sp.Context, buffers: bool) -> Iterator[np.ndarray]:
    """The frame's pictures as (H, W, 3) uint8: the colour buffer and, with ``buffers``,
    the depth and stencil buffers; made one after the other, as they are written."""
    yield ctx.read_pixels()[..., :3]
    if buffers:
        yield depth_image(ctx.read_depth())
        yield stencil_image(ctx.read_stencil())


if __name__ == "__main__":
    sys.exit(main())
