"""``python -m softpipe.report [TECHNIQUE ...] [--size WxH] [--repeat N] [--out DIR]``:
error against run time for every technique of the lecture, against independent
references (docs/report.md).

For each technique (all by default; ``--list`` names them) its variants are drawn on a
fixed scene; each row gives the median time per frame of ``--repeat`` runs after one
warm-up run (and their spread), the compile time apart, RMSE, PSNR, max error and the
share of pixels off by more than 1/255 against the reference, and whether the variant is
on the Pareto front. Writes DIR/report.md, report.csv, report.json, one
error-against-time plot per technique (with matplotlib, the extra ``plot``) and the
reference images.
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import sys
import time
from pathlib import Path

from ..cli import parse_size
from . import output
from .measure import MIN_REPEAT
from .runner import run_technique
from .techniques import TECHNIQUES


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
    parser = argparse.ArgumentParser(prog="python -m softpipe.report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("techniques", nargs="*", metavar="TECHNIQUE",
                        help="techniques to run (default: all; --list names them)")
    parser.add_argument("--size", type=parse_size, default=(256, 256), help="WIDTHxHEIGHT")
    parser.add_argument("--repeat", type=int, default=MIN_REPEAT,
                        help=f"timed runs per variant after one warm-up (>= {MIN_REPEAT})")
    parser.add_argument("--out", type=Path, default=Path("report"),
                        help="output directory (default: ./report)")
    parser.add_argument("--list", action="store_true", help="list the techniques and exit")
    args = parser.parse_args(argv)
    if args.list:
        for name, technique in TECHNIQUES.items():
            print(f"{name:20s} {technique.title}")
        return 0
    unknown = [name for name in args.techniques if name not in TECHNIQUES]
    if unknown:
        parser.error(f"unknown technique(s) {', '.join(map(repr, unknown))}; choose from "
                     f"{', '.join(TECHNIQUES)}")
    if args.repeat < MIN_REPEAT:
        parser.error(f"--repeat: at least {MIN_REPEAT} timed runs, got {args.repeat}")
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        parser.exit(2, f"{parser.prog}: error: cannot create --out {args.out}: {error}\n")
    selected = [TECHNIQUES[name] for name in (args.techniques or TECHNIQUES)]
    return write_report(selected, args.size, args.repeat, args.out)


def write_report(selected, size: tuple[int, int], repeat: int, out: Path) -> int:
    """Run ``selected`` techniques and write every output into ``out``."""
    started = time.perf_counter()
    progress = output.Progress(len(selected))
    plots = output.plot_available()
    results = []
    for index, technique in enumerate(selected):
        result = run_technique(technique, size, repeat, progress, index)
        image = result.pop("_reference_image")
        output.write_image(out / f"{technique.name}-reference.png", image)
        result["reference_image"] = f"{technique.name}-reference.png"
        if plots:
            output.write_plot(out / f"{technique.name}.png", result)
            result["plot"] = f"{technique.name}.png"
        results.append(result)
        print(output.markdown_table(result), flush=True)
    progress.show(len(selected), "done")
    progress.close()
    elapsed = time.perf_counter() - started
    report = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
              "size": list(size), "repeat": repeat, "machine": _machine(),
              "total_s": elapsed, "plots": plots, "techniques": results}
    header = (f"# Error against run time\n\n{size[0]}x{size[1]}, median of {repeat} runs "
              f"after one warm-up per variant; {report['date']}, "
              f"{report['machine']['cpu']}, {report['machine']['cores']} cores, "
              f"{report['machine']['numba_threads']} Numba threads; whole run "
              f"{elapsed:.0f} s.\n")
    if not plots:
        header += ("\nmatplotlib is not installed (`pip install -e .[plot]`): tables only, "
                   "no plots.\n")
    (out / "report.md").write_text(header + "\n" + "\n".join(
        output.markdown_table(r) for r in results))
    output.write_csv(out / "report.csv", results)
    output.write_json(out / "report.json", report)
    print(f"{out / 'report.md'} ({elapsed:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
