"""The reflection program (C7E1v / C7E2f, cube map) drawn with WebGPU through wgpu-py:
a second GPU API beside softpipe's GL twin, needing only NumPy and wgpu.

It draws with ``reflection.wgsl`` beside this file, following GL's rules where WebGPU's
differ (the shader's header says which): a draw here and the same draw in softpipe (or
GL) give the same image, top row first as ``softpipe.Context.read_pixels`` returns it.

- textures are uploaded as rgba32float (the ``float32-filterable`` feature), exactly
  the float32 texels softpipe samples, every mip level given explicitly (none generated);
  row 0 first, so it is t = 0 in both APIs; cube faces in GL's order +X, -X, +Y, -Y,
  +Z, -Z as layers 0-5, bound both as a 2D array (read face by face, as GL without
  GL_TEXTURE_CUBE_MAP_SEAMLESS) and as a cube (for a ``seamless`` map);
- GL sampler state becomes a WebGPU sampler (:func:`sampler_state`): NEAREST and LINEAR
  minification read level 0 only, the *_MIPMAP_* filters the whole chain;
- the colour target is rgba8unorm, the depth buffer depth32float with LESS, triangles
  counter-clockwise in front (NDC y is up in WebGPU as in GL, so no winding flips).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SHADER = Path(__file__).with_name("reflection.wgsl")

# GL enums (glTexParameter values) of the sampler state a texture carries
NEAREST, LINEAR = 0x2600, 0x2601
NEAREST_MIPMAP_NEAREST, LINEAR_MIPMAP_NEAREST = 0x2700, 0x2701
NEAREST_MIPMAP_LINEAR, LINEAR_MIPMAP_LINEAR = 0x2702, 0x2703
REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT = 0x2901, 0x812F, 0x8370

GL_NAMES = {"NEAREST": NEAREST, "LINEAR": LINEAR, "NEAREST_MIPMAP_NEAREST": NEAREST_MIPMAP_NEAREST,
            "LINEAR_MIPMAP_NEAREST": LINEAR_MIPMAP_NEAREST,
            "NEAREST_MIPMAP_LINEAR": NEAREST_MIPMAP_LINEAR,
            "LINEAR_MIPMAP_LINEAR": LINEAR_MIPMAP_LINEAR, "REPEAT": REPEAT,
            "CLAMP_TO_EDGE": CLAMP_TO_EDGE, "MIRRORED_REPEAT": MIRRORED_REPEAT}
"""The sampler enumerants by name (as a bundle's scene.json writes them)."""

_FILTERS = {NEAREST: "nearest", LINEAR: "linear"}
_MIN_FILTERS = {  # GL minification filter -> (min_filter, mipmap_filter, uses the chain)
    NEAREST: ("nearest", "nearest", False), LINEAR: ("linear", "nearest", False),
    NEAREST_MIPMAP_NEAREST: ("nearest", "nearest", True),
    LINEAR_MIPMAP_NEAREST: ("linear", "nearest", True),
    NEAREST_MIPMAP_LINEAR: ("nearest", "linear", True),
    LINEAR_MIPMAP_LINEAR: ("linear", "linear", True),
}
_WRAPS = {REPEAT: "repeat", CLAMP_TO_EDGE: "clamp-to-edge", MIRRORED_REPEAT: "mirror-repeat"}


class WgpuUnavailableError(RuntimeError):
    """wgpu-py is missing, or it finds no adapter (no Vulkan/Metal/D3D12 driver), or the
    adapter lacks what the renderer needs; the message says which."""


@dataclass(frozen=True)
class Texture:
    """A texture as GL holds it: ``levels`` (level 0 first) of float RGBA texels, each
    (H, W, 4) for a 2D texture or (6, N, N, 4) for a cube map (faces +X..-Z), row 0 at
    t = 0; GL sampler state as GL enums; ``seamless``: a cube map filtered across its
    face edges (GL_TEXTURE_CUBE_MAP_SEAMLESS)."""

    levels: Sequence[np.ndarray]
    min_filter: int = LINEAR
    mag_filter: int = LINEAR
    wrap_s: int = REPEAT
    wrap_t: int = REPEAT
    seamless: bool = False


@dataclass(frozen=True)
class Draw:
    """One glDrawElements of the reflection program: the mesh's vertex attributes
    (``positions`` (N, 4), ``normals`` (N, 3), ``texcoords`` (N, 2)), ``triangles``
    (T, 3) counter-clockwise in front; the uniforms ``modelViewProj`` and ``modelToWorld``
    (4, 4) as math matrices (column vectors), ``eyePositionW`` (3,), ``reflectivity``;
    the ``decal`` (2D) and ``environment`` (cube) textures; R per vertex or
    ``per_fragment``; back faces culled when ``cull``."""

    positions: np.ndarray
    normals: np.ndarray
    texcoords: np.ndarray
    triangles: np.ndarray
    modelViewProj: np.ndarray
    modelToWorld: np.ndarray
    eyePositionW: np.ndarray
    reflectivity: float
    decal: Texture
    environment: Texture
    per_fragment: bool = False
    cull: bool = True
    depth_test: bool = True


def sampler_state(texture: Texture) -> tuple[dict, bool]:
    """The WebGPU sampler descriptor of a texture's GL sampler state, and whether the
    minification filter uses the mip chain (else only level 0 is uploaded)."""
    if texture.min_filter not in _MIN_FILTERS or texture.mag_filter not in _FILTERS:
        raise ValueError(f"texture: unknown GL filters {texture.min_filter:#x}, "
                         f"{texture.mag_filter:#x}")
    if texture.wrap_s not in _WRAPS or texture.wrap_t not in _WRAPS:
        raise ValueError(f"texture: unknown GL wrap modes {texture.wrap_s:#x}, "
                         f"{texture.wrap_t:#x}")
    min_filter, mipmap_filter, chain = _MIN_FILTERS[texture.min_filter]
    return dict(address_mode_u=_WRAPS[texture.wrap_s], address_mode_v=_WRAPS[texture.wrap_t],
                address_mode_w=_WRAPS[texture.wrap_t], mag_filter=_FILTERS[texture.mag_filter],
                min_filter=min_filter, mipmap_filter=mipmap_filter,
                lod_min_clamp=0.0, lod_max_clamp=32.0 if chain else 0.0), chain


def request_device():
    """A wgpu device with filterable rgba32float textures, on the first adapter wgpu
    offers (``WGPU_ADAPTER_NAME`` / ``VK_ICD_FILENAMES`` choose one); raises
    :class:`WgpuUnavailableError` saying why there is none."""
    try:
        import wgpu
    except ImportError as error:
        raise WgpuUnavailableError(f"wgpu-py is not installed ({error})") from error
    try:
        adapter = wgpu.gpu.request_adapter_sync(power_preference="high-performance")
    except Exception as error:  # wgpu-native reports a missing driver as a RuntimeError
        raise WgpuUnavailableError(f"wgpu {wgpu.__version__} found no adapter: "
                                   f"{error}") from error
    if adapter is None:
        raise WgpuUnavailableError(f"wgpu {wgpu.__version__} found no adapter")
    if "float32-filterable" not in adapter.features:
        raise WgpuUnavailableError(f"adapter {adapter.info['device']!r} "
                                   f"({adapter.info['backend_type']}) cannot filter "
                                   f"rgba32float textures (no float32-filterable)")
    return adapter.request_device_sync(required_features=["float32-filterable"])


def adapter_description(device) -> str:
    """The adapter's device, driver and backend, e.g. 'llvmpipe (LLVM 15.0.6, 256 bits),
    Mesa 22.3.6 (LLVM 15.0.6), Vulkan'."""
    info = device.adapter.info
    return f"{info['device']}, {info['description']}, {info['backend_type']}"


class ReflectionRenderer:
    """Draws :class:`Draw` s of the reflection program into an RGBA8 image; one device,
    shader module and pair of pipelines reused for every image."""

    def __init__(self, device=None):
        import wgpu

        self.wgpu = wgpu
        self.device = device if device is not None else request_device()
        self.module = self.device.create_shader_module(code=SHADER.read_text())
        self.pipelines: dict[tuple[bool, bool, bool, bool], object] = {}

    def _pipeline(self, per_fragment: bool, cull: bool, depth_test: bool, seamless: bool):
        key = (per_fragment, cull, depth_test, seamless)
        if key not in self.pipelines:
            suffix = "_per_fragment" if per_fragment else ""
            buffers = [dict(array_stride=4 * n, step_mode="vertex",
                            attributes=[dict(format=f"float32x{n}", offset=0,
                                             shader_location=k)])
                       for k, n in enumerate((4, 3, 2))]
            self.pipelines[key] = self.device.create_render_pipeline(
                layout="auto",
                vertex=dict(module=self.module, entry_point="vs_reflection" + suffix,
                            buffers=buffers),
                primitive=dict(topology="triangle-list", front_face="ccw",
                               cull_mode="back" if cull else "none"),
                depth_stencil=dict(format="depth32float", depth_write_enabled=depth_test,
                                   depth_compare="less" if depth_test else "always"),
                multisample=dict(count=1),
                fragment=dict(module=self.module, entry_point="fs_reflection" + suffix,
                              targets=[dict(format="rgba8unorm")],
                              constants=dict(SEAMLESS=seamless)))
        return self.pipelines[key]

    def _texture(self, texture: Texture, cube: bool):
        """Upload ``texture`` (rgba32float, level 0 or the whole chain) and make its
        views (a cube map's as a 2D array and as a cube) and its sampler."""
        descriptor, chain = sampler_state(texture)
        levels = [np.ascontiguousarray(level, dtype=np.float32) for level in
                  (texture.levels if chain else texture.levels[:1])]
        layers = [level[None] if not cube else level for level in levels]
        height, width = layers[0].shape[1:3]
        gpu_texture = self.device.create_texture(
            size=(width, height, 6 if cube else 1), format="rgba32float",
            usage=self.wgpu.TextureUsage.TEXTURE_BINDING | self.wgpu.TextureUsage.COPY_DST,
            mip_level_count=len(layers))
        for k, level in enumerate(layers):
            self.device.queue.write_texture(
                dict(texture=gpu_texture, mip_level=k, origin=(0, 0, 0)), level,
                dict(offset=0, bytes_per_row=16 * level.shape[2],
                     rows_per_image=level.shape[1]),
                (level.shape[2], level.shape[1], level.shape[0]))
        views = ([gpu_texture.create_view(dimension=d) for d in ("2d-array", "cube")]
                 if cube else [gpu_texture.create_view(dimension="2d")])
        return views, self.device.create_sampler(**descriptor)

    def _buffer(self, array: np.ndarray, usage):
        return self.device.create_buffer_with_data(data=array, usage=usage)

    def render(self, width: int, height: int, draws: Sequence[Draw],
               clear_color: Sequence[float] = (0.0, 0.0, 0.0, 0.0)) -> np.ndarray:
        """Clear colour and depth (1.0), draw ``draws`` in order; returns (H, W, 4)
        uint8, top row first."""
        usage = self.wgpu.TextureUsage
        target = self.device.create_texture(size=(width, height, 1), format="rgba8unorm",
                                            usage=usage.RENDER_ATTACHMENT | usage.COPY_SRC)
        depth = self.device.create_texture(size=(width, height, 1), format="depth32float",
                                           usage=usage.RENDER_ATTACHMENT)
        encoder = self.device.create_command_encoder()
        pass_ = encoder.begin_render_pass(
            color_attachments=[dict(view=target.create_view(), clear_value=tuple(clear_color),
                                    load_op="clear", store_op="store")],
            depth_stencil_attachment=dict(view=depth.create_view(), depth_clear_value=1.0,
                                          depth_load_op="clear", depth_store_op="store"))
        keep = []                       # the buffers and textures live until submitted
        for draw in draws:
            pipeline = self._pipeline(bool(draw.per_fragment), bool(draw.cull),
                                      bool(draw.depth_test), bool(draw.environment.seamless))
            uniforms = np.zeros(36, np.float32)
            uniforms[0:16] = np.asarray(draw.modelViewProj, np.float64).T.ravel()
            uniforms[16:32] = np.asarray(draw.modelToWorld, np.float64).T.ravel()
            uniforms[32:35] = draw.eyePositionW
            uniforms[35] = draw.reflectivity
            (decal_view,), decal_sampler = self._texture(draw.decal, cube=False)
            (faces_view, cube_view), env_sampler = self._texture(draw.environment, cube=True)
            uniform_buffer = self._buffer(uniforms, self.wgpu.BufferUsage.UNIFORM)
            bind_group = self.device.create_bind_group(
                layout=pipeline.get_bind_group_layout(0),
                entries=[dict(binding=0, resource=dict(buffer=uniform_buffer)),
                         dict(binding=1, resource=decal_view),
                         dict(binding=2, resource=decal_sampler),
                         dict(binding=3, resource=faces_view),
                         dict(binding=4, resource=env_sampler),
                         dict(binding=5, resource=cube_view)])
            vertex = self.wgpu.BufferUsage.VERTEX
            buffers = [self._buffer(np.ascontiguousarray(a, np.float32), vertex)
                       for a in (draw.positions, draw.normals, draw.texcoords)]
            indices = self._buffer(np.ascontiguousarray(draw.triangles, np.uint32).ravel(),
                                   self.wgpu.BufferUsage.INDEX)
            pass_.set_pipeline(pipeline)
            pass_.set_bind_group(0, bind_group)
            for slot, buffer in enumerate(buffers):
                pass_.set_vertex_buffer(slot, buffer)
            pass_.set_index_buffer(indices, "uint32")
            pass_.draw_indexed(3 * len(draw.triangles))
            keep += [uniform_buffer, indices, *buffers, bind_group]
        pass_.end()
        self.device.queue.submit([encoder.finish()])
        data = self.device.queue.read_texture(
            dict(texture=target, mip_level=0, origin=(0, 0, 0)),
            dict(offset=0, bytes_per_row=4 * width, rows_per_image=height), (width, height, 1))
        return np.frombuffer(data, np.uint8).reshape(height, width, 4).copy()

