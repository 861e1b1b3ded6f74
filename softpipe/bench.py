"""``python -m softpipe.bench``: frame times per stage, against llvmpipe in the same run.

The scene: a lit icosphere (GL 1.x lighting, one directional light with specular,
depth test, back-face culling) at 512x512 and 1024x768, with about 1k, 20k and 300k
triangles. For each, softpipe's median ms per frame (clear + draw) is split by
stage, and the same calls are drawn by Mesa llvmpipe through the GL twin
(:mod:`softpipe.gl`, vertex buffers resident as a GL program keeps them, timed up to
glFinish). It also measures a fresh process's first frame with an empty and with a warm
compile cache, the peak memory of a frame, and what the pixel history costs: the
mirror replay untraced and with 1, 16 and 256 traced pixels, alternating frame by frame.
Timings vary by up to ~1.6x between runs on a shared 2-core machine; ratios within one
run are steadier. Nothing here is a test.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc

import trimesh

import softpipe as sp
from softpipe.lecture import mirror

SIZES = ((512, 512), (1024, 768))
SUBDIVISIONS = (3, 5, 7)                  # 1,280, 20,480 and 327,680 triangles
STAGES = ("vertex", "clip", "setup", "raster")


def set_up_scene(ctx) -> None:
    """The benchmark's GL state: perspective camera, one white directional light."""
    ctx.clear_color(0.1, 0.1, 0.15, 1.0)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.CULL_FACE)
    ctx.enable(sp.LIGHTING)
    ctx.enable(sp.LIGHT0)
    ctx.matrix_mode(sp.PROJECTION)
    ctx.perspective(45.0, ctx.width / ctx.height, 0.1, 10.0)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    ctx.light(sp.LIGHT0, sp.POSITION, (1.0, 1.0, 1.0, 0.0))
    ctx.material(sp.FRONT, sp.SPECULAR, (1.0, 1.0, 1.0, 1.0))
    ctx.material(sp.FRONT, sp.SHININESS, 32.0)


def frame(ctx, mesh) -> None:
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.draw(mesh)


def time_softpipe(size, mesh, repeat: int) -> dict[str, float]:
    ctx = sp.Context(*size)
    set_up_scene(ctx)
    for _ in range(2):                                   # compile / warm caches
        frame(ctx, mesh)
    totals, stages = [], {name: [] for name in STAGES}
    for _ in range(repeat):
        start = time.perf_counter()
        frame(ctx, mesh)
        totals.append(time.perf_counter() - start)
        for name in STAGES:
            stages[name].append(ctx.stage_seconds[name])
    tracemalloc.start()
    frame(ctx, mesh)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    result = {name: 1e3 * statistics.median(values) for name, values in stages.items()}
    result["total"] = 1e3 * statistics.median(totals)
    result["peak_mib"] = peak / 2**20
    return result


def time_llvmpipe(size, mesh, repeat: int) -> float | None:
    """Median ms per frame drawn by llvmpipe, or None where there is no GL."""
    try:
        from softpipe.gl import GLContext
        ctx = GLContext(*size)
    except Exception:                                   # no moderngl or no EGL here
        return None
    set_up_scene(ctx)
    for _ in range(2):
        frame(ctx, mesh)
    ctx.finish()
    totals = []
    for _ in range(repeat):
        start = time.perf_counter()
        frame(ctx, mesh)
        ctx.finish()
        totals.append(time.perf_counter() - start)
    ctx.release()
    return 1e3 * statistics.median(totals)


FIRST_FRAME_SCRIPT = """
import time
start = time.perf_counter()
import trimesh
import softpipe as sp
from softpipe.bench import frame, set_up_scene
imported = time.perf_counter()
ctx = sp.Context(512, 512)
set_up_scene(ctx)
frame(ctx, trimesh.creation.icosphere(subdivisions=3))
print(imported - start, time.perf_counter() - start)
"""


def first_frames() -> dict[str, tuple[float, float, float]]:
    """(process wall time, of which imports, first frame since the script started),
    in a fresh process with an empty compile cache and then with the same cache warm."""
    results = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, SOFTPIPE_CACHE_DIR=cache, NUMBA_CACHE_DIR=cache)
        for label in ("empty cache", "warm cache"):
            start = time.perf_counter()
            out = subprocess.run([sys.executable, "-c", FIRST_FRAME_SCRIPT], env=env,
                                 check=True, capture_output=True, text=True).stdout
            wall = time.perf_counter() - start
            imported, first = (float(v) for v in out.split())
            results[label] = (wall, imported, first)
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
    times = {count: [] for count in TRACED_PIXELS}
    for _ in range(repeat):
        for count in TRACED_PIXELS:
            times[count].append(replay(count))
    return {count: 1e3 * statistics.median(values) for count, values in times.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m softpipe.bench", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=10, help="timed frames per row (>= 3)")
    parser.add_argument("--quick", action="store_true", help="skip the 300k-triangle rows")
    args = parser.parse_args(argv)
    if args.repeat < 3:
        parser.error("--repeat: at least 3 frames")
    import numba
    print(f"softpipe {sp.__version__}, numba {numba.__version__} with "
          f"{numba.get_num_threads()} threads, {os.cpu_count()} CPUs, "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY')}, LP_NUM_THREADS="
          f"{os.environ.get('LP_NUM_THREADS', 'default (CPU count)')}; median of "
          f"{args.repeat} frames after 2 warm-up frames\n")
    header = ("| size | triangles | vertex | clip | setup | raster | softpipe ms | "
              "llvmpipe ms | softpipe / llvmpipe | peak MiB |")
    print(header)
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    subdivisions = SUBDIVISIONS[:-1] if args.quick else SUBDIVISIONS
    for size in SIZES:
        for level in subdivisions:
            sphere = trimesh.creation.icosphere(subdivisions=level)
            mesh = sp.as_mesh(sphere)
            ours = time_softpipe(size, mesh, args.repeat)
            theirs = time_llvmpipe(size, mesh, args.repeat)
            ratio = f"{ours['total'] / theirs:.2f}" if theirs else "no GL"
            gl_ms = f"{theirs:.2f}" if theirs else "-"
            print(f"| {size[0]}x{size[1]} | {len(sphere.faces):,} | "
                  + " | ".join(f"{ours[name]:.2f}" for name in STAGES)
                  + f" | {ours['total']:.2f} | {gl_ms} | {ratio} | {ours['peak_mib']:.1f} |",
                  flush=True)
    print("\nPixel history (docs/teaching.md): the 640x480 mirror replay (set-up, four "
          "draws), ms:\n")
    traced = time_tracing(args.repeat)
    print("| traced pixels | " + " | ".join(str(c) if c else "none" for c in traced) + " |")
    print("|---|" + "---:|" * len(traced))
    print("| ms per frame | " + " | ".join(f"{ms:.2f}" for ms in traced.values()) + " |")
    import importlib.util
    scipy = importlib.util.find_spec("scipy") is not None
    print("\nFirst frame of a fresh process (512x512, 1,280 triangles), seconds; SciPy is "
          + ("installed, and trimesh imports it (about 0.4 s more)" if scipy else
             "not installed (trimesh imports it when it is: about 0.4 s more)") + ":\n")
    print("| compile cache | process wall time | imports (numba, trimesh, softpipe) | "
          "script start to first frame |")
    print("|---|---:|---:|---:|")
    for label, (wall, imported, first) in first_frames().items():
        print(f"| {label} | {wall:.2f} | {imported:.2f} | {first:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
