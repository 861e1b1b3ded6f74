"""``python -m softpipe.report [TECHNIQUE ...] [--size WxH] [--repeat N] [--out DIR]
[--workers N | --scheduler ADDRESS]``:
error against run time for every technique of the lecture, against independent
references (docs/report.md).

For each technique (all by default; ``--list`` names them) its variants are drawn on a
fixed scene; each row gives the median time per frame of ``--repeat`` runs after one
warm-up run (and their spread), the compile time apart, RMSE, PSNR, max error and the
share of pixels off by more than 1/255 against the reference, and whether the variant is
on the Pareto front. Writes DIR/report.md, report.csv, report.json, one
error-against-time plot per technique (with matplotlib, the extra ``plot``) and the
reference images. ``--workers`` runs the techniques in local processes, ``--scheduler``
on a Dask cluster: the scores are the same, the timings then share the machines'
cores (best with one worker).
"""

from __future__ import annotations

import datetime
import functools
import os
import platform
import sys
import time
from pathlib import Path
from typing import Any

from ..cli import Progress, announce_compiling, check_folder, parse_size, parser_for
from ..parallel import Executor, add_executor_arguments, executor_from_args
from . import output
from .measure import MAX_REPEAT, MIN_REPEAT
from .runner import run_technique
from .techniques import TECHNIQUES

MIN_SIDE = 64
"""The smallest image side the report scores: below it the pixels to score run out (at
1 x 1 none, and 55 of 73 rows scored RMSE 0, PSNR inf; at 4 x 4 a handful) and the
variants' order is the image's size, not the technique's (measured against 256 x 256:
at 32 x 32 85 % of variant pairs in the same order, at 64 x 64 91 %, every technique
but the two that compare texture resolutions with the pixel's, baking and
envmap-resolution, in their 256 order). The references' second computations are
checked from 64 x 64 up."""


def _machine() -> dict[str, object]:
    import numba
    import numpy
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as info:
            model = next(line.split(":", 1)[1].strip() for line in info
                         if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return {"cpu": model, "cores": os.cpu_count(), "numba_threads": numba.get_num_threads(),
            "python": platform.python_version(), "numpy": numpy.__version__,
            "numba": numba.__version__, "system": platform.system()}


def main(argv: list[str] | None = None) -> int:
    parser = parser_for("python -m softpipe.report", __doc__)
    parser.add_argument("techniques", nargs="*", metavar="TECHNIQUE",
                        help="techniques to run (default: all; --list names them)")
    parser.add_argument("--size", type=parse_size, default=(256, 256),
                        help=f"WIDTHxHEIGHT, each side at least {MIN_SIDE} (smaller images "
                             f"leave too few pixels to score; default 256x256)")
    parser.add_argument("--repeat", type=int, default=MIN_REPEAT,
                        help=f"timed runs per variant after one warm-up, "
                             f"{MIN_REPEAT}..{MAX_REPEAT} (default {MIN_REPEAT})")
    parser.add_argument("--out", type=Path, default=Path("report"),
                        help="output folder, made if missing in a folder that exists "
                             "(default: ./report)")
    parser.add_argument("--list", action="store_true", help="list the techniques and exit")
    parser.add_argument("--quiet", action="store_true",
                        help="no compiling notice and no progress bar on stderr")
    add_executor_arguments(parser)
    args = parser.parse_args(argv)
    if args.list:
        for name, technique in TECHNIQUES.items():
            print(f"{name:20s} {technique.title}")
        return 0
    unknown = [name for name in args.techniques if name not in TECHNIQUES]
    if unknown:
        parser.error(f"unknown technique(s) {', '.join(map(repr, unknown))}; choose from "
                     f"{', '.join(TECHNIQUES)}")
    if not MIN_REPEAT <= args.repeat <= MAX_REPEAT:
        parser.error(f"--repeat: at least {MIN_REPEAT} and at most {MAX_REPEAT} timed runs, "
                     f"got {args.repeat}")
    if min(args.size) < MIN_SIDE:
        parser.error(f"--size: each side at least {MIN_SIDE} pixels, got "
                     f"{args.size[0]}x{args.size[1]}: smaller images leave too few pixels "
                     f"for the scores to mean anything")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out {args.out}: is a file; give a folder")
    check_folder(parser, "--out", args.out if args.out.is_dir() else args.out.parent)
    executor = executor_from_args(parser, args)
    args.out.mkdir(exist_ok=True)
    selected = [TECHNIQUES[name] for name in (args.techniques or TECHNIQUES)]
    announce_compiling(args.quiet)
    return write_report(selected, args.size, args.repeat, args.out, args.quiet, executor)


def write_report(selected, size: tuple[int, int], repeat: int, out: Path,
                 quiet: bool = False, executor: Executor | None = None) -> int:
    """Run ``selected`` techniques on ``executor`` (this process by default) and write
    every output into ``out`` (each file whole, or, if the run fails, as it was);
    ``quiet``: no progress bar."""
    executor = executor or Executor()
    started = time.perf_counter()
    progress = Progress(len(selected), quiet=quiet)
    plots = output.plot_available()
    results = executor.map(functools.partial(run_technique, size=size, repeat=repeat),
                           selected, progress)
    for technique, result in zip(selected, results, strict=True):
        image = result.pop("_reference_image")
        output.write_image(out / f"{technique.name}-reference.png", image)
        result["reference_image"] = f"{technique.name}-reference.png"
        if plots:
            output.write_plot(out / f"{technique.name}.png", result)
            result["plot"] = f"{technique.name}.png"
        print(output.markdown_table(result), flush=True)
    progress.show(len(selected), "done")
    progress.close()
    elapsed = time.perf_counter() - started
    report: dict[str, Any] = {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "size": list(size), "repeat": repeat, "workers": executor.workers,
        "scheduler": executor.scheduler, "machine": _machine(),
        "total_s": elapsed, "plots": plots, "techniques": results}
    header = (f"# Error against run time\n\n{size[0]}x{size[1]}, median of {repeat} runs "
              f"after one warm-up per variant; {report['date']}, "
              f"{report['machine']['cpu']}, {report['machine']['cores']} cores, "
              f"{report['machine']['numba_threads']} Numba threads; run "
              f"{executor.describe()}; whole run {elapsed:.0f} s.\n")
    if executor != Executor():
        header += ("\nThe techniques ran side by side, sharing the cores: the times are "
                   "comparable within this run only (`--workers 1` gives the best).\n")
    if not plots:
        header += ("\nmatplotlib is not installed (`pip install -e .[plot]`): tables only, "
                   "no plots.\n")
    output.write_text(out / "report.md", header + "\n" + "\n".join(
        output.markdown_table(r) for r in results))
    output.write_csv(out / "report.csv", results)
    output.write_json(out / "report.json", report)
    print(f"{out / 'report.md'} ({elapsed:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
