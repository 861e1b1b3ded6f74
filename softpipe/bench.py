"""``python -m softpipe.bench``: frame times per stage, against llvmpipe in the same run.

The headline rows are the lecture's programs, each drawn by softpipe and by its GLSL
twin on Mesa llvmpipe (:mod:`softpipe.gl`, vertex buffers resident as a GL program keeps
them, timed up to glFinish): reflection (C7E1v/C7E2f, 256x256 decal and 256x256 cube
map, LINEAR, R per fragment and per vertex), refraction (C7E3v/C7E4f), dispersion
(C7E5v/C7E6f per fragment) on a textured sphere, bump mapping (C8E1v/C8E2f with the
normalization cube map, specular) on a tessellated wall, and the stencil mirror and
projected shadow listings with a C7E2f sphere in the figure's place, at 512x512 and
1024x768 with about 1k, 20k, 300k and 1.3M triangles; then the lit, untextured sphere of
GL 1.x lighting. For each row: the median ms per frame (clear + draw) split by stage,
llvmpipe's, the ratio, the raster stage's ns per covered pixel, the peak traced memory
of a frame (also as a multiple of the mesh's and the framebuffer's arrays) and the
share of pixels on which the two images agree within 2/255. It also measures what
multisampling costs (the 1k and 20k rows at 1024x768 with ``--samples`` samples per
pixel, 4 by default, beside one sample, in softpipe and llvmpipe), a fresh process's
first frame with an empty and with a warm compile cache, and what the pixel history
costs. Timings vary by up to ~1.6x between runs on a shared 2-core machine;
ratios within one run are steadier. Nothing here is a test.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

import softpipe as sp
from softpipe.cli import announce_compiling, parser_for
from softpipe.lecture import mirror, shadow
from softpipe.lecture.environment import procedural_environment
from softpipe.lecture.envmaps import render_cube_map
from softpipe.pipeline.samples import SAMPLE_COUNTS
from softpipe.shapes import uv_sphere, wall
from softpipe.textures import checker_decal, normalization_cube_map
from softpipe.textures.normal_maps import normal_map_from_height

SIZES = ((512, 512), (1024, 768))
SPHERE_RINGS = (18, 72, 286, 572)
"""uv_sphere(1, r, 2 r): about 4 r^2 triangles (1.3k, 20.6k, 327k, 1.31M)."""
WALL_CELLS = (25, 101, 404, 808)
"""wall(1, c): 2 c^2 triangles (1.25k, 20.4k, 326k, 1.31M)."""
STAGES = ("vertex", "clip", "setup", "raster")
EYE = np.array([0.0, 0.0, 3.0])


def set_up_camera(ctx) -> None:
    """The benchmark's camera: 45 degrees, looking at the origin from (0, 0, 3)."""
    ctx.clear_color(0.1, 0.1, 0.15, 1.0)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.CULL_FACE)
    ctx.matrix_mode(sp.PROJECTION)
    ctx.perspective(45.0, ctx.width / ctx.height, 0.1, 10.0)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.look_at(tuple(EYE), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def set_up_scene(ctx) -> None:
    """The lit scene's GL state: the camera and one white directional light."""
    set_up_camera(ctx)
    ctx.enable(sp.LIGHTING)
    ctx.enable(sp.LIGHT0)
    ctx.light(sp.LIGHT0, sp.POSITION, (1.0, 1.0, 1.0, 0.0))
    ctx.material(sp.FRONT, sp.SPECULAR, (1.0, 1.0, 1.0, 1.0))
    ctx.material(sp.FRONT, sp.SHININESS, 32.0)


def frame(ctx, mesh) -> None:
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.draw(mesh)


@lru_cache(maxsize=1)
def _textures() -> dict:
    """The programs' textures: a 256x256 checker decal, the courtyard as a 256x256 cube
    map, a bumpy normal map and the 32x32 normalization cube map."""
    j, i = np.mgrid[0:256, 0:256] / 256.0
    height = 0.5 + 0.5 * np.sin(8 * np.pi * i) * np.sin(8 * np.pi * j)
    return {"decalMap": checker_decal(256, 8),
            "environmentMap": render_cube_map(procedural_environment, (0.0, 0.0, 0.0), 256),
            "normalMap": normal_map_from_height(height, scale=2.0),
            "normalizeCube": normalization_cube_map(32)}


def _program_draw(program: sp.Program, uniforms: dict, names: tuple[str, ...]):
    """``draw(ctx, mesh)``: the mesh drawn with ``program``, ``uniforms`` and the
    textures of :func:`_textures` called ``names``."""
    def draw(ctx, mesh) -> None:
        textures = _textures()
        ctx.draw(mesh, program, uniforms=uniforms,
                 textures={name: textures[name] for name in names})
    return draw


def _textured_draw(program: sp.Program, uniforms: dict, names: tuple[str, ...]):
    """A frame that clears and draws the mesh with the program (:func:`_program_draw`)."""
    draw_object = _program_draw(program, uniforms, names)

    def draw(ctx, mesh) -> None:
        ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
        draw_object(ctx, mesh)
    return draw


def _environment_draw(program: sp.Program, uniforms: dict, names: tuple[str, ...]):
    """A chapter 7 program's frame: the sphere at the origin seen from :data:`EYE`."""
    return _textured_draw(program, {"modelToWorld": np.eye(4), "eyePositionW": EYE,
                                    **uniforms}, names)


def _reflecting_object(eye) -> Callable:
    """C7E2f (R per fragment, the decal and the courtyard) on a mesh given in world
    space, seen from ``eye``: the textured object of the listings' rows."""
    return _program_draw(sp.programs.reflection_program(per_fragment=True),
                         {"modelToWorld": np.eye(4), "eyePositionW": np.asarray(eye, float),
                          "reflectivity": 0.6}, ("decalMap", "environmentMap"))


def _mirror_listing(draw_object: Callable) -> Callable:
    """A frame of the stencil mirror listing (:mod:`softpipe.lecture.mirror`), its figure
    drawn by ``draw_object(ctx, mesh)``."""
    def draw(ctx, mesh) -> None:
        mirror.set_up_view(ctx)
        mirror.mirror(ctx, model=mesh, figure=lambda ctx: draw_object(ctx, mesh))
    return draw


def _shadow_listing(draw_object: Callable) -> Callable:
    """A frame of the projected-shadow listing (:func:`softpipe.lecture.shadow.render_scene`),
    the lit jet drawn by ``draw_object(ctx, mesh)``, its shadow from the same mesh."""
    def draw(ctx, mesh) -> None:
        shadow.render_scene(ctx, model=mesh, figure=lambda ctx: draw_object(ctx, mesh))
    return draw


@dataclass(frozen=True)
class Scene:
    """A benchmark row's scene: how to set up the context, draw one frame, and the mesh
    for each tessellation level."""

    name: str
    set_up: Callable
    draw: Callable
    mesh: Callable[[int], sp.Mesh]
    levels: tuple[int, ...]


def _no_set_up(ctx) -> None:
    """For a frame that sets up all its state itself."""


def _sphere(rings: int) -> sp.Mesh:
    return uv_sphere(1.0, rings, 2 * rings)


def _wall(cells: int) -> sp.Mesh:
    return wall(1.0, cells)


def _placed_sphere(radius: float, centre) -> Callable[[int], sp.Mesh]:
    """Spheres of ``radius`` around ``centre`` (world space), by rings."""
    def mesh(rings: int) -> sp.Mesh:
        unit = uv_sphere(radius, rings, 2 * rings)
        return sp.Mesh(unit.positions + np.asarray(centre, float), unit.triangles,
                       normals=unit.normals, texcoords=unit.texcoords)
    return mesh


def scenes() -> list[Scene]:
    """The rows, the lecture's programs first."""
    P = sp.programs
    both = ("decalMap", "environmentMap")
    sphere: dict[str, Any] = dict(set_up=set_up_camera, mesh=_sphere, levels=SPHERE_RINGS)
    return [
        Scene("reflection, R per fragment", draw=_environment_draw(
            P.reflection_program(per_fragment=True), {"reflectivity": 0.6}, both), **sphere),
        Scene("reflection, R per vertex", draw=_environment_draw(
            P.reflection_program(), {"reflectivity": 0.6}, both), **sphere),
        Scene("refraction (Cg refract)", draw=_environment_draw(
            P.refraction_program("cg"), {"etaRatio": 1.0 / 1.5, "transmittance": 0.9}, both),
            **sphere),
        Scene("dispersion, per fragment", draw=_environment_draw(
            P.dispersion_program(per_fragment=True),
            {"etaRatio": np.array([1 / 1.45, 1 / 1.5, 1 / 1.55]), "fresnelBias": 0.05,
             "fresnelScale": 0.95, "fresnelPower": 3.0}, ("environmentMap",)), **sphere),
        Scene("bump, normalization cube map", set_up=set_up_camera, draw=_textured_draw(
            P.bump_program("cube", specular=True),
            {"lightPosition": np.array([0.6, 0.5, 0.8]), "eyePosition": EYE, "ambient": 0.1,
             "diffuseColor": np.array([0.75, 0.35, 0.25]),
             "specularColor": np.array([0.4, 0.4, 0.35]), "shininess": 24.0},
            ("normalMap", "normalizeCube")), mesh=_wall, levels=WALL_CELLS),
        Scene("mirror listing, reflecting sphere", set_up=_no_set_up,
              draw=_mirror_listing(_reflecting_object(mirror.EYE)),
              mesh=_placed_sphere(0.6, (0.0, 0.7, 0.0)), levels=SPHERE_RINGS),
        Scene("shadow listing, reflecting sphere", set_up=shadow.set_up_view,
              draw=_shadow_listing(_reflecting_object(shadow.EYE)),
              mesh=_placed_sphere(30.0, (0.0, 45.0, 0.0)), levels=SPHERE_RINGS),
        Scene("lit, untextured", set_up=set_up_scene, draw=frame, mesh=_sphere,
              levels=SPHERE_RINGS),
    ]


def time_frames(ctx, scene_draw: Callable, mesh: sp.Mesh, repeat: int) -> list[float]:
    """Seconds per frame of ``repeat`` frames after 2 warm-up frames, each up to finish()."""
    for _ in range(2):                                   # compile / warm caches
        scene_draw(ctx, mesh)
    ctx.finish()
    totals = []
    for _ in range(repeat):
        start = time.perf_counter()
        scene_draw(ctx, mesh)
        ctx.finish()
        totals.append(time.perf_counter() - start)
    return totals


def time_softpipe(size, mesh, repeat: int, scene: Scene | None = None,
                  samples: int = 1) -> dict:
    """Median ms per frame and per stage (summed over the frame's draws) of ``scene``
    (default: the lit sphere) with ``samples`` per pixel, the peak traced MiB of one frame
    and the MiB of :func:`data_bytes`, the covered pixels and the image (for the
    comparison)."""
    set_up, draw = (scene.set_up, scene.draw) if scene else (set_up_scene, frame)
    ctx = sp.Context(*size, samples=samples)
    set_up(ctx)
    stages: dict[str, list[float]] = {name: [] for name in STAGES}
    frame_stages = dict.fromkeys(STAGES, 0.0)
    device_draw = ctx.device.draw

    def draw_and_count(*args, **kwargs) -> None:     # a listing's frame has several draws
        device_draw(*args, **kwargs)
        for name in STAGES:
            frame_stages[name] += ctx.stage_seconds[name]
    ctx.device.draw = draw_and_count  # type: ignore[method-assign]  # wraps this device's draw

    def timed(ctx, mesh) -> None:
        frame_stages.update(dict.fromkeys(STAGES, 0.0))
        draw(ctx, mesh)
        for name in STAGES:
            stages[name].append(frame_stages[name])
    totals = time_frames(ctx, timed, mesh, repeat)
    tracemalloc.start()
    draw(ctx, mesh)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    result: dict[str, Any] = {name: 1e3 * statistics.median(values[2:])
                              for name, values in stages.items()}
    result["total"] = 1e3 * statistics.median(totals)
    result["peak_mib"] = peak / 2**20
    result["data_mib"] = data_bytes(mesh, ctx.device.framebuffer) / 2**20
    result["covered"] = int(np.count_nonzero(ctx.read_depth() < 1.0))     # sample 0
    result["image"] = ctx.read_pixels()
    return result


def data_bytes(mesh: sp.Mesh, framebuffer) -> int:
    """Bytes of what a frame cannot do without: the mesh's arrays (as stored) and the
    framebuffer's buffers; the bench's peak memory is reported as a multiple of it."""
    arrays = (mesh.positions, mesh.triangles, mesh.normals, mesh.texcoords, mesh.colors,
              framebuffer.color, framebuffer.depth, framebuffer.stencil)
    return sum(a.nbytes for a in arrays if a is not None)


def time_llvmpipe(size, mesh, repeat: int, scene: Scene | None = None,
                  samples: int = 1) -> dict | None:
    """Median ms per frame drawn by llvmpipe and its image, or None where there is no GL
    (or it has not that many samples)."""
    set_up, draw = (scene.set_up, scene.draw) if scene else (set_up_scene, frame)
    try:
        from softpipe.gl import GLContext
        ctx = GLContext(*size, samples=samples)
    except Exception:                                   # no moderngl, no EGL, no such MSAA
        return None
    set_up(ctx)
    totals = time_frames(ctx, draw, mesh, repeat)
    image = ctx.read_pixels()
    ctx.release()
    return {"total": 1e3 * statistics.median(totals), "image": image}


FIRST_FRAME_SCRIPT = """
import sys, time
start = time.perf_counter()
import softpipe as sp
from softpipe.cli import announce_compiling, parser_for
from softpipe.demo import DEMOS, Frame
imported = time.perf_counter()
entry = DEMOS[sys.argv[1]]
ctx = sp.Context(*entry.size)
entry.draw(ctx, Frame())
ctx.read_pixels()
print(imported - start, time.perf_counter() - start)
"""


def first_frames(names) -> dict[str, dict[str, tuple[float, float, float]]]:
    """Per demo: (process wall time, of which imports, first frame since the script
    started) in a fresh process, first with an empty compile cache (the demos run in
    order share it, so a later demo finds what an earlier one compiled) and then with
    the same cache warm."""
    results: dict[str, dict] = {name: {} for name in names}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, SOFTPIPE_CACHE_DIR=cache)
        env.pop("NUMBA_CACHE_DIR", None)
        for label in ("empty cache", "warm cache"):
            for name in names:
                start = time.perf_counter()
                out = subprocess.run([sys.executable, "-c", FIRST_FRAME_SCRIPT, name],
                                     env=env, check=True, capture_output=True,
                                     text=True).stdout
                wall = time.perf_counter() - start
                imported, first = (float(v) for v in out.split())
                results[name][label] = (wall, imported, first)
    return results


TRACED_PIXELS = (0, 1, 16, 256)


def time_tracing(repeat: int) -> dict[int, float]:
    """Median ms of the 640x480 mirror replay with each count of traced pixels (0:
    untraced), the counts interleaved frame by frame so they share the machine's load;
    the pixels are spread over the image on a grid."""
    import numpy as np


    def replay(count: int) -> float:
        ctx = sp.Context(640, 480)
        start = time.perf_counter()
        if count:
            side = int(np.ceil(np.sqrt(count)))
            xs, ys = np.meshgrid(np.linspace(20, 620, side), np.linspace(20, 460, side))
            pixels = list(zip(xs.ravel().astype(int), ys.ravel().astype(int), strict=True))
            ctx.trace_pixels(pixels[:count])
        mirror.set_up_view(ctx)
        mirror.mirror(ctx)
        return time.perf_counter() - start

    for count in TRACED_PIXELS:                          # compile the traced loops
        replay(count)
    times: dict[int, list[float]] = {count: [] for count in TRACED_PIXELS}
    for _ in range(repeat):
        for count in TRACED_PIXELS:
            times[count].append(replay(count))
    return {count: 1e3 * statistics.median(values) for count, values in times.items()}


def print_multisampling(samples: int, repeat: int) -> None:
    """The table of each scene's 1k and 20k rows at 1024x768 with ``samples`` per pixel
    against 1, in softpipe and in llvmpipe (where it has that many samples)."""
    print(f"\nMultisampling: each scene at 1024x768 with {samples} samples per pixel "
          "against 1 (median ms per frame of clears and draws; the resolve is done by the "
          "read-back, which is not timed):\n")
    n = samples
    print(f"| scene | triangles | softpipe 1 | softpipe {n} | ratio | llvmpipe 1 | "
          f"llvmpipe {n} | ratio | softpipe / llvmpipe at {n} | agree at {n} |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for scene in scenes():
        for level in scene.levels[:2]:
            mesh = scene.mesh(level)
            ours = [time_softpipe(SIZES[1], mesh, repeat, scene, count)
                    for count in (1, samples)]
            theirs = [time_llvmpipe(SIZES[1], mesh, repeat, scene, count)
                      for count in (1, samples)]
            gl = ["-"] * 5
            if theirs[0] and theirs[1]:
                close = np.abs(ours[1]["image"].astype(int) - theirs[1]["image"]).max(axis=-1)
                gl = [f"{theirs[0]['total']:.2f}", f"{theirs[1]['total']:.2f}",
                      f"{theirs[1]['total'] / theirs[0]['total']:.2f}",
                      f"{ours[1]['total'] / theirs[1]['total']:.2f}",
                      f"{100 * (close <= 2).mean():.2f} %"]
            print(f"| {scene.name} | {len(mesh.triangles):,} | {ours[0]['total']:.2f} | "
                  f"{ours[1]['total']:.2f} | {ours[1]['total'] / ours[0]['total']:.2f} | "
                  + " | ".join(gl) + " |", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = parser_for("python -m softpipe.bench", __doc__)
    parser.add_argument("--repeat", type=int, default=10, help="timed frames per row (>= 3)")
    parser.add_argument("--quick", action="store_true",
                        help="only the 1k and 20k-triangle rows, and no first-frame runs")
    parser.add_argument("--samples", type=int, choices=SAMPLE_COUNTS[1:], default=4,
                        help="samples per pixel of the multisampling table (default 4; "
                             "llvmpipe has only 4)")
    parser.add_argument("--threads", type=int, choices=(1, 2),
                        help="threads for softpipe (Numba) and llvmpipe (LP_NUM_THREADS); "
                             "default: Numba's and llvmpipe's own (the CPU count)")
    args = parser.parse_args(argv)
    if args.repeat < 3:
        parser.error("--repeat: at least 3 frames")
    import numba
    if args.threads:
        # numba.config sets its NUMBA_ names at run time, from the environment
        if args.threads > numba.config.NUMBA_NUM_THREADS:  # type: ignore[attr-defined]
            parser.error(f"--threads: this machine runs at most "
                         f"{numba.config.NUMBA_NUM_THREADS}")  # type: ignore[attr-defined]
        numba.set_num_threads(args.threads)
        os.environ["LP_NUM_THREADS"] = str(args.threads)     # read when GL starts
    announce_compiling()
    print(f"softpipe {sp.__version__}, numba {numba.__version__} with "
          f"{numba.get_num_threads()} threads, {os.cpu_count()} CPUs, "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}, LP_NUM_THREADS="
          f"{os.environ.get('LP_NUM_THREADS', 'default (CPU count)')}; median of "
          f"{args.repeat} frames after 2 warm-up frames\n")
    print("| scene | size | triangles | vertex | clip | setup | raster | softpipe ms | "
          "llvmpipe ms | softpipe / llvmpipe | raster ns / pixel | peak MiB | peak / data | "
          "agree |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for scene in scenes():
        levels = scene.levels[:2] if args.quick else scene.levels
        for size in SIZES:
            for level in levels:
                mesh = scene.mesh(level)
                ours = time_softpipe(size, mesh, args.repeat, scene)
                theirs = time_llvmpipe(size, mesh, args.repeat, scene)
                if theirs:
                    ratio = f"{ours['total'] / theirs['total']:.2f}"
                    gl_ms = f"{theirs['total']:.2f}"
                    close = np.abs(ours["image"].astype(int) - theirs["image"]).max(axis=-1) <= 2
                    agree = f"{100 * close.mean():.2f} %"
                else:
                    ratio, gl_ms, agree = "no GL", "-", "-"
                per_pixel = 1e6 * ours["raster"] / max(ours["covered"], 1)
                print(f"| {scene.name} | {size[0]}x{size[1]} | {len(mesh.triangles):,} | "
                      + " | ".join(f"{ours[name]:.2f}" for name in STAGES)
                      + f" | {ours['total']:.2f} | {gl_ms} | {ratio} | {per_pixel:.0f} | "
                      f"{ours['peak_mib']:.1f} | {ours['peak_mib'] / ours['data_mib']:.1f} | "
                      f"{agree} |", flush=True)
    print_multisampling(args.samples, args.repeat)
    print("\nPixel history (docs/teaching.md): the 640x480 mirror replay (set-up, four "
          "draws), ms:\n")
    traced = time_tracing(args.repeat)
    print("| traced pixels | " + " | ".join(str(c) if c else "none" for c in traced) + " |")
    print("|---|" + "---:|" * len(traced))
    print("| ms per frame | " + " | ".join(f"{ms:.2f}" for ms in traced.values()) + " |")
    if args.quick:
        return 0
    from softpipe.demo import DEMOS
    print("\nFirst frame of each demo in a fresh process (python -c, the demo at its own "
          "size), seconds:\n")
    print("| demo | empty cache: wall | empty cache: script start to first frame | "
          "warm cache: wall | warm: imports | warm: script start to first frame |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, times in first_frames(list(DEMOS)).items():
        cold, warm = times["empty cache"], times["warm cache"]
        print(f"| {name} | {cold[0]:.2f} | {cold[2]:.2f} | {warm[0]:.2f} | {warm[1]:.2f} | "
              f"{warm[2]:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
