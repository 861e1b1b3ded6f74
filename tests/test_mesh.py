"""Meshes as draw takes them: trimesh objects, softpipe.Mesh, dicts."""

import importlib.util
import logging

import numpy as np
import pytest
import trimesh

import softpipe as sp
from softpipe import mesh as mesh_module


def test_normals_without_scipy_equal_trimeshs(monkeypatch, caplog):
    torus = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3,
                                   major_sections=24, minor_sections=12)
    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "scipy" else find_spec(name, *a))
    ours = sp.as_mesh(torus.copy()).normals
    monkeypatch.undo()
    with caplog.at_level(logging.ERROR, logger="trimesh"):
        reference = torus.vertex_normals                  # trimesh's own, either path
    assert np.abs(ours - reference).max() < 1e-12


def test_normals_a_mesh_carries_are_kept():
    box = trimesh.creation.box()
    given = np.tile([0.0, 0.0, 1.0], (len(box.vertices), 1))
    box.vertex_normals = given
    assert np.array_equal(mesh_module.as_mesh(box).normals, given)


def test_trimesh_colours_and_uvs_are_taken_only_when_per_vertex():
    sphere = trimesh.creation.icosphere(subdivisions=1)
    assert sp.as_mesh(sphere).colors is None               # the default grey is not taken
    sphere.visual.vertex_colors = np.tile([255, 0, 0, 255], (len(sphere.vertices), 1))
    colors = sp.as_mesh(sphere).colors
    assert colors.shape == (len(sphere.vertices), 4) and colors.max() <= 1.0


def test_a_dict_mesh_is_a_mesh():
    mesh = sp.as_mesh({"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "triangles": [[0, 1, 2]]})
    assert mesh.attributes()["position"].shape == (3, 4)
    assert np.all(mesh.attributes()["position"][:, 3] == 1.0)


# -- meshes as files hold them: face colours, scenes, creases ---------------------------

RED, GREEN = [255, 0, 0, 255], [0, 128, 255, 255]


def _face_coloured_ply(path):
    """A unit box whose faces alternate two colours, written as a PLY with per-face
    colour (the face element's red, green, blue, alpha)."""
    box = trimesh.creation.box()
    colours = np.array([RED if k % 2 else GREEN for k in range(len(box.faces))], np.uint8)
    box.visual.face_colors = colours
    box.export(path)
    text = path.read_bytes()
    assert b"element face 12" in text and b"uchar red" in text    # per-face colour written
    return colours


def test_face_colours_from_a_ply_are_kept_exactly_without_scipy(tmp_path):
    """Where SciPy is missing (as in softpipe's venv), trimesh's visual.vertex_colors
    raises "No module named 'scipy'"; as_mesh never asks for it."""
    colours = _face_coloured_ply(tmp_path / "box.ply")
    loaded = trimesh.load(tmp_path / "box.ply")
    assert loaded.visual.kind == "face"
    mesh = sp.as_mesh(loaded)
    corner_colours = mesh.colors[mesh.triangles]                  # (T, 3, 4)
    assert np.array_equal(corner_colours, np.repeat(colours[:, None] / 255.0, 3, axis=1))
    np.testing.assert_allclose(mesh.positions[mesh.triangles], loaded.triangles)
    # each vertex is split once per colour of the faces around it, no further
    assert len(mesh.positions) == len(np.unique(
        np.column_stack([loaded.faces.ravel(), np.repeat(colours[:, 0], 3)]), axis=0))


def test_face_colours_draw_their_exact_colours_unlit(tmp_path):
    """Lighting off, the fixed-function colour is the vertex colour: every pixel of the
    square's two triangles is its face's colour, to the byte."""
    square = trimesh.Trimesh([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
                             [[0, 1, 2], [0, 2, 3]], process=False)
    square.visual.face_colors = np.array([RED, GREEN], np.uint8)
    ctx = sp.Context(16, 16)
    ctx.draw(sp.as_mesh(square))
    pixels = ctx.read_pixels()[..., :3].reshape(-1, 3)
    assert {tuple(p) for p in pixels} == {tuple(RED[:3]), tuple(GREEN[:3])}


def _two_box_scene():
    """Two unit boxes: a red one moved up by 3, an uncoloured one turned 90 degrees about
    z and scaled by -1 in x (a mirroring node, which reverses the winding)."""
    red = trimesh.creation.box()
    red.visual.vertex_colors = RED
    scene = trimesh.Scene()
    scene.add_geometry(red, node_name="red",
                       transform=trimesh.transformations.translation_matrix([0, 3, 0]))
    mirrored = np.diag([-1.0, 1.0, 1.0, 1.0]) @ trimesh.transformations.rotation_matrix(
        np.pi / 2, [0, 0, 1]) @ np.diag([3.0, 1.0, 1.0, 1.0])
    scene.add_geometry(trimesh.creation.box(), node_name="plain", transform=mirrored)
    return scene


def test_a_glb_scene_is_one_mesh_with_its_transforms_and_colours(tmp_path):
    path = tmp_path / "two.glb"
    path.write_bytes(_two_box_scene().export(file_type="glb"))
    scene = trimesh.load(path)
    assert isinstance(scene, trimesh.Scene) and len(scene.geometry) == 2
    mesh = sp.as_mesh(scene)
    reference = trimesh.util.concatenate(scene.dump())   # trimesh's own, placed parts
    np.testing.assert_allclose(np.sort(mesh.positions[mesh.triangles].reshape(-1, 3), axis=0),
                               np.sort(reference.triangles.reshape(-1, 3), axis=0), atol=1e-6)
    np.testing.assert_allclose(mesh.positions.min(axis=0), [-0.5, -1.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(mesh.positions.max(axis=0), [0.5, 3.5, 0.5], atol=1e-6)
    red = mesh.positions[:, 1] > 2.0
    assert np.array_equal(mesh.colors[red], np.tile([1.0, 0.0, 0.0, 1.0], (red.sum(), 1)))
    grey = trimesh.visual.DEFAULT_COLOR / 255.0                   # the part without colours
    assert np.allclose(mesh.colors[~red], grey)
    # counter-clockwise from outside and outward normals in both parts, mirror included
    triangles = mesh.positions[mesh.triangles]
    centres = np.where((triangles[:, :, 1] > 2.0).all(axis=1)[:, None], [0, 3, 0], [0, 0, 0])
    outward = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    assert (np.einsum("ij,ij->i", outward, triangles.mean(axis=1) - centres) > 0).all()
    assert (np.einsum("ij,ij->i", mesh.normals, mesh.positions - np.where(
        red[:, None], [0, 3, 0], [0, 0, 0])) > 0).all()


def test_an_empty_scene_and_a_crease_angle_for_a_mesh_are_refused():
    with pytest.raises(ValueError, match="Scene holds no triangles"):
        sp.as_mesh(trimesh.Scene())
    plain = sp.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    with pytest.raises(ValueError, match="^crease_angle: applies to"):
        sp.as_mesh(plain, crease_angle=30.0)
    for bad, error in ((-1.0, ValueError), (181.0, ValueError), (float("nan"), ValueError),
                       ("30", TypeError)):
        with pytest.raises(error, match="^crease_angle: "):
            sp.as_mesh(trimesh.creation.box(), crease_angle=bad)
    with pytest.raises(TypeError, match="trimesh.Scene"):
        sp.as_mesh([[0, 0, 0]])


def test_a_crease_angle_splits_an_stl_box_into_flat_faces(tmp_path):
    trimesh.creation.box().export(tmp_path / "box.stl")
    box = trimesh.load(tmp_path / "box.stl")
    assert len(box.vertices) == 8                                 # merged: smooth corners
    assert not np.allclose(np.abs(sp.as_mesh(box).normals).max(axis=1), 1.0)
    for angle in (0.0, 30.0, 89.0):
        mesh = sp.as_mesh(box, crease_angle=angle)
        assert len(mesh.positions) == 24                          # 4 corners per face
        faces_normals = box.face_normals[:, None, :]             # (12, 1, 3)
        np.testing.assert_allclose(mesh.normals[mesh.triangles], np.broadcast_to(
            faces_normals, (12, 3, 3)), atol=1e-12)
    smooth = sp.as_mesh(box, crease_angle=91.0)                   # every edge is smooth
    np.testing.assert_allclose(np.sort(smooth.normals, axis=0),
                               np.sort(sp.as_mesh(box).normals, axis=0), atol=1e-12)


def test_a_crease_angle_of_180_gives_the_smooth_normals_of_a_torus():
    torus = trimesh.creation.torus(major_radius=1.0, minor_radius=0.3,
                                   major_sections=24, minor_sections=12)
    smooth, grouped = sp.as_mesh(torus.copy()), sp.as_mesh(torus.copy(), crease_angle=180.0)
    assert len(grouped.positions) == len(smooth.positions)
    np.testing.assert_allclose(grouped.normals[grouped.triangles],
                               smooth.normals[smooth.triangles], atol=1e-12)
    # 1 degree is below the torus's 15- and 30-degree steps: only the two (near-coplanar)
    # triangles of a quad share normals, each corner's within 1 degree of its face's
    flat = sp.as_mesh(torus, crease_angle=1.0)
    cosines = np.einsum("tij,tj->ti", flat.normals[flat.triangles], torus.face_normals)
    assert cosines.min() > np.cos(np.radians(1.0))
    assert len(flat.positions) > 3 * len(smooth.positions)


def test_a_flat_lit_cube_face_is_one_colour_the_lambert_term(tmp_path):
    """Each visible face of a crease-split cube under one directional light is a single
    colour: model ambient 0.2 * ambient 0.2 + max(n.L, 0) * diffuse 0.8, per channel."""
    trimesh.creation.box().export(tmp_path / "box.stl")
    cube = sp.as_mesh(trimesh.load(tmp_path / "box.stl"), crease_angle=30.0)
    ctx = sp.Context(64, 64)
    ctx.matrix_mode(sp.PROJECTION)
    ctx.ortho(-1.2, 1.2, -1.2, 1.2, -5.0, 5.0)
    ctx.matrix_mode(sp.MODELVIEW)
    ctx.rotate(30.0, 1.0, 0.0, 0.0)
    ctx.rotate(-40.0, 0.0, 1.0, 0.0)
    eye_from_object = ctx.get_matrix(sp.MODELVIEW)[:3, :3]          # a rotation
    ctx.enable(sp.LIGHTING)
    ctx.enable(sp.LIGHT0)
    ctx.enable(sp.DEPTH_TEST)
    to_light = np.array([0.3, 0.5, 1.0]) / np.linalg.norm([0.3, 0.5, 1.0])
    ctx.push_matrix()
    ctx.load_identity()
    ctx.light(sp.LIGHT0, sp.POSITION, (*to_light, 0.0))        # eye space
    ctx.pop_matrix()
    ctx.clear(sp.COLOR_BUFFER_BIT | sp.DEPTH_BUFFER_BIT)
    ctx.draw(cube)
    pixels = ctx.read_pixels()[..., :3].reshape(-1, 3).astype(int)
    expected = set()
    for normal in np.eye(3).tolist() + (-np.eye(3)).tolist():
        eye_normal = eye_from_object @ normal
        if eye_normal[2] > 0.05:                                  # faces the viewer
            grey = 0.04 + max(eye_normal @ to_light, 0.0) * 0.8
            expected.add(int(round(255 * grey)))
    drawn = [p for p in pixels if p.any()]
    assert len(expected) == 3 and len(drawn) > 1000
    assert all(p[0] == p[1] == p[2] for p in drawn)              # grey material, white light
    values = set(int(p[0]) for p in drawn)                        # one per face
    assert len(values) == 3 and all(min(abs(v - e) for e in expected) <= 1 for v in values)


def test_lit_demo_shows_a_face_coloured_ply_and_draws_a_glb_scene(tmp_path, capsys):
    """--mesh of a face-coloured PLY (trimesh's load(force="mesh") needs SciPy for it)
    lights the file's colours under COLOR_MATERIAL; a GLB Scene loads and draws."""
    from softpipe import demo
    _face_coloured_ply(tmp_path / "box.ply")
    ctx = sp.Context(96, 72)
    demo.DEMOS["lit"].draw(ctx, demo.Frame(demo.load_model(tmp_path / "box.ply")))
    rgb = ctx.read_pixels()[..., :3].astype(int)
    reddish = (rgb[..., 0] > 2 * rgb[..., 1] + 20) & (rgb[..., 0] > 2 * rgb[..., 2] + 20)
    bluish = (rgb[..., 2] > rgb[..., 0] + 40) & (rgb[..., 1] > rgb[..., 0] + 20)
    assert reddish.sum() > 50 and bluish.sum() > 50              # both face colours, lit
    path, out = tmp_path / "two.glb", tmp_path / "two.png"
    path.write_bytes(_two_box_scene().export(file_type="glb"))
    assert demo.main(["lit", "--mesh", str(path), "--size", "64x48", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out.resolve())
