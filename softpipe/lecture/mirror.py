"""The lecture's planar mirror with the stencil buffer (Sík tükröződés), call for call.

Each softpipe call stands where the listing has its GL call, with that call quoted
beside it. One call is added, marked: after glPopMatrix the light is positioned again,
since GL keeps a light where glLightfv put it (in eye coordinates), and the floor and
the figure would otherwise be lit by the mirrored light from below the floor. What the
listing leaves to its scene functions is here too: ``drawFloor`` (a square of the plane
y = 0), ``drawNinja`` (a stand-in figure built from trimesh primitives, standing just
above the floor) and ``setLightSourcePositions``. ``examples/mirror.py`` writes it to a
PNG; ``python -m softpipe.demo mirror`` turns the figure.

With ``culling=True`` back faces are culled, and the reflected pass culls front faces
instead: the mirror matrix S(1, -1, 1) has determinant -1 and turns every front face
clockwise on screen (the lecture's warning). With ``plane=TILTED_MIRROR`` the mirror is
the same square turned into that plane beside the figure, and glScalef's place is taken
by glMultMatrixf(M), the general mirror matrix M = F^-1 S(1, -1, 1) F in its stable
Householder form (:func:`softpipe.transforms.planar_reflection`).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import numpy as np

import softpipe as sp
from softpipe.shapes import ground_square
from softpipe.transforms import planar_reflection
from softpipe.validation import optional_callable

FLOOR_HALF_SIZE = 1.6
LIGHT_POSITION = (1.5, 3.0, 2.0, 1.0)
EYE = (0.0, 2.2, 4.6)
TILTED_MIRROR = ((1.0, 0.25, 0.7), (-1.4, 1.9, -0.7))
"""(normal, point) of the tilted mirror, to the figure's right (the viewer's left),
turned toward it and leaning back; the figure stands wholly in front of it (a reflected
point behind the mirror would show in it: the stencil clips to the mirror's outline on
screen, not to its half-space)."""


def set_up_view(ctx: sp.Context) -> None:
    """Camera, light and material state the listing assumes is already set."""
    ctx.clear_color(0.05, 0.05, 0.1, 1.0)
    ctx.clear_stencil(0)
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT | sp.STENCIL_BUFFER_BIT)
    ctx.matrix_mode(sp.PROJECTION)
    ctx.load_identity()
    ctx.perspective(40.0, ctx.width / ctx.height, 0.1, 30.0)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.load_identity()
    ctx.look_at(EYE, (0.0, 0.3, 0.0), (0.0, 1.0, 0.0))
    ctx.enable(sp.LIGHTING)
    ctx.enable(sp.LIGHT0)
    ctx.enable(sp.COLOR_MATERIAL)        # glColor sets ambient and diffuse, alpha included
    ctx.enable(sp.NORMALIZE)


def setLightSourcePositions(ctx: sp.Context) -> None:
    ctx.light(sp.LIGHT0, sp.POSITION, LIGHT_POSITION)     # glLightfv(GL_LIGHT0, GL_POSITION, ...)


def drawFloor(ctx: sp.Context, plane=None) -> None:
    """The square of y = 0, or with ``plane`` = (normal, point) that square turned into
    the plane (+y onto the normal, the origin onto the point)."""
    if plane is None:
        ctx.draw(_floor())
        return
    ctx.push_matrix()
    ctx.mult_matrix(plane_frame(*plane))
    ctx.draw(_floor())
    ctx.pop_matrix()


def plane_frame(normal, point) -> np.ndarray:
    """A rigid motion taking the plane y = 0 to the plane through ``point`` with
    ``normal``: columns x', n, z' (an orthonormal basis around n) and the point.

    Parameters
    ----------
    normal : (3,) float, any nonzero length
    point : (3,) float

    Returns
    -------
    (4, 4) float64
        A math matrix (column vectors), for ``Context.mult_matrix``.
    """
    n = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    z = np.cross(helper, n)
    z /= np.linalg.norm(z)
    frame = np.eye(4)
    frame[:3, 0], frame[:3, 1], frame[:3, 2] = np.cross(n, z), n, z
    frame[:3, 3] = point
    return frame


def drawNinja(ctx: sp.Context, model: sp.Mesh | None = None,
              figure: Callable[[sp.Context], None] | None = None) -> None:
    """The stand-in figure, or ``model`` in its place (``python -m softpipe.demo --mesh``),
    or what ``figure(ctx)`` draws (a program's draw: a textured object)."""
    if figure is not None:
        figure(ctx)
    else:
        ctx.draw(ninja_mesh() if model is None else model)


@lru_cache(maxsize=1)
def _floor() -> sp.Mesh:
    return ground_square(FLOOR_HALF_SIZE)


@lru_cache(maxsize=1)
def ninja_mesh() -> sp.Mesh:
    """A figure of trimesh primitives in vertex colours: legs, body, belt, head, arms, a
    sword; its feet are 0.05 above the floor."""
    import trimesh  # here, not at import: 0.1 s of every start
    def part(mesh, offset, rgb, rotation=None):
        if rotation is not None:
            mesh.apply_transform(rotation)
        mesh.apply_translation(offset)
        rgba = np.append(np.rint(np.array(rgb) * 255), 255).astype(np.uint8)
        mesh.visual.vertex_colors = np.tile(rgba, (len(mesh.vertices), 1))
        return mesh
    tilt = trimesh.transformations.rotation_matrix
    upright = tilt(np.pi / 2, (1, 0, 0))                     # trimesh capsules run along z
    parts = [
        part(trimesh.creation.capsule(0.5, 0.09), (-0.14, 0.39, 0), (0.15, 0.15, 0.2), upright),
        part(trimesh.creation.capsule(0.5, 0.09), (0.14, 0.39, 0), (0.15, 0.15, 0.2), upright),
        part(trimesh.creation.box((0.5, 0.6, 0.3)), (0, 1.0, 0), (0.2, 0.2, 0.3)),
        part(trimesh.creation.box((0.52, 0.08, 0.32)), (0, 0.78, 0), (0.8, 0.1, 0.1)),
        part(trimesh.creation.icosphere(3, 0.2), (0, 1.5, 0), (0.85, 0.7, 0.55)),
        part(trimesh.creation.box((0.42, 0.07, 0.05)), (0, 1.53, 0.18), (0.1, 0.1, 0.1)),
        part(trimesh.creation.capsule(0.45, 0.07), (-0.36, 1.05, 0.1), (0.15, 0.15, 0.2),
             tilt(0.4, (0, 0, 1)) @ upright),
        part(trimesh.creation.capsule(0.45, 0.07), (0.36, 1.05, 0.1), (0.15, 0.15, 0.2),
             tilt(-0.4, (0, 0, 1)) @ upright),
        part(trimesh.creation.box((0.05, 1.1, 0.03)), (0.5, 1.2, 0.3), (0.8, 0.82, 0.88),
             tilt(-0.6, (0, 0, 1))),
    ]
    figure = trimesh.util.concatenate(parts)
    figure.apply_translation((0, 0.05 - figure.bounds[0][1], 0))
    return sp.as_mesh(figure)


def mirror(ctx: sp.Context, culling: bool = False, model: sp.Mesh | None = None,
           plane=None, figure: Callable[[sp.Context], None] | None = None) -> None:
    """The listing.

    Parameters
    ----------
    ctx : Context
        Set up by :func:`set_up_view` (or the caller's own camera and light state).
    culling : bool
        CULL_FACE on, and the reflected pass culls FRONT.
    model : Mesh, optional
        Replaces the figure (drawNinja).
    plane : ((3,), (3,)) floats, optional
        ``(normal, point)``: the mirror is that plane's square, reflected through
        M = planar_reflection(normal, point) (for example :data:`TILTED_MIRROR`).
    figure : callable(ctx), optional
        Draws the figure in drawNinja's place, both times, under the listing's state (for
        example ``ctx.draw(mesh, program, ...)``: a textured object with its program).
    """
    optional_callable("figure", figure)
    if culling:
        ctx.enable(sp.CULL_FACE)
    ctx.disable(sp.DEPTH_TEST)                               # glDisable(GL_DEPTH_TEST);
    ctx.color_mask(False, False, False, False)               # glColorMask(GL_FALSE, ...);
    ctx.enable(sp.STENCIL_TEST)                              # glEnable(GL_STENCIL_TEST);
    ctx.stencil_op(sp.REPLACE, sp.REPLACE, sp.REPLACE)       # glStencilOp(GL_REPLACE, ...);
    ctx.stencil_func(sp.ALWAYS, 1, 0xFFFFFFFF)               # glStencilFunc(GL_ALWAYS, 1, 0xffffffff);
    drawFloor(ctx, plane)                                    # drawFloor();
    ctx.color_mask(True, True, True, True)                   # glColorMask(GL_TRUE, ...);
    ctx.enable(sp.DEPTH_TEST)                                # glEnable(GL_DEPTH_TEST);
    ctx.stencil_func(sp.EQUAL, 1, 0xFFFFFFFF)                # glStencilFunc(GL_EQUAL, 1, 0xffffffff);
    ctx.stencil_op(sp.KEEP, sp.KEEP, sp.KEEP)                # glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    ctx.push_matrix()                                        # glPushMatrix();
    if plane is None:
        ctx.scale(1.0, -1.0, 1.0)                            # glScalef(1.0, -1.0, 1.0);
    else:
        ctx.mult_matrix(planar_reflection(*plane))           #   (tilted: glMultMatrixf(M))
    if culling:
        ctx.cull_face(sp.FRONT)                              #   (the culling flip)
    setLightSourcePositions(ctx)                             # setLightSourcePositions();
    drawNinja(ctx, model, figure)                            # drawNinja();
    if culling:
        ctx.cull_face(sp.BACK)
    ctx.pop_matrix()                                         # glPopMatrix();
    setLightSourcePositions(ctx)                             #   (added: the unmirrored light)
    ctx.disable(sp.STENCIL_TEST)                             # glDisable(GL_STENCIL_TEST);
    ctx.enable(sp.BLEND)                                     # glEnable(GL_BLEND);
    ctx.blend_func(sp.SRC_ALPHA, sp.ONE_MINUS_SRC_ALPHA)     # glBlendFunc(GL_SRC_ALPHA, ...);
    ctx.color(0.7, 0.0, 0.0, 0.40)                           # glColor4f(0.7, 0.0, 0.0, 0.40);
    drawFloor(ctx, plane)                                    # drawFloor();
    ctx.disable(sp.BLEND)                                    # glDisable(GL_BLEND);
    drawNinja(ctx, model, figure)                            # drawNinja();
