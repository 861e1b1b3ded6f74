"""The lecture's projected planar shadow, written to a PNG: a thin script over
:mod:`softpipe.lecture.shadow`, where RenderScene is replayed call for call.

    python examples/shadow.py [--order listing|text|right|cached] [--size 640x480]
                              [--out shadow.png]

``listing`` is the listing's order (the shadow paints over the jet), ``text`` the
lecture text's, ``right`` the text's with the shadow clipped to the ground by the
stencil buffer and darkened once, ``cached`` the ground and shadow from a texture.
"""

from __future__ import annotations

from pathlib import Path

import softpipe as sp
from softpipe.cli import check_output, parse_size, parser_for, replaced_at_end
from softpipe.lecture import shadow


def main(argv: list[str] | None = None) -> int:
    parser = parser_for("python examples/shadow.py", __doc__)
    parser.add_argument("--order", choices=[*shadow.ORDERS, "cached"], default="listing")
    parser.add_argument("--size", type=parse_size, default=(640, 480), help="WIDTHxHEIGHT")
    parser.add_argument("--out", type=Path, default=Path("shadow.png"), help="PNG path")
    args = parser.parse_args(argv)
    check_output(parser, "--out", args.out, (".png",))
    ctx = sp.Context(*args.size)
    shadow.set_up_view(ctx)
    if args.order == "cached":
        shadow.render_scene_cached(ctx, shadow.ShadowTexture())
    else:
        shadow.ORDERS[args.order](ctx)
    with replaced_at_end(args.out) as temporary:
        ctx.save_png(temporary)
    print(args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
