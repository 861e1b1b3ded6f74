"""Borrowed samplers: views of a sampler's arrays that count no references.

Numba counts references to every array a compiled function holds: each copy of an
array variable, each call that passes one on, increments and later decrements a counter
in the array's memory record (an atomic add). A fragment program that samples two
textures does that tens of times per fragment, and with both threads of the fragment
loop counting on the same records the counters' cache line moves between the cores on
every fragment. Measured on one thread, 490k bilinear lookups: ``texture_2d`` 55 -> 21 ns
and ``texture_cube`` 87 -> 24 ns per lookup, together with inlining the samplers.

:func:`borrowed_sampler` returns the same arrays (same data, shape and strides) without
their memory record, so every count on them is skipped (Numba's count functions return
at once for a null record). That is safe exactly while the owner keeps the arrays alive
and the views do not leave compiled code: the fragment loop makes them once, before its
parallel loop, from the samplers it received as arguments (which the caller holds for
the whole draw), and a fragment program only reads texels and returns a colour.
"""

from __future__ import annotations

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def borrowed_sampler(typingctx, sampler):
    """A sampler tuple ``(texels, levels, params)`` (:mod:`~softpipe.textures.sampling`)
    as views with no memory record and no Python parent: the same data pointers, shapes
    and strides, whose reference counting does nothing. An intrinsic, so it exists only
    in compiled code: called from Python it raises, and no borrowed view can reach Python
    (where it would outlive its owner's memory)."""
    # Numba's stub of BaseTuple omits the __iter__ its members are read with
    if not (isinstance(sampler, types.BaseTuple)
            and all(isinstance(member, types.Array)
                    for member in sampler)):  # type: ignore[attr-defined]
        return None

    def codegen(context, builder, signature, args):
        views = []
        for index, array_type in enumerate(sampler):  # type: ignore[arg-type, var-annotated]
            view = context.make_array(array_type)(
                context, builder, value=builder.extract_value(args[0], index))
            view.meminfo = cgutils.get_null_value(view.meminfo.type)
            view.parent = cgutils.get_null_value(view.parent.type)
            views.append(view._getvalue())
        return context.make_tuple(builder, sampler, views)

    return sampler(sampler), codegen
