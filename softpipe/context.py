"""The GL-like state machine: a Context holds the GL state and hands each clear, draw
and read-back to its device (softpipe's pipeline by default), with a frozen snapshot of
the state the call reads.

Each method mirrors one OpenGL (or GLU) call in snake_case, so the lecture's listings
translate line for line: ``glStencilFunc(GL_EQUAL, 1, 0xffffffff)`` becomes
``ctx.stencil_func(sp.EQUAL, 1, 0xffffffff)``. Arguments are checked here and a wrong
one raises ValueError/TypeError naming it (where GL would set GL_INVALID_ENUM or
GL_INVALID_VALUE and carry on, softpipe stops: a teaching tool should not hide errors).

Matrix calls and the matrices they take:

- ``translate``, ``rotate`` (degrees), ``scale``, ``frustum``, ``ortho``,
  ``perspective``, ``look_at`` build their matrix from numbers, as GL does, and multiply
  the current matrix on the right (M = M @ T).
- ``mult_matrix(m)`` and ``load_matrix(m)`` take either a (4, 4) array, read as the
  **math matrix** (row i, column j; ``m @ v`` transforms a column vector), or 16 numbers
  in a flat sequence, read in **GL's column-major order**, exactly what
  ``glMultMatrixf(m)`` reads. The lecture's ``glMultMatrixf((GLfloat*)shadowMat)`` of a
  C array ``GLfloat shadowMat[4][4]`` is ``ctx.mult_matrix(np.ravel(shadowMat))``.
- ``get_matrix(mode)`` returns the math matrix.
- A call whose matrix, or whose product with the current matrix, would overflow
  float64 is refused with a ValueError naming the call, and the matrix is unchanged.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping

import numpy as np

from . import constants as gl
from . import transforms
from .mesh import as_mesh
from .pipeline.device import Device, RasterDevice
from .pipeline.draw import DrawState, draw_state
from .pipeline.framebuffer import framebuffer_bytes, physical_memory
from .pipeline.samples import SAMPLE_COUNTS
from .pipeline.trace import PixelHistory, PixelTrace
from .programs.fixed_function import FIXED_FUNCTION
from .programs.glsl import GLSLProgram
from .programs.program import Program
from .state import CLEAR_VALUES, FragmentOps, Lighting, Rasterization
from .textures.preview import png_bytes
from .validation import (
    boolean,
    enum,
    finite_matrix,
    finite_scalar,
    finite_vector,
    integer,
    real_array,
    unit_interval,
)

MAX_STACK_DEPTH = 32
MAX_VIEWPORT = 16384
"""GL_MAX_VIEWPORT_DIMS and the largest framebuffer side softpipe accepts."""

_CAPABILITIES = (gl.DEPTH_TEST, gl.STENCIL_TEST, gl.BLEND, gl.CULL_FACE, gl.LIGHTING,
                 gl.COLOR_MATERIAL, gl.NORMALIZE, gl.SCISSOR_TEST, gl.POLYGON_OFFSET_FILL,
                 gl.MULTISAMPLE,
                 *range(gl.LIGHT0, gl.LIGHT0 + gl.MAX_LIGHTS))
_LIGHT_VECTORS = {gl.AMBIENT: 4, gl.DIFFUSE: 4, gl.SPECULAR: 4, gl.POSITION: 4,
                  gl.SPOT_DIRECTION: 3}
_LIGHT_SCALARS = (gl.SPOT_EXPONENT, gl.SPOT_CUTOFF, gl.CONSTANT_ATTENUATION,
                  gl.LINEAR_ATTENUATION, gl.QUADRATIC_ATTENUATION)
_MATERIAL_VECTORS = (gl.AMBIENT, gl.DIFFUSE, gl.SPECULAR, gl.EMISSION, gl.AMBIENT_AND_DIFFUSE)


class Context:
    """The GL state of a ``width`` x ``height`` framebuffer, and the device that draws.

    Parameters
    ----------
    width, height : int
        The framebuffer's size in pixels, 1 to :data:`~softpipe.context.MAX_VIEWPORT`.
    hdr : bool
        A float32 colour buffer with unclamped fragment colours (a floating-point
        colour buffer); the default is GL_RGBA8.
    samples : int
        Samples per pixel: 1 (the default), or 2, 4, 8 or 16 for a multisample
        framebuffer (GL_SAMPLE_BUFFERS 1). With GL_MULTISAMPLE on, as it is by default,
        coverage, depth and stencil are per sample and the fragment program runs once
        per pixel and triangle; :meth:`read_pixels` returns the resolve, the average of
        each pixel's samples. See docs/multisampling.md.
    device : callable(width, height, hdr, samples=...) -> device, optional
        What draws: :class:`softpipe.pipeline.device.RasterDevice` (softpipe's pipeline,
        the default) or :class:`softpipe.gl.GLDevice` (a real OpenGL). Every state call
        is the Context's own either way; only clears, draws and reads go to the device.

    Notes
    -----
    The viewport and the scissor box start as the whole framebuffer, as GL's do for a
    new context.
    """

    BUFFER_WRITES = ("clear", "draw")
    """The methods that change the framebuffer's contents; every other call only sets
    state (what a step-through may rely on to skip copying unchanged buffers)."""

    def __init__(self, width: int, height: int, *, hdr: bool = False, samples: int = 1,
                 device: Callable[..., Device] | None = None):
        width = integer("width", width, 1)
        height = integer("height", height, 1)
        if width > MAX_VIEWPORT or height > MAX_VIEWPORT:
            raise ValueError(f"width, height: at most {MAX_VIEWPORT} pixels, got {width}x{height}")
        hdr = boolean("hdr", hdr)
        samples = integer("samples", samples)
        if samples not in SAMPLE_COUNTS:
            raise ValueError(f"samples: expected one of {', '.join(map(str, SAMPLE_COUNTS))}, "
                             f"got {samples}")
        needed, memory = framebuffer_bytes(width, height, hdr, samples), physical_memory()
        if memory is not None and needed > memory:
            raise ValueError(f"width, height, samples: a {width}x{height} framebuffer of "
                             f"{samples} sample(s) needs {needed / 2**30:.1f} GiB of colour, "
                             f"depth and stencil; this machine has {memory / 2**30:.1f} GiB")
        if device is not None and not callable(device):
            raise TypeError(f"device: expected a device class or factory "
                            f"(width, height, hdr, samples=...) -> device, "
                            f"got {type(device).__name__}")
        self.width, self.height = width, height
        self.device = (RasterDevice if device is None else device)(width, height, hdr,
                                                                   samples=samples)
        """What draws: softpipe's pipeline or the GL one (see the class docstring)."""
        self.ops = FragmentOps(scissor=(0, 0, width, height))
        self.raster = Rasterization(viewport=(0, 0, width, height))
        self.lighting = Lighting()
        self.clear_values = CLEAR_VALUES.copy()
        """What glClearColor, glClearDepth and glClearStencil set."""
        self._current_color = np.array([1.0, 1.0, 1.0, 1.0])
        self._stacks = {gl.MODELVIEW: [np.eye(4)], gl.PROJECTION: [np.eye(4)]}
        self._matrix_mode = gl.MODELVIEW
        self._trace: PixelTrace | None = None
        self._tracing = False

    @property
    def framebuffer(self):
        """The device's framebuffer (for softpipe's: NumPy arrays, rows bottom first, with
        a sample axis after the pixel's when :attr:`samples` > 1)."""
        return self.device.framebuffer

    @property
    def hdr(self) -> bool:
        """Whether the colour buffer is floating point."""
        return self.device.framebuffer.hdr

    @property
    def samples(self) -> int:
        """Samples per pixel of the framebuffer (GL_SAMPLES; 1 without multisampling)."""
        return self.device.framebuffer.samples

    @property
    def stage_seconds(self) -> dict[str, float]:
        """Wall time of each stage of the last ``draw`` (for ``python -m softpipe.bench``);
        empty on a device that does not time its stages."""
        return self.device.stage_seconds

    def finish(self) -> None:
        """glFinish: wait until the device has drawn everything (for timing)."""
        self.device.finish()

    def release(self) -> None:
        """Free what the device holds now (GL objects) instead of at garbage collection."""
        self.device.release()

    # -- clearing -------------------------------------------------------------------
    def clear_color(self, red: float, green: float, blue: float, alpha: float) -> None:
        """glClearColor (values clamped to [0, 1] unless the buffer is HDR)."""
        values = finite_vector("clear_color", (red, green, blue, alpha), 4)
        if not self.hdr:
            values = np.clip(values, 0.0, 1.0)
        self.clear_values["color"] = tuple(values)

    def clear_depth(self, depth: float) -> None:
        """glClearDepth (clamped to [0, 1])."""
        self.clear_values["depth"] = unit_interval("depth", depth)

    def clear_stencil(self, s: int) -> None:
        """glClearStencil (the low 8 bits are used)."""
        self.clear_values["stencil"] = integer("s", s) & 0xFF

    def clear(self, mask: int) -> None:
        """glClear(mask): COLOR_BUFFER_BIT | DEPTH_BUFFER_BIT | STENCIL_BUFFER_BIT.

        Honours the scissor test and the colour, depth and stencil write masks.
        """
        mask = integer("mask", mask)
        all_bits = gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT | gl.STENCIL_BUFFER_BIT
        if mask & ~all_bits:
            raise ValueError(f"mask: unknown bits {mask & ~all_bits:#x}; use COLOR_BUFFER_BIT, "
                             "DEPTH_BUFFER_BIT and STENCIL_BUFFER_BIT")
        self.device.clear(mask, self.clear_values.copy(), self.state_snapshot(), self._active_trace)

    # -- capabilities ---------------------------------------------------------------
    def enable(self, cap: int) -> None:
        """glEnable(cap)."""
        self._set_capability(cap, True)

    def disable(self, cap: int) -> None:
        """glDisable(cap)."""
        self._set_capability(cap, False)

    def is_enabled(self, cap: int) -> bool:
        """glIsEnabled(cap)."""
        cap = enum("cap", cap, _CAPABILITIES)
        if gl.LIGHT0 <= cap < gl.LIGHT0 + gl.MAX_LIGHTS:
            return self.lighting.lights[cap - gl.LIGHT0].enabled
        owner, field = self._capability_field(cap)
        return getattr(owner, field)

    def _set_capability(self, cap: int, on: bool) -> None:
        cap = enum("cap", cap, _CAPABILITIES)
        if gl.LIGHT0 <= cap < gl.LIGHT0 + gl.MAX_LIGHTS:
            self.lighting.lights[cap - gl.LIGHT0].enabled = on
            return
        owner, field = self._capability_field(cap)
        setattr(owner, field, on)

    def _capability_field(self, cap: int):
        return {
            gl.DEPTH_TEST: (self.ops, "depth_test"),
            gl.STENCIL_TEST: (self.ops, "stencil_test"),
            gl.BLEND: (self.ops, "blend"),
            gl.SCISSOR_TEST: (self.ops, "scissor_test"),
            gl.CULL_FACE: (self.raster, "cull_face_enabled"),
            gl.POLYGON_OFFSET_FILL: (self.raster, "polygon_offset_fill"),
            gl.MULTISAMPLE: (self.raster, "multisample"),
            gl.LIGHTING: (self.lighting, "enabled"),
            gl.COLOR_MATERIAL: (self.lighting, "color_material"),
            gl.NORMALIZE: (self.lighting, "normalize"),
        }[cap]

    # -- per-fragment state ---------------------------------------------------------
    def depth_func(self, func: int) -> None:
        """glDepthFunc(func); the fragment's depth is the left operand."""
        self.ops.depth_func = enum("func", func, gl.COMPARE_FUNCS)

    def depth_mask(self, flag: bool) -> None:
        """glDepthMask(flag)."""
        self.ops.depth_mask = boolean("flag", flag)

    def depth_range(self, near: float, far: float) -> None:
        """glDepthRange(near, far), each clamped to [0, 1]."""
        self.raster.depth_range = (unit_interval("near", near), unit_interval("far", far))

    def color_mask(self, red: bool, green: bool, blue: bool, alpha: bool) -> None:
        """glColorMask(red, green, blue, alpha)."""
        channels = (("red", red), ("green", green), ("blue", blue), ("alpha", alpha))
        self.ops.color_mask = tuple(boolean(n, v) for n, v in channels)

    def stencil_func(self, func: int, ref: int, mask: int) -> None:
        """glStencilFunc(func, ref, mask): passes where (ref & mask) FUNC (stored & mask);
        ref is clamped to [0, 255] and mask keeps its low 8 bits."""
        self.ops.stencil_func = enum("func", func, gl.COMPARE_FUNCS)
        self.ops.stencil_ref = min(max(integer("ref", ref), 0), 255)
        self.ops.stencil_value_mask = integer("mask", mask) & 0xFF

    def stencil_op(self, sfail: int, dpfail: int, dppass: int) -> None:
        """glStencilOp(sfail, dpfail, dppass)."""
        self.ops.stencil_fail = enum("sfail", sfail, gl.STENCIL_OPS)
        self.ops.stencil_depth_fail = enum("dpfail", dpfail, gl.STENCIL_OPS)
        self.ops.stencil_depth_pass = enum("dppass", dppass, gl.STENCIL_OPS)

    def stencil_mask(self, mask: int) -> None:
        """glStencilMask(mask): the stencil bits that writes and clears may change."""
        self.ops.stencil_write_mask = integer("mask", mask) & 0xFF

    def blend_func(self, sfactor: int, dfactor: int) -> None:
        """glBlendFunc(sfactor, dfactor), the same factors for colour and alpha."""
        sfactor = enum("sfactor", sfactor, gl.BLEND_FACTORS)
        dfactor = enum("dfactor", dfactor, gl.BLEND_FACTORS)
        self.blend_func_separate(sfactor, dfactor, sfactor, dfactor)

    def blend_func_separate(self, src_rgb: int, dst_rgb: int,
                            src_alpha: int, dst_alpha: int) -> None:
        """glBlendFuncSeparate(srcRGB, dstRGB, srcAlpha, dstAlpha)."""
        ops = self.ops
        ops.blend_src_rgb = enum("src_rgb", src_rgb, gl.BLEND_FACTORS)
        ops.blend_dst_rgb = enum("dst_rgb", dst_rgb, gl.BLEND_FACTORS)
        ops.blend_src_alpha = enum("src_alpha", src_alpha, gl.BLEND_FACTORS)
        ops.blend_dst_alpha = enum("dst_alpha", dst_alpha, gl.BLEND_FACTORS)

    def blend_color(self, red: float, green: float, blue: float, alpha: float) -> None:
        """glBlendColor: the constant of CONSTANT_COLOR / CONSTANT_ALPHA (clamped)."""
        values = finite_vector("blend_color", (red, green, blue, alpha), 4)
        self.ops.blend_color = tuple(np.clip(values, 0.0, 1.0))

    def scissor(self, x: int, y: int, width: int, height: int) -> None:
        """glScissor: the box (lower-left x, y) used while SCISSOR_TEST is enabled."""
        self.ops.scissor = (integer("x", x), integer("y", y),
                            integer("width", width, 0), integer("height", height, 0))

    # -- rasterization state --------------------------------------------------------
    def viewport(self, x: int, y: int, width: int, height: int) -> None:
        """glViewport(x, y, width, height); a zero or negative size is an error here."""
        x, y = integer("x", x), integer("y", y)
        width, height = integer("width", width, 1), integer("height", height, 1)
        if width > MAX_VIEWPORT or height > MAX_VIEWPORT:
            raise ValueError(f"width, height: at most {MAX_VIEWPORT}, got {width}x{height}")
        if not (-MAX_VIEWPORT <= x <= MAX_VIEWPORT and -MAX_VIEWPORT <= y <= MAX_VIEWPORT):
            raise ValueError(f"x, y: must lie in [-{MAX_VIEWPORT}, {MAX_VIEWPORT}], got {x}, {y}")
        self.raster.viewport = (x, y, width, height)

    def cull_face(self, mode: int) -> None:
        """glCullFace(FRONT | BACK | FRONT_AND_BACK), used while CULL_FACE is enabled."""
        self.raster.cull_face = enum("mode", mode, (gl.FRONT, gl.BACK, gl.FRONT_AND_BACK))

    def front_face(self, mode: int) -> None:
        """glFrontFace(CCW | CW): the window-space winding of front faces."""
        self.raster.front_face = enum("mode", mode, (gl.CCW, gl.CW))

    def polygon_offset(self, factor: float, units: float) -> None:
        """glPolygonOffset(factor, units), used while POLYGON_OFFSET_FILL is enabled."""
        self.raster.polygon_offset_factor = finite_scalar("factor", factor)
        self.raster.polygon_offset_units = finite_scalar("units", units)

    # -- current colour, lights, material -------------------------------------------
    def color(self, red: float, green: float, blue: float, alpha: float = 1.0) -> None:
        """glColor3f / glColor4f: the current colour (not clamped until lighting or
        rasterization clamps it, as in GL)."""
        self._current_color = finite_vector("color", (red, green, blue, alpha), 4)

    def color_ub(self, red: int, green: int, blue: int, alpha: int = 255) -> None:
        """glColor3ub / glColor4ub: bytes 0..255 mapped to [0, 1]."""
        values = [integer(n, v) for n, v in (("red", red), ("green", green), ("blue", blue),
                                             ("alpha", alpha))]
        if any(not 0 <= v <= 255 for v in values):
            raise ValueError(f"color_ub: components must lie in 0..255, got {values}")
        self._current_color = np.array(values, dtype=np.float64) / 255.0

    def light(self, light: int, pname: int, value) -> None:
        """glLightfv(light, pname, value). POSITION is transformed by the modelview
        matrix current now, SPOT_DIRECTION by its upper 3x3 (GL 2.1 section 2.14.2)."""
        index = enum("light", light, range(gl.LIGHT0, gl.LIGHT0 + gl.MAX_LIGHTS)) - gl.LIGHT0
        pname = enum("pname", pname, (*_LIGHT_VECTORS, *_LIGHT_SCALARS))
        target = self.lighting.lights[index]
        modelview = self._stacks[gl.MODELVIEW][-1]
        if pname in _LIGHT_SCALARS:
            value = finite_scalar("value", value)
            if pname == gl.SPOT_CUTOFF and not (0.0 <= value <= 90.0 or value == 180.0):
                raise ValueError(f"value: SPOT_CUTOFF must lie in [0, 90] or be 180, got {value}")
            if pname == gl.SPOT_EXPONENT and not 0.0 <= value <= 128.0:
                raise ValueError(f"value: SPOT_EXPONENT must lie in [0, 128], got {value}")
            if pname != gl.SPOT_CUTOFF and pname != gl.SPOT_EXPONENT and value < 0.0:
                raise ValueError(f"value: attenuation must be >= 0, got {value}")
            setattr(target, gl.NAMES[pname].lower(), value)
            return
        vector = finite_vector("value", value, _LIGHT_VECTORS[pname])
        if pname == gl.POSITION:
            target.position = modelview @ vector
        elif pname == gl.SPOT_DIRECTION:
            target.spot_direction = modelview[:3, :3] @ vector
        else:
            setattr(target, gl.NAMES[pname].lower(), vector)

    def light_model(self, pname: int, value) -> None:
        """glLightModelfv(LIGHT_MODEL_AMBIENT, rgba): the global ambient light."""
        enum("pname", pname, (gl.LIGHT_MODEL_AMBIENT,))
        self.lighting.model_ambient = finite_vector("value", value, 4)

    def material(self, face: int, pname: int, value) -> None:
        """glMaterialfv(face, pname, value); front and back share one material."""
        enum("face", face, (gl.FRONT, gl.BACK, gl.FRONT_AND_BACK))
        pname = enum("pname", pname, (*_MATERIAL_VECTORS, gl.SHININESS))
        material = self.lighting.material
        if pname == gl.SHININESS:
            shininess = finite_scalar("value", value)
            if not 0.0 <= shininess <= 128.0:
                raise ValueError(f"value: SHININESS must lie in [0, 128], got {shininess}")
            material.shininess = shininess
            return
        vector = finite_vector("value", value, 4)
        if pname == gl.AMBIENT_AND_DIFFUSE:
            material.ambient, material.diffuse = vector, vector.copy()
        else:
            setattr(material, gl.NAMES[pname].lower(), vector)

    # -- matrices -------------------------------------------------------------------
    def matrix_mode(self, mode: int) -> None:
        """glMatrixMode(MODELVIEW | PROJECTION)."""
        self._matrix_mode = enum("mode", mode, (gl.MODELVIEW, gl.PROJECTION))

    def get_matrix(self, mode: int | None = None) -> np.ndarray:
        """The (4, 4) float64 math matrix on top of the MODELVIEW or PROJECTION stack (the
        current mode's by default), a copy: ``m @ v`` transforms a column vector."""
        if mode is None:
            mode = self._matrix_mode
        mode = enum("mode", mode, (gl.MODELVIEW, gl.PROJECTION))
        return self._stacks[mode][-1].copy()

    def load_identity(self) -> None:
        """glLoadIdentity."""
        self._stacks[self._matrix_mode][-1] = np.eye(4)

    def push_matrix(self) -> None:
        """glPushMatrix; more than 32 entries is a stack overflow (ValueError)."""
        stack = self._stacks[self._matrix_mode]
        if len(stack) >= MAX_STACK_DEPTH:
            raise ValueError(f"push_matrix: stack overflow ({MAX_STACK_DEPTH} matrices)")
        stack.append(stack[-1].copy())

    def pop_matrix(self) -> None:
        """glPopMatrix; popping the last matrix is a stack underflow (ValueError)."""
        stack = self._stacks[self._matrix_mode]
        if len(stack) == 1:
            raise ValueError(f"pop_matrix: stack underflow ({gl.NAMES[self._matrix_mode]} "
                             "stack has no pushed matrix)")
        stack.pop()

    def load_matrix(self, m) -> None:
        """glLoadMatrixf: a (4, 4) math matrix or 16 floats in GL column-major order."""
        self._stacks[self._matrix_mode][-1] = matrix_argument(m)

    def mult_matrix(self, m) -> None:
        """glMultMatrixf: a (4, 4) math matrix or 16 floats in GL column-major order."""
        self._multiply("mult_matrix", matrix_argument(m))

    def translate(self, x: float, y: float, z: float) -> None:
        """glTranslatef."""
        self._multiply("translate", transforms.translation(x, y, z))

    def rotate(self, angle_degrees: float, x: float, y: float, z: float) -> None:
        """glRotatef (degrees, right-handed about the normalized axis)."""
        self._multiply("rotate", transforms.rotation(angle_degrees, x, y, z))

    def scale(self, x: float, y: float, z: float) -> None:
        """glScalef."""
        self._multiply("scale", transforms.scaling(x, y, z))

    def frustum(self, left, right, bottom, top, near, far) -> None:
        """glFrustum."""
        self._multiply("frustum", transforms.frustum(left, right, bottom, top, near, far))

    def ortho(self, left, right, bottom, top, near, far) -> None:
        """glOrtho."""
        self._multiply("ortho", transforms.ortho(left, right, bottom, top, near, far))

    def perspective(self, fovy_degrees, aspect, near, far) -> None:
        """gluPerspective."""
        self._multiply("perspective", transforms.perspective(fovy_degrees, aspect, near, far))

    def look_at(self, eye, center, up) -> None:
        """gluLookAt(eye, center, up), each a 3-vector."""
        self._multiply("look_at", transforms.look_at(eye, center, up))

    def _multiply(self, call: str, m: np.ndarray) -> None:
        """M = M @ m, unless that would overflow: then a ValueError naming ``call`` and
        M unchanged (as a refused GL call leaves the state)."""
        stack = self._stacks[self._matrix_mode]
        stack[-1] = finite_matrix(call, _product(stack[-1], m),
                                  f"{gl.NAMES[self._matrix_mode]} matrix")

    # -- drawing --------------------------------------------------------------------
    def builtin_uniforms(self) -> dict[str, object]:
        """The GL state a vertex program may read, under Cg-style names.

        Returns
        -------
        dict
            ``modelView``, ``projection``, ``modelViewProj`` (4, 4) and ``normalMatrix``
            (3, 3, the inverse transpose of the modelview's upper 3x3; a pseudo-inverse
            where that is singular) float64 math matrices; ``color`` (4,), the current
            colour; ``lighting``, a snapshot of the :class:`~softpipe.state.Lighting`.
        """
        modelview = self._stacks[gl.MODELVIEW][-1]
        projection = self._stacks[gl.PROJECTION][-1]
        model_view_proj = finite_matrix("draw", _product(projection, modelview),
                                        "PROJECTION @ MODELVIEW product")
        linear = modelview[:3, :3]
        with np.errstate(over="ignore"):                # only its size matters here
            determinant = np.linalg.det(linear)
        if abs(determinant) > 1e-300:
            normal_matrix = np.linalg.inv(linear).T
        else:                          # singular (a projection matrix on the stack)
            normal_matrix = np.linalg.pinv(linear).T
        return {"modelView": modelview.copy(), "projection": projection.copy(),
                "modelViewProj": model_view_proj, "normalMatrix": normal_matrix,
                "color": self._current_color.copy(), "lighting": self.lighting.snapshot()}

    def draw(self, mesh, program: Program | GLSLProgram | None = None,
             uniforms: Mapping[str, object] | None = None,
             textures: Mapping[str, object] | None = None, *, label: str | None = None) -> None:
        """Draw the triangles of ``mesh`` with the current state (glDrawElements).

        Parameters
        ----------
        mesh : trimesh.Trimesh, trimesh.Scene, softpipe.Mesh or dict
            N vertices (positions (N, 3) or (N, 4), optional normals (N, 3), texcoords
            (N, 2), colors (N, 3) or (N, 4)) and triangles (T, 3) of vertex indices.
            A Trimesh or dict is checked and copied into a Mesh at every draw (some 20 ms at
            650k vertices); make the Mesh once with :func:`softpipe.as_mesh` to draw it
            again and again.
        program : softpipe.Program or softpipe.gl.GLSLProgram, optional
            None is the fixed-function pipeline (GL 1.x lighting, or the current colour).
            A bare GLSLProgram draws on the GL device only.
        uniforms : mapping of str to scalar or array, optional
            For the vertex program, beside the built-in ones (:meth:`builtin_uniforms`);
            the fragment program gets those it declares, of the shapes it declares.
        textures : mapping of str to Texture2D or CubeMap, optional
            The fragment program's textures, by the names it declares.
        label : str, optional
            The draw's name in a pixel history.

        Notes
        -----
        The device runs it: softpipe's pipeline (:func:`softpipe.pipeline.draw.run_draw`)
        or the GL device. Everything is checked before anything is drawn.
        """
        if label is not None and not isinstance(label, str):
            raise TypeError(f"label: expected a str, got {type(label).__name__}")
        self.device.draw(as_mesh(mesh), FIXED_FUNCTION if program is None else program,
                         self.draw_uniforms(uniforms), textures, self.state_snapshot(),
                         self._active_trace, label)

    def state_snapshot(self) -> DrawState:
        """The frozen snapshot of the GL state that a clear or draw issued now reads."""
        return draw_state(self.ops, self.raster, self.width, self.height)

    @property
    def _active_trace(self) -> PixelTrace | None:
        return self._trace if self._tracing else None

    def draw_uniforms(self, uniforms: Mapping[str, object] | None = None) -> dict[str, object]:
        """What a draw's vertex program receives: :meth:`builtin_uniforms` and the
        caller's ``uniforms`` (a mapping, or None, whose names must not be built-in
        ones), as a new dict."""
        merged = self.builtin_uniforms()
        if uniforms is not None:
            if not isinstance(uniforms, Mapping):
                raise TypeError(f"uniforms: expected a mapping of names to values, "
                                f"got {type(uniforms).__name__}")
            for name in uniforms:
                if name in merged:
                    raise ValueError(f"uniforms[{name!r}]: is a built-in uniform, the GL "
                                     f"state's own (see builtin_uniforms); set that state, "
                                     f"or give the value another name")
            merged.update(uniforms)
        return merged

    # -- pixel history --------------------------------------------------------------
    def trace_pixels(self, pixels: Iterable[tuple[int, int]]) -> None:
        """Start recording the history of these pixels, (x, y) pairs in GL window
        coordinates (x from the left, y from the bottom row: ``read_pixels()`` shows
        pixel (x, y) at row ``height - 1 - y``). Every later clear and draw adds its
        events until :meth:`end_trace`; a new call starts a new trace. Draws while
        tracing run a traced variant of the fragment loop (compiled on first use);
        untraced draws are not slowed. See docs/teaching.md.

        A device that keeps no fragment record (the GL device: ``device.can_trace`` is
        False) refuses with NotImplementedError."""
        if not self.device.can_trace:
            raise NotImplementedError(
                f"trace_pixels: the {type(self.device).__name__} keeps no per-fragment record "
                "to build a pixel history from (device.can_trace is False); trace the same "
                "calls on a softpipe Context")
        if self.samples > 1:
            raise NotImplementedError(
                f"trace_pixels: a pixel history records one sample per pixel; this Context "
                f"has {self.samples}: trace the same calls on a Context with samples=1")
        self._trace = PixelTrace(pixels, self.width, self.height, self.hdr)
        self._tracing = True

    def end_trace(self) -> None:
        """Stop recording; the histories recorded so far stay readable."""
        self._tracing = False

    def pixel_history(self, x: int, y: int) -> PixelHistory:
        """Every clear and fragment that reached traced pixel (x, y) (GL window
        coordinates, y up) since :meth:`trace_pixels`, in order: a list of
        :class:`~softpipe.teaching.ClearEvent` and :class:`~softpipe.teaching.FragmentEvent`
        that prints as a table."""
        if self._trace is None:
            raise ValueError("x, y: no pixel is traced; call trace_pixels() before drawing")
        return self._trace.history(x, y)

    # -- reading back ---------------------------------------------------------------
    def read_pixels(self) -> np.ndarray:
        """The colour buffer as an image: (H, W, 4) uint8, **top row first** (glReadPixels
        returns the bottom row first; this is that array flipped). HDR values are clamped
        and rounded."""
        return self.device.read_color()

    def read_pixels_float(self) -> np.ndarray:
        """(H, W, 4) float32, top row first: unorm8 values / 255, or the HDR values."""
        return self.device.read_color_float()

    def read_depth(self) -> np.ndarray:
        """(H, W) float32 window depth, top row first (all 1.0 if never allocated); of a
        multisample buffer, sample 0 of each pixel (GL reads no depth from one: a blit
        to a single-sample buffer picks a sample, which one is the implementation's)."""
        return self.device.read_depth()

    def read_stencil(self) -> np.ndarray:
        """(H, W) uint8 stencil, top row first (all 0 if never allocated); of a
        multisample buffer, sample 0 of each pixel, as :meth:`read_depth`."""
        return self.device.read_stencil()

    def read_samples(self, buffer: str = "color") -> np.ndarray:
        """Every sample of ``buffer`` ("color", "depth" or "stencil"), top row first:
        (H, W, S, 4) uint8 colour (float32 for HDR), (H, W, S) float32 depth or uint8
        stencil, S = :attr:`samples` (GL's texelFetch of a multisample texture)."""
        if buffer not in ("color", "depth", "stencil"):
            raise ValueError(f"buffer: expected 'color', 'depth' or 'stencil', got {buffer!r}")
        return self.device.read_samples(buffer)

    def _repr_png_(self) -> bytes:
        """The colour buffer as :meth:`read_pixels` returns it (top row first, the resolve
        of a multisample buffer, HDR clamped), without alpha, as PNG bytes: what a
        notebook shows for a Context."""
        return png_bytes(self.read_pixels())

    def save_png(self, path, alpha: bool = False) -> None:
        """Write the colour buffer as a PNG through imageio, top row first: RGB, or RGBA
        with ``alpha=True`` (blending leaves alpha below 1 where a viewer would show
        the page through the image)."""
        import imageio.v3 as iio
        pixels = self.read_pixels()
        iio.imwrite(path, pixels if alpha else pixels[..., :3])


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b without NumPy's overflow warnings (the caller checks the result)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return a @ b


def matrix_argument(m) -> np.ndarray:
    """glLoadMatrixf's and glMultMatrixf's argument, a (4, 4) math matrix or 16 numbers
    in column-major order, as a (4, 4) float64 math matrix (checked: finite). Whatever
    rewrites a scene's matrix calls (softpipe.oracle.perturb) reads them this way too."""
    array = real_array("m", m).astype(np.float64)
    if array.shape == (4, 4):
        matrix = array
    elif array.shape == (16,):
        matrix = array.reshape(4, 4).T.copy()
    else:
        raise ValueError(f"m: expected a (4, 4) math matrix or 16 column-major numbers, "
                         f"got shape {array.shape}")
    if not np.all(np.isfinite(matrix)):
        raise ValueError("m: must be finite")
    return matrix
