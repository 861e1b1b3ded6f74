"""Meshes as ``draw`` takes them: a ``trimesh.Trimesh`` or ``trimesh.Scene``, or plain arrays.

A :class:`Mesh` holds the vertex attributes the programs read, each an (N, k) array,
and the triangles as (T, 3) vertex indices, counter-clockwise seen from the front
(GL's default ``front_face(CCW)``).
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

import numpy as np

from .validation import color_array, finite_scalar, float_array, index_array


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


def as_mesh(mesh, crease_angle: float | None = None) -> Mesh:
    """A :class:`Mesh` from a Mesh, a ``trimesh.Trimesh``, a ``trimesh.Scene`` or a dict
    of the same fields.

    From a Trimesh: vertices, faces, vertex normals, UVs of a texture visual and the
    colours of a colour visual, per vertex or per face (the default grey is not taken).
    Face colours are kept exact: each vertex is split into one per colour of the faces
    around it (done here in NumPy; trimesh's own face-to-vertex conversion needs SciPy
    and averages the colours). From a Scene (what ``trimesh.load`` of a GLB, glTF or
    multi-body file returns): every triangle mesh of its graph, moved by its node's
    transform, in one Mesh; texture coordinates only where every part has them, and
    trimesh's default grey for the parts without colours where other parts have some.

    Parameters
    ----------
    mesh : Mesh, trimesh.Trimesh, trimesh.Scene or dict
        A dict has :class:`Mesh`'s fields as keys (``positions``, ``triangles`` and any
        of ``normals``, ``texcoords``, ``colors``).
    crease_angle : float, optional
        Degrees in [0, 180], for trimesh meshes and scenes. Where given, normals are
        recomputed: a vertex is split along every edge whose faces meet at more than
        this angle (their normals differ by more), and normals are averaged only among
        the faces around it that are joined by smoother edges. 0 shades every face flat
        (a box from an STL file shows its faces); 180 gives the smooth normals. Normals
        a file carries are then not used.

    Returns
    -------
    Mesh
        ``mesh`` itself if it is one.
    """
    if crease_angle is not None:
        crease_angle = finite_scalar("crease_angle", crease_angle)
        if not 0.0 <= crease_angle <= 180.0:
            raise ValueError(f"crease_angle: expected degrees in [0, 180], got {crease_angle}")
    if isinstance(mesh, Mesh | dict) and crease_angle is not None:
        raise ValueError("crease_angle: applies to a trimesh.Trimesh or trimesh.Scene; a "
                         "Mesh or dict gives its own normals")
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
        return _from_trimesh(mesh, crease_angle)
    if trimesh is not None and isinstance(mesh, trimesh.Scene):
        return _from_scene(mesh, crease_angle)
    raise TypeError(f"mesh: expected a trimesh.Trimesh, a trimesh.Scene, a softpipe.Mesh "
                    f"or a dict, got {type(mesh).__name__}")


def _from_trimesh(mesh, crease_angle: float | None) -> Mesh:
    """:func:`as_mesh` of one Trimesh: its arrays as they are, or, with face colours or a
    crease angle, one vertex per distinct (vertex, normal, colour) of the face corners."""
    float_array("positions", mesh.vertices, (None, 3))          # finite, before normals
    visual = mesh.visual
    uv = getattr(visual, "uv", None) if visual.kind == "texture" else None
    colors = visual.vertex_colors if visual.kind == "vertex" else None
    if len(mesh.faces) == 0:                                   # no normals to average
        return Mesh(mesh.vertices, mesh.faces, texcoords=uv, colors=colors)
    if visual.kind != "face" and crease_angle is None:
        return Mesh(mesh.vertices, mesh.faces, normals=_vertex_normals(mesh), texcoords=uv,
                    colors=colors)
    corner_vertex = mesh.faces.ravel()                         # (3T,): corner 3f + i
    if crease_angle is None:
        corner_normals = _vertex_normals(mesh)[corner_vertex]
        key = corner_vertex.astype(np.int64)
    else:                                  # a group lies at one vertex: it is the key
        face_normals, corner_angles = _face_geometry(mesh)
        key = _smooth_groups(mesh.faces, mesh.face_adjacency, mesh.face_adjacency_edges,
                             face_normals, np.radians(crease_angle))
        corner_normals = _group_normals(face_normals, corner_angles, key)
    if visual.kind == "face":              # the uint8 RGBA as 32 more bits of the key
        colors = np.repeat(np.asarray(visual.face_colors, dtype=np.uint8), 3, axis=0)
        key = (key << 32) | colors.view(np.uint32).ravel().astype(np.int64)
    elif colors is not None:
        colors = np.asarray(colors)[corner_vertex]
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    return Mesh(mesh.vertices[corner_vertex[first]], inverse.reshape(-1, 3),
                normals=corner_normals[first],
                texcoords=None if uv is None else np.asarray(uv)[corner_vertex[first]],
                colors=None if colors is None else colors[first])


def _smooth_groups(faces: np.ndarray, adjacency: np.ndarray, shared_edges: np.ndarray,
                   face_normals: np.ndarray, crease: float) -> np.ndarray:
    """For each face corner (3f + i), the smallest corner of its smooth group: the
    corners at the same vertex whose faces are joined through edges of dihedral angle
    at most ``crease`` radians. Labels spread along those edges until they settle
    (each pass also follows labels of labels, so a fan of k faces takes ~log k passes)."""
    cosines = np.einsum("ij,ij->i", face_normals[adjacency[:, 0]], face_normals[adjacency[:, 1]])
    smooth = cosines >= np.cos(crease)                     # angle between normals <= crease
    pairs, shared = adjacency[smooth], shared_edges[smooth]                  # (E, 2) each
    # the corner of each face of a pair at each shared vertex: 4 corner pairs per edge
    ends = [3 * pairs[:, side, None] + np.argmax(
        faces[pairs[:, side]][:, None, :] == shared[:, :, None], axis=2) for side in (0, 1)]
    nodes, others = np.concatenate([e.ravel() for e in ends]), np.concatenate(
        [e.ravel() for e in ends[::-1]])                   # both directions of each pair
    order = np.argsort(nodes, kind="stable")
    nodes, others = nodes[order], others[order]
    starts = np.flatnonzero(np.diff(nodes, prepend=-1))    # each node's run of neighbours
    labels = np.arange(faces.size)
    if len(nodes) == 0:
        return labels
    heads = nodes[starts]
    while True:
        settled = labels.copy()
        settled[heads] = np.minimum(labels[heads], np.minimum.reduceat(labels[others], starts))
        settled = settled[settled]
        if np.array_equal(settled, labels):
            return labels
        labels = settled


def _group_normals(face_normals: np.ndarray, corner_angles: np.ndarray,
                   group: np.ndarray) -> np.ndarray:
    """Each corner's normal: the angle-weighted face normals of its smooth group summed
    (as trimesh weighs vertex normals), unit length (zero where they cancel)."""
    weighted = (face_normals[:, None, :] * corner_angles[:, :, None]).reshape(-1, 3)
    summed = np.stack([np.bincount(group, weights=weighted[:, axis], minlength=len(group))
                       for axis in range(3)], axis=1)[group]
    return _unit_rows(summed)


def _from_scene(scene, crease_angle: float | None) -> Mesh:
    """:func:`as_mesh` of a Scene: its triangle meshes, each in its node's place, as one."""
    import trimesh
    parts = []
    for node in scene.graph.nodes_geometry:
        transform, name = scene.graph[node]
        geometry = scene.geometry[name]
        if isinstance(geometry, trimesh.Trimesh) and len(geometry.faces):
            parts.append(_transformed(_from_trimesh(geometry, crease_angle), transform))
    if not parts:
        raise ValueError("mesh: the trimesh.Scene holds no triangles")
    texcoords = colors = None
    if all(part.texcoords is not None for part in parts):
        texcoords = np.concatenate([part.texcoords for part in parts])
    if any(part.colors is not None for part in parts):
        grey = trimesh.visual.DEFAULT_COLOR / 255.0
        colors = np.concatenate([part.attributes()["color"] if part.colors is not None
                                 else np.tile(grey, (len(part.positions), 1)) for part in parts])
    return Mesh(np.concatenate([part.positions for part in parts]),
                _concatenated_triangles(parts),
                normals=np.concatenate([part.normals for part in parts]),
                texcoords=texcoords, colors=colors)


def _concatenated_triangles(parts: list[Mesh]) -> np.ndarray:
    """The parts' triangles as indices into their concatenated vertices."""
    offsets = np.cumsum([0] + [len(part.positions) for part in parts])
    return np.concatenate([part.triangles + offsets[k] for k, part in enumerate(parts)])


def _transformed(mesh: Mesh, transform: np.ndarray) -> Mesh:
    """``mesh`` moved by a 4x4 affine ``transform``: positions by it, normals by its
    inverse transpose; a mirroring transform (negative determinant) also reverses each
    triangle, so the front stays counter-clockwise."""
    linear = transform[:3, :3]
    positions = mesh.positions[:, :3] @ linear.T + transform[:3, 3]
    triangles = mesh.triangles if np.linalg.det(linear) >= 0 else mesh.triangles[:, ::-1]
    return Mesh(positions, triangles, normals=_unit_rows(mesh.normals @ np.linalg.inv(linear)),
                texcoords=mesh.texcoords, colors=mesh.colors)


def _face_geometry(mesh) -> tuple[np.ndarray, np.ndarray]:
    """trimesh's face normals (T, 3), zero for degenerate faces, and corner angles (T, 3),
    computed from the vertices scaled by a power of two into [-1, 1]: exact, and the
    cross products of coordinates beyond 1e154 cannot overflow."""
    from trimesh.triangles import angles, normals
    vertices = mesh.vertices
    triangles = np.ldexp(vertices, -np.frexp(np.abs(vertices).max())[1])[mesh.faces]
    unit, valid = normals(triangles)
    face_normals = np.zeros((len(triangles), 3))
    face_normals[valid] = unit
    return face_normals, angles(triangles)


def _unit_rows(vectors: np.ndarray) -> np.ndarray:
    """Rows scaled to unit length; zero rows stay zero."""
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.divide(vectors, length, out=np.zeros_like(vectors), where=length > 0)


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
    face_normals, corner_angles = _face_geometry(mesh)
    weighted = face_normals[:, None, :] * corner_angles[:, :, None]               # (T, 3, 3)
    corners = mesh.faces.ravel()
    summed = np.stack([np.bincount(corners, weights=weighted[:, :, axis].ravel(),
                                   minlength=len(mesh.vertices)) for axis in range(3)], axis=1)
    return _unit_rows(summed)
