"""The lecture's projected planar shadow (Vetített árnyék), RenderScene call for call.

``render_scene`` is the listing: ground, the lit jet, then with the depth test and
lighting off the jet again through the shadow matrix in the shadow colour, then the
light as a small yellow sphere. Its order differs from the lecture's text, which says
ground, then the shadow with the depth test off, then the rest: with the listing's
order the shadow paints over the jet wherever the two overlap on screen.
``render_scene_text_order`` follows the text; ``render_scene_done_right`` adds what the
lecture asks for beyond the listing: the shadow clipped to the ground with the stencil
buffer, and drawn once per pixel (the stencil is zeroed where a shadow fragment lands),
so a translucent shadow does not darken twice where the jet's triangles overlap.
``render_scene_cached`` is the slide's "better render it into a texture": the ground
with its shadow is rendered once into a :class:`ShadowTexture` from above and drawn as
a decal, re-rendered only when the light, the jet or the ground moves.

Vertices at or above the light's height map to w <= 0 (the "anti-shadow"): the clipper
removes them in homogeneous space, nothing is divided by w <= 0. ``examples/shadow.py``
writes any of the orders to a PNG.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from typing import Protocol

import numpy as np

import softpipe as sp
from softpipe.programs import DECAL
from softpipe.shapes import ground_square
from softpipe.textures import Texture2D
from softpipe.transforms import projected_shadow
from softpipe.validation import finite_vector, integer, optional_callable

GROUND_HALF_SIZE = 140.0
LIGHT_POSITION = np.array([-60.0, 120.0, -40.0, 1.0])       # a point light
X_ROT, Y_ROT = 20.0, 35.0
JET_ROTATION = (X_ROT, Y_ROT)
JET_HEIGHT = 45.0
SHADOW_RGBA = (0.0, 0.0, 0.0, 0.5)
EYE = (0.0, 160.0, 260.0)


def set_up_view(ctx: sp.Context, eye=EYE, aspect: float | None = None) -> None:
    """The camera and the light's material state the listing assumes; ``aspect`` is the
    viewport's width / height (default: the whole framebuffer's)."""
    ctx.clear_color(0.55, 0.7, 0.9, 1.0)
    ctx.clear_stencil(0)
    ctx.enable(sp.DEPTH_TEST)
    ctx.enable(sp.COLOR_MATERIAL)
    ctx.enable(sp.LIGHT0)
    ctx.enable(sp.NORMALIZE)
    ctx.matrix_mode(sp.PROJECTION)
    ctx.load_identity()
    ctx.perspective(45.0, ctx.width / ctx.height if aspect is None else aspect, 20.0, 1000.0)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.load_identity()
    ctx.look_at(eye, (0.0, 20.0, 0.0), (0.0, 1.0, 0.0))


def shadow_matrix(light=LIGHT_POSITION, height: float = 0.0) -> np.ndarray:
    """shadowMat: projection onto the ground y = height (0 in the listing) from the
    light, as the C array ``GLfloat shadowMat[4][4]`` that glMultMatrixf reads column by
    column.

    Parameters
    ----------
    light : (4,) float
        The light's homogeneous position (w = 1 a point light, 0 a directional one).
    height : float
        The ground plane's y.

    Returns
    -------
    (4, 4) float64
        The transpose of :func:`softpipe.transforms.projected_shadow`'s math matrix: row
        k is GL's column k, so ``np.ravel`` of it is the column-major array
        ``mult_matrix`` takes.
    """
    return projected_shadow((0.0, 1.0, 0.0, -height), light).T.copy()


def DrawGround(ctx: sp.Context) -> None:
    ctx.color(0.35, 0.6, 0.3)
    ctx.draw(_ground())


def DrawJet(ctx: sp.Context, shadow: bool, model: sp.Mesh | None = None,
            figure: Callable[[sp.Context], None] | None = None) -> None:
    """The jet (or ``model`` in its place) in its colours, or (shadow=True) without them,
    in the shadow colour; ``figure(ctx)``, when given, draws the lit jet instead (a
    program's draw: a textured ``model``)."""
    if figure is not None and not shadow:
        figure(ctx)
        return
    jet = jet_mesh() if model is None else model
    if shadow:
        ctx.color(*SHADOW_RGBA)
        jet = sp.Mesh(jet.positions, jet.triangles, normals=jet.normals)
    ctx.draw(jet)


def solid_sphere(ctx: sp.Context, radius: float) -> None:
    """glutSolidSphere(radius, 10, 10)."""
    ctx.draw(_sphere(radius))


@lru_cache(maxsize=1)
def _ground() -> sp.Mesh:
    return ground_square(GROUND_HALF_SIZE)


@lru_cache(maxsize=1)
def jet_mesh() -> sp.Mesh:
    """A jet of trimesh primitives, nose along -z, JET_HEIGHT above the ground."""
    import trimesh  # here, not at import: 0.1 s of every start
    rotate = trimesh.transformations.rotation_matrix
    parts = [
        (trimesh.creation.capsule(70.0, 7.0, count=[16, 16]), (0, 0, 0), (0.75, 0.75, 0.8)),
        (trimesh.creation.box((90.0, 2.0, 22.0)), (0, -1, 5), (0.6, 0.62, 0.7)),         # wings
        (trimesh.creation.box((34.0, 1.5, 9.0)), (0, 0, 34), (0.6, 0.62, 0.7)),          # tailplane
        (trimesh.creation.box((1.5, 16.0, 12.0)), (0, 9, 34), (0.8, 0.2, 0.2)),          # fin
        (trimesh.creation.cone(7.0, 14.0, transform=rotate(np.pi, (1, 0, 0))), (0, 0, -35),
         (0.3, 0.3, 0.35)),                                                             # nose
    ]
    meshes = []
    for mesh, offset, rgb in parts:
        mesh = mesh.copy()
        mesh.apply_translation(offset)
        # a trimesh.creation mesh has ColorVisuals (trimesh types visual as any kind)
        mesh.visual.vertex_colors = np.tile(  # type: ignore[union-attr]
            np.append(np.rint(np.array(rgb) * 255), 255).astype(np.uint8),
            (len(mesh.vertices), 1))
        meshes.append(mesh)
    jet = trimesh.util.concatenate(meshes)
    jet.apply_translation((0.0, JET_HEIGHT, 0.0))
    return sp.as_mesh(jet)


@lru_cache(maxsize=4)
def _sphere(radius: float) -> sp.Mesh:
    import trimesh
    return sp.as_mesh(trimesh.creation.uv_sphere(radius, count=(10, 10)))


def render_scene(ctx: sp.Context, light=LIGHT_POSITION, model: sp.Mesh | None = None,
                 figure: Callable[[sp.Context], None] | None = None) -> None:
    """RenderScene, the listing's order.

    Parameters
    ----------
    ctx : Context
        Set up by :func:`set_up_view`.
    light : (4,) float
        The light's position, world space (default ``LIGHT_POSITION``).
    model : Mesh, optional
        Replaces the jet.
    figure : callable(ctx), optional
        Draws the lit jet (DrawJet(FALSE)) in its place, for example ``ctx.draw(model,
        program, ...)``; the shadow pass draws ``model``'s triangles.
    """
    optional_callable("figure", figure)
    light = np.asarray(light, dtype=float)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)    # glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    DrawGround(ctx)                                          # DrawGround();
    ctx.push_matrix()                                        # glPushMatrix();
    ctx.enable(sp.LIGHTING)                                  #   glEnable(GL_LIGHTING);
    ctx.light(sp.LIGHT0, sp.POSITION, light)                 #   glLightfv(GL_LIGHT0, GL_POSITION, lightPos);
    ctx.rotate(X_ROT, 1.0, 0.0, 0.0)                         #   glRotatef(xRot, 1.0f, 0.0f, 0.0f);
    ctx.rotate(Y_ROT, 0.0, 1.0, 0.0)                         #   glRotatef(yRot, 0.0f, 1.0f, 0.0f);
    DrawJet(ctx, False, model, figure)                       #   DrawJet(FALSE);
    ctx.pop_matrix()                                         # glPopMatrix();
    ctx.disable(sp.DEPTH_TEST)                               # glDisable(GL_DEPTH_TEST);
    ctx.disable(sp.LIGHTING)                                 # glDisable(GL_LIGHTING);
    ctx.push_matrix()                                        # glPushMatrix();
    ctx.mult_matrix(np.ravel(shadow_matrix(light)))          #   glMultMatrixf((GLfloat *)shadowMat);
    ctx.rotate(X_ROT, 1.0, 0.0, 0.0)                         #   glRotatef(xRot, 1.0f, 0.0f, 0.0f);
    ctx.rotate(Y_ROT, 0.0, 1.0, 0.0)                         #   glRotatef(yRot, 0.0f, 1.0f, 0.0f);
    DrawJet(ctx, True, model)                                #   DrawJet(TRUE);
    ctx.pop_matrix()                                         # glPopMatrix();
    ctx.push_matrix()                                        # glPushMatrix();
    ctx.translate(light[0], light[1], light[2])              #   glTranslatef(lightPos[0], lightPos[1], lightPos[2]);
    ctx.color_ub(255, 255, 0)                                #   glColor3ub(255, 255, 0);
    solid_sphere(ctx, 5.0)                                   #   glutSolidSphere(5.0f, 10, 10);
    ctx.pop_matrix()                                         # glPopMatrix();
    ctx.enable(sp.DEPTH_TEST)                                # glEnable(GL_DEPTH_TEST);


def _jet_rotation(ctx: sp.Context, rotation) -> None:
    ctx.rotate(rotation[0], 1.0, 0.0, 0.0)
    ctx.rotate(rotation[1], 0.0, 1.0, 0.0)


def _draw_shadow(ctx: sp.Context, light: np.ndarray, model: sp.Mesh | None = None,
                 rotation=JET_ROTATION, height: float = 0.0) -> None:
    ctx.push_matrix()
    ctx.mult_matrix(np.ravel(shadow_matrix(light, height)))
    _jet_rotation(ctx, rotation)
    DrawJet(ctx, True, model)
    ctx.pop_matrix()


def _draw_lit_jet_and_light(ctx: sp.Context, light: np.ndarray, model: sp.Mesh | None = None,
                            rotation=JET_ROTATION) -> None:
    ctx.push_matrix()
    ctx.enable(sp.LIGHTING)
    ctx.light(sp.LIGHT0, sp.POSITION, light)
    _jet_rotation(ctx, rotation)
    DrawJet(ctx, False, model)
    ctx.pop_matrix()
    ctx.disable(sp.LIGHTING)
    ctx.push_matrix()
    ctx.translate(light[0], light[1], light[2])
    ctx.color_ub(255, 255, 0)
    solid_sphere(ctx, 5.0)
    ctx.pop_matrix()


def render_scene_text_order(ctx: sp.Context, light=LIGHT_POSITION,
                            model: sp.Mesh | None = None) -> None:
    """The lecture's text: ground, the shadow with the depth test off, then the rest.
    Parameters as for :func:`render_scene`."""
    light = np.asarray(light, dtype=float)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    DrawGround(ctx)
    ctx.disable(sp.DEPTH_TEST)
    _draw_shadow(ctx, light, model)
    ctx.enable(sp.DEPTH_TEST)
    _draw_lit_jet_and_light(ctx, light, model)


def _ground_and_clipped_shadow(ctx: sp.Context, light: np.ndarray, model: sp.Mesh | None = None,
                               rotation=JET_ROTATION, centre=(0.0, 0.0, 0.0)) -> None:
    """Clear, the ground (centred on ``centre``) writing stencil 1, then the shadow
    blended once per pixel where the stencil is 1, which it zeroes."""
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
    ctx.enable(sp.STENCIL_TEST)
    ctx.stencil_func(sp.ALWAYS, 1, 0xFF)
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.REPLACE)
    ctx.push_matrix()
    ctx.translate(*centre)
    DrawGround(ctx)
    ctx.pop_matrix()
    ctx.disable(sp.DEPTH_TEST)
    ctx.stencil_func(sp.EQUAL, 1, 0xFF)
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.ZERO)
    ctx.enable(sp.BLEND)
    ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)
    _draw_shadow(ctx, light, model, rotation, height=centre[1])
    ctx.disable(sp.BLEND)
    ctx.disable(sp.STENCIL_TEST)
    ctx.enable(sp.DEPTH_TEST)


def render_scene_done_right(ctx: sp.Context, light=LIGHT_POSITION,
                            model: sp.Mesh | None = None) -> None:
    """The text's order, the shadow translucent, clipped to the ground by the stencil
    buffer and drawn once per pixel: the ground writes stencil 1, a shadow fragment
    passes only where the stencil is 1 and zeroes it. Parameters as for
    :func:`render_scene`."""
    light = np.asarray(light, dtype=float)
    _ground_and_clipped_shadow(ctx, light, model)
    _draw_lit_jet_and_light(ctx, light, model)


class ShadowTexture:
    """The ground with the jet's shadow, rendered into a texture and kept until the light,
    the jet (its model or rotation) or the ground moves (section 4: "better render it
    into a texture and redraw only when the light, the occluder or the receiver moves").

    The texture is drawn on a Context with ``device`` (None: softpipe's pipeline;
    :class:`softpipe.gl.GLDevice` for OpenGL, as ``Context(..., device=...)``) from
    straight above, an orthographic view of exactly the ground square: the ground writes
    stencil 1 and the projected jet is blended once per pixel where the stencil is 1, so
    the shadow is clipped to the receiver. It is read back with ``read_pixels_float``
    and stored bottom row first, as glCopyTexImage2D takes the framebuffer: texel
    (i, j) is the ground point x = cx - h + (i + 1/2) 2h / size,
    z = cz + h - (j + 1/2) 2h / size, i.e. s = (x - cx + h) / 2h, t = (h - z + cz) / 2h.
    ``renders`` counts the renders.

    Parameters
    ----------
    size : int
        The texture's side in texels (default 1024).
    device : device class or factory, optional
        Passed to ``Context(size, size, device=device)``; None is softpipe's pipeline.
    """

    def __init__(self, size: int = 1024, device=None):
        self.size = integer("size", size, minimum=1)
        if device is not None and not callable(device):
            raise TypeError(f"device: expected a device class or factory, got {device!r}")
        self.device = device
        self.renders = 0
        self._pose: tuple | None = None
        self._model: sp.Mesh | None = None
        self._texture: Texture2D | None = None

    def texture(self, light=LIGHT_POSITION, model: sp.Mesh | None = None,
                rotation=JET_ROTATION, centre=(0.0, 0.0, 0.0)) -> Texture2D:
        """The ground texture for this light, jet model, rotation and ground centre;
        rendered only when one of them differs from the last call's.

        Parameters
        ----------
        light : (4,) float
            The light's position, world space.
        model : Mesh, optional
            Replaces the jet (compared by identity).
        rotation : (2,) float
            The jet's rotation, degrees about x, then y.
        centre : (3,) float
            The centre of the ground square.

        Returns
        -------
        Texture2D
            (size, size, 4) float32 texels, CLAMP_TO_EDGE, LINEAR, row 0 at t = 0.
        """
        light = finite_vector("light", light, 4)
        rotation = tuple(finite_vector("rotation", rotation, 2))
        centre = tuple(finite_vector("centre", centre, 3))
        pose = (tuple(light), rotation, centre)
        if self._texture is None or pose != self._pose or model is not self._model:
            self._texture = self._render(light, model, rotation, centre)
            self._pose, self._model = pose, model
            self.renders += 1
        return self._texture

    def _render(self, light, model, rotation, centre) -> Texture2D:
        ctx = sp.Context(self.size, self.size, device=self.device)
        h = GROUND_HALF_SIZE
        ctx.matrix_mode(sp.PROJECTION)
        ctx.ortho(-h, h, -h, h, 0.5, 1.5)
        ctx.matrix_mode(sp.MODELVIEW)
        ctx.look_at(np.add(centre, (0.0, 1.0, 0.0)), centre, (0.0, 0.0, -1.0))
        _ground_and_clipped_shadow(ctx, light, model, rotation, centre)
        texels = ctx.read_pixels_float()[::-1]            # bottom row first: row 0 is t = 0
        return Texture2D(texels, wrap_s=sp.CLAMP_TO_EDGE, wrap_t=sp.CLAMP_TO_EDGE,
                         min_filter=sp.LINEAR, mag_filter=sp.LINEAR)


@lru_cache(maxsize=1)
def _textured_ground() -> sp.Mesh:
    """The ground square with ShadowTexture's texture coordinates."""
    ground, h = _ground(), GROUND_HALF_SIZE
    x, z = ground.positions[:, 0], ground.positions[:, 2]
    return sp.Mesh(ground.positions, ground.triangles, normals=ground.normals,
                   texcoords=np.column_stack([(x + h) / (2 * h), (h - z) / (2 * h)]))


class GroundTextureCache(Protocol):
    """What :func:`render_scene_cached` asks of its cache: a :class:`ShadowTexture`, or a
    stand-in with the same ``texture`` call."""

    def texture(self, light, model, rotation, centre, /) -> Texture2D: ...


def render_scene_cached(ctx: sp.Context, cache: GroundTextureCache, light=LIGHT_POSITION,
                        model: sp.Mesh | None = None, rotation=JET_ROTATION,
                        centre=(0.0, 0.0, 0.0)) -> None:
    """The text's order with the ground and its clipped shadow drawn as one texture from
    ``cache`` (rendered again only when the light, the jet or the ground moves), then the
    lit jet and the light.

    Parameters
    ----------
    ctx : Context
        Set up by :func:`set_up_view`.
    cache : ShadowTexture (or a stand-in, :class:`GroundTextureCache`)
    light : (4,) float
        The light's position, world space.
    model : Mesh, optional
        Replaces the jet.
    rotation : (2,) float
        The jet's rotation, degrees about x, then y.
    centre : (3,) float
        The centre of the ground square.
    """
    light = np.asarray(light, dtype=float)
    texture = cache.texture(light, model, rotation, centre)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.push_matrix()
    ctx.translate(*centre)
    ctx.draw(_textured_ground(), DECAL, textures={"decalMap": texture})
    ctx.pop_matrix()
    _draw_lit_jet_and_light(ctx, light, model, rotation)


ORDERS = {"listing": render_scene, "text": render_scene_text_order,
          "right": render_scene_done_right}
