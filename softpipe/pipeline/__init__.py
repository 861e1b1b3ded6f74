"""The pipeline: one draw runs its stages in the order data flows through them,

vertex (NumPy) -> clip (homogeneous clipping, Numba) -> setup (Numba) -> raster (the
generated Numba fragment loop, with the per-fragment operations of fragment_ops) into
a framebuffer,

driven by :mod:`.draw` from a frozen :class:`~softpipe.pipeline.draw.DrawState`.
:mod:`.device` is softpipe's device (the framebuffer and the driver, as a Context sees
them) and :mod:`.trace` records pixel histories while tracing is on.
"""
