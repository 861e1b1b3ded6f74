"""softpipe's command line: ``python -m softpipe`` (or ``softpipe``) with no command prints
this overview. Each command but cache hands the rest of the line to its module, so
``python -m softpipe demo mirror`` is ``python -m softpipe.demo mirror`` and ``python -m
softpipe demo --help`` is that module's help."""

from __future__ import annotations

import argparse
import importlib
import sys

from ._version import __version__
from .compile_cache import cache_info, clear_cache

OVERVIEW = """\
softpipe: a software rasterizer that follows OpenGL's rules, for learning and checking
the classic real-time rendering techniques. Each command below also runs alone:
python -m softpipe.demo (softpipe-demo), python -m softpipe.report (softpipe-report),
python -m softpipe.bench (softpipe-bench), python -m softpipe.oracle (softpipe-oracle);
COMMAND --help gives its options."""

FORWARDED = {
    "demo": ("softpipe.demo", "render a demo image or animation (demo list names them)"),
    "report": ("softpipe.report.__main__",
               "time and score every technique's variants against ray-traced references"),
    "bench": ("softpipe.bench", "speed per pipeline stage, against llvmpipe"),
    "oracle": ("softpipe.oracle.__main__",
               "the golden scenes: list, export as bundles, check a GPU variant"),
}
"""command: (the module whose ``main(argv)`` runs it, its one-line help)."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m softpipe", description=OVERVIEW,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"softpipe {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_, summary) in FORWARDED.items():
        # No prefix characters: nothing after the command reads as an option of this
        # parser, so REMAINDER hands every word (--help, --size ...) to the module.
        forwarded = commands.add_parser(name, help=summary, add_help=False, prefix_chars="\0")
        forwarded.add_argument("argv", nargs=argparse.REMAINDER)
    cache = commands.add_parser("cache", help="show or empty the compile cache "
                                              "($SOFTPIPE_CACHE_DIR)")
    cache.add_argument("action", choices=("info", "clear"))
    cache.add_argument("--stale", action="store_true",
                       help="with clear: only what this softpipe cannot use (other versions)")
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    if args.command in FORWARDED:
        module = importlib.import_module(FORWARDED[args.command][0])
        return module.main(args.argv)
    return run_cache(parser, args)


def run_cache(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``cache info``: where the cache is, its size and what is stale; ``cache clear
    [--stale]``: remove it all, or only what another softpipe version left."""
    if args.action == "info":
        if args.stale:
            parser.error("--stale: only with clear")
        info = cache_info()
        print(f"folder: {info['folder']}\nsize: {info['bytes'] / 2**20:.1f} MiB\n"
              f"key (hash of softpipe's sources): {info['sources_hash']}\n"
              f"stale: {info['stale_entries']} entries, {info['stale_bytes'] / 2**20:.1f} MiB "
              f"(python -m softpipe cache clear --stale removes them)")
        return 0
    freed = clear_cache(stale_only=args.stale)
    print(f"freed {freed / 2**20:.1f} MiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
