"""Meshes as ``draw`` takes them: a ``trimesh.Trimesh`` or plain arrays.

A :class:`Mesh` holds the vertex attributes the programs read, each an (N, k) array,
and the triangles as (T, 3) vertex indices, counter-clockwise seen from the front
(GL's default ``front_face(CCW)``).
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

import numpy as np

from .validation import color_array, float_array, index_array


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh: vertex attributes and triangles, checked on construction.

    The mesh stores its own copy of every array, read-only (``flags.writeable`` is
    False), so what was checked is what is drawn: neither the caller's later edits nor
    writes through ``mesh.triangles`` can reach a draw. Arrays keep their dtype except
    the triangles (stored int64) and unsigned integer colours (stored float64, divided by
    2^b - 1); :meth:`attributes` gives the vertex attributes as float64. A mesh without
    vertices or triangles is valid and draws nothing (glDrawElements with count 0).

    Parameters
    ----------
    positions : (N, 3) or (N, 4) float or int array
        Object-space positions (w = 1 where there are three columns); finite.
    triangles : (T, 3) int array
        Vertex indices in [0, N), counter-clockwise seen from the front; stored int64.
    normals : (N, 3) float array, optional
    texcoords : (N, 2) float array, optional
        (s, t) per vertex.
    colors : (N, 3) or (N, 4) array, optional
        RGB(A) in [0, 1]: floats, or unsigned integers divided by 2^b - 1 as GL
        normalizes them (uint8 / 255, uint16 / 65535); signed integers are refused.
    """

    positions: np.ndarray
    triangles: np.ndarray
    normals: np.ndarray | None = None
    texcoords: np.ndarray | None = None
    colors: np.ndarray | None = None

    def __post_init__(self):
        positions = float_array("positions", self.positions, (None, (3, 4)))
        n = len(positions)
        set_ = object.__setattr__
        set_(self, "positions", _read_only(positions, self.positions))
        set_(self, "triangles", _read_only(index_array("triangles", self.triangles, n),
                                           self.triangles))
        for name, width in (("normals", 3), ("texcoords", 2), ("colors", (3, 4))):
            given = getattr(self, name)
            if given is not None:
                check = color_array if name == "colors" else float_array
                set_(self, name, _read_only(check(name, given, (n, width)), given))

    def attributes(self) -> dict[str, np.ndarray]:
        """The vertex attributes as a vertex program receives them, read-only (GLSL's
        ``in`` variables cannot be assigned either): a program that writes into one gets
        NumPy's "read-only" ValueError instead of changing the mesh. Read-only views cost
        nothing per draw, where copies would cost a pass over every attribute.

        Returns
        -------
        dict of str to ndarray
            ``"position"`` (N, 4) float64 (w = 1 added to three columns), and where the
            mesh has them ``"normal"`` (N, 3), ``"texcoord"`` (N, 2) and ``"color"``
            (N, 4) float64 (alpha 1 added to RGB).
        """
        position = self.positions.astype(np.float64, copy=False)
        if position.shape[1] == 3:
            position = np.concatenate([position, np.ones((len(position), 1))], axis=1)
        attributes = {"position": position}
        if self.normals is not None:
            attributes["normal"] = self.normals.astype(np.float64, copy=False)
        if self.texcoords is not None:
            attributes["texcoord"] = self.texcoords.astype(np.float64, copy=False)
        if self.colors is not None:
            colors = self.colors.astype(np.float64, copy=False)
            if colors.shape[1] == 3:
                colors = np.concatenate([colors, np.ones((len(colors), 1))], axis=1)
            attributes["color"] = colors
        for array in attributes.values():
            array.flags.writeable = False          # views of the mesh's arrays already are
        return attributes


def _read_only(array: np.ndarray, given) -> np.ndarray:
    """``array`` (checked from ``given``) as the mesh's own read-only array: copied unless
    checking already made it anew (from a list, or by a change of dtype)."""
    if array is given or not array.flags.owndata:
        array = np.array(array)                    # a plain ndarray, even of a subclass
    array.flags.writeable = False
    return array


def as_mesh(mesh) -> Mesh:
    """A :class:`Mesh` from a Mesh, a ``trimesh.Trimesh`` or a dict of the same fields.

    From a Trimesh: vertices, faces, vertex normals, UVs of a texture visual and colours
    of a per-vertex colour visual (face colours and the default grey are not taken).

    Parameters
    ----------
    mesh : Mesh, trimesh.Trimesh or dict
        A dict has :class:`Mesh`'s fields as keys (``positions``, ``triangles`` and any
        of ``normals``, ``texcoords``, ``colors``).

    Returns
    -------
    Mesh
        ``mesh`` itself if it is one.
    """
    if isinstance(mesh, Mesh):
        return mesh
    if isinstance(mesh, dict):
        unknown = set(mesh) - {"positions", "triangles", "normals", "texcoords", "colors"}
        if unknown:
            raise ValueError(f"mesh: unknown fields {sorted(unknown)}")
        return Mesh(**mesh)
    try:
        import trimesh
    except ImportError:  # pragma: no cover - trimesh is a dependency
        trimesh = None  # type: ignore[assignment]  # the optional-import idiom
    if trimesh is not None and isinstance(mesh, trimesh.Trimesh):
        # a Trimesh's visual is never None (its setter makes ColorVisuals of None), and
        # .kind tells ColorVisuals from TextureVisuals: trimesh's types say neither
        visual = mesh.visual
        uv = getattr(visual, "uv", None) if visual.kind == "texture" else None  # type: ignore[union-attr]
        colors = visual.vertex_colors if visual.kind == "vertex" else None  # type: ignore[union-attr]
        normals = _vertex_normals(mesh) if len(mesh.faces) else None   # none to average
        return Mesh(mesh.vertices, mesh.faces, normals=normals, texcoords=uv, colors=colors)
    raise TypeError(f"mesh: expected a trimesh.Trimesh, a softpipe.Mesh or a dict, "
                    f"got {type(mesh).__name__}")


def _vertex_normals(mesh) -> np.ndarray:
    """The mesh's vertex normals: those it carries (read from its file, or computed
    before), else trimesh's angle-weighted normals.

    trimesh sums them with a SciPy sparse matrix; without SciPy (optional for trimesh and
    left out here: importing it adds ~0.4 s to a fresh process) it falls back to a Python
    loop that takes minutes at 300k triangles. Then the same sum is done here with
    np.bincount: n_v = normalize(sum over the faces at v of angle_v(f) n_f).
    """
    if "vertex_normals" in mesh._cache or importlib.util.find_spec("scipy") is not None:
        return mesh.vertex_normals
    from trimesh.triangles import angles
    weighted = mesh.face_normals[:, None, :] * angles(mesh.triangles)[:, :, None]  # (T, 3, 3)
    corners = mesh.faces.ravel()
    summed = np.stack([np.bincount(corners, weights=weighted[:, :, axis].ravel(),
                                   minlength=len(mesh.vertices)) for axis in range(3)], axis=1)
    length = np.linalg.norm(summed, axis=1, keepdims=True)
    return np.divide(summed, length, out=np.zeros_like(summed), where=length > 0)
