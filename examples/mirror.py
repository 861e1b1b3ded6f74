"""The lecture's stencil-buffer planar mirror, written to a PNG: a thin script over
:mod:`softpipe.lecture.mirror`, where the listing is replayed call for call.

    python examples/mirror.py [--culling] [--tilted] [--size 640x480] [--out mirror.png]

With ``--culling`` back faces are culled and the reflected pass culls front faces (the
mirror matrix has determinant -1); with ``--tilted`` the mirror is a tilted square
reflected through M = F^-1 S(1, -1, 1) F.
"""

from __future__ import annotations

from pathlib import Path

import softpipe as sp
from softpipe.cli import check_output, parse_size, parser_for, replaced_at_end
from softpipe.lecture import mirror


def main(argv: list[str] | None = None) -> int:
    parser = parser_for("python examples/mirror.py", __doc__)
    parser.add_argument("--culling", action="store_true",
                        help="cull back faces, and front faces in the mirrored pass")
    parser.add_argument("--tilted", action="store_true",
                        help="a tilted mirror beside the figure, reflected through M")
    parser.add_argument("--size", type=parse_size, default=(640, 480), help="WIDTHxHEIGHT")
    parser.add_argument("--out", type=Path, default=Path("mirror.png"), help="PNG path")
    args = parser.parse_args(argv)
    check_output(parser, "--out", args.out, (".png",))
    ctx = sp.Context(*args.size)
    mirror.set_up_view(ctx)
    mirror.mirror(ctx, culling=args.culling,
                  plane=mirror.TILTED_MIRROR if args.tilted else None)
    with replaced_at_end(args.out) as temporary:
        ctx.save_png(temporary)
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
