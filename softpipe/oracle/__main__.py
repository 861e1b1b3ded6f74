"""softpipe as the oracle for GPU variants (docs/oracle.md).

  bugs                       the seeded-bug catalogue: every bug on every scene it
                             applies to; exit 0 when every bug is caught
"""

from __future__ import annotations

import argparse
import sys

from softpipe.cli import parser_for

from .bugs import add_bugs_command, run_bugs_command


def build_parser() -> argparse.ArgumentParser:
    parser = parser_for("python -m softpipe.oracle", __doc__)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    add_bugs_command(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return run_bugs_command(parser, args)


if __name__ == "__main__":
    sys.exit(main())
