"""How attributes and uniforms reach a GLSL program by name on the GL device.

A :class:`~softpipe.programs.glsl.GLSLProgram` is a GLSL 330 core vertex and fragment
shader (a :class:`softpipe.programs.Program`'s ``glsl`` half). Its vertex shader reads the mesh
attributes under the names ``Mesh.attributes`` gives them (``position`` vec4, ``normal``
vec3, ``texcoord`` vec2, ``color`` vec4); its uniforms are set by name from the built-in ones
(``Context.builtin_uniforms``: modelView, projection, modelViewProj, normalMatrix,
color; and the lighting state as ``softpipe.gl.fixed_function.lighting_uniforms``
names it) and those given to ``draw``. A matrix is given as a math matrix (row i,
column j), sent to GL column-major, or as a flat sequence already in column-major order
(as ``Context.load_matrix`` reads one).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..programs.glsl import GLSLProgram

_SCALAR_TYPES = {"f": np.float32, "i": np.int32, "u": np.uint32, "d": np.float64}
_INT, _BOOL = 0x1404, 0x8B56
"""GL_INT and GL_BOOL: the other one-int uniforms are samplers and images (textures)."""


def set_uniforms(program, values: Mapping[str, object]) -> None:
    """Write every active uniform of a moderngl ``program`` from ``values`` by name
    (all but the samplers, which :mod:`softpipe.gl.textures` points at their units)."""
    import moderngl

    for name in program:
        uniform = program[name]
        if not isinstance(uniform, moderngl.Uniform):
            continue
        # fmt and gl_type exist on moderngl's Uniform at run time; its stub omits them
        if uniform.fmt == "1i" and uniform.gl_type not in (_INT, _BOOL):  # type: ignore[attr-defined]
            continue                     # a sampler: softpipe.gl.textures binds it
        if name not in values:
            raise ValueError(f"uniforms: the GLSL program needs {name!r}")
        _write_uniform(uniform, name, values[name])


def _write_uniform(uniform, name: str, value) -> None:
    """One uniform: float/int/uint/double scalars, vectors, matrices or arrays of them."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"uniforms[{name!r}]: expected numbers, got {value!r}") from None
    if uniform.matrix and array.ndim >= 2:
        array = np.swapaxes(array, -1, -2)         # math matrix -> column-major
    flat = np.ravel(array).astype(_SCALAR_TYPES[uniform.fmt[-1]])
    size = uniform.dimension * uniform.array_length
    # An array the driver shortened to its last used element may be given in full.
    longer_array = (uniform.array_length > 1 and flat.size > size
                    and flat.size % uniform.dimension == 0)
    if flat.size != size and not longer_array:
        raise ValueError(f"uniforms[{name!r}]: the GLSL uniform takes {size} values "
                         f"({uniform.array_length} x {uniform.fmt}), got shape {np.shape(value)}")
    uniform.write(flat[:size].tobytes())


def vertex_buffers(ctx, program, attributes: Mapping[str, np.ndarray]) -> list:
    """moderngl buffers of the attributes the ``program`` reads, as (buffer, format, name)
    for ``ctx.vertex_array``; ValueError names an attribute the mesh lacks."""
    import moderngl

    names = [name for name in program if isinstance(program[name], moderngl.Attribute)]
    missing = [name for name in names if name not in attributes]
    if missing:
        raise ValueError(f"mesh: the GLSL program reads the attributes {missing}, which the "
                         f"mesh lacks (it has {sorted(attributes)})")
    content = []
    for name in names:
        data = np.ascontiguousarray(attributes[name], dtype=np.float32)
        content.append((ctx.buffer(data.tobytes()), f"{data.shape[1]}f", name))
    return content


__all__ = ["GLSLProgram", "set_uniforms", "vertex_buffers"]
