"""``python -m softpipe cache info|clear [--stale]``: show or empty the compile cache."""

from __future__ import annotations

import argparse
import sys

from .compile_cache import cache_info, clear_cache


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m softpipe", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    cache = commands.add_parser("cache", help="the compile cache ($SOFTPIPE_CACHE_DIR)")
    cache.add_argument("action", choices=("info", "clear"))
    cache.add_argument("--stale", action="store_true",
                       help="with clear: only what this softpipe cannot use (other versions)")
    args = parser.parse_args(argv)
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
