"""Environment maps made by the pipeline, and the conversions between them.

References are independent of the code under test: the GL face table and the lat-long
and sphere-map formulas are written out here again, and the cube map rendered by
``render_cube_map`` is checked against ordinary perspective renders of the same scene.
"""

import numpy as np
import pytest

import softpipe as sp
from softpipe.lecture import procedural_environment, render_cube_map
from softpipe.textures.cube import CubeMap
from softpipe.textures.envmaps import (
    cube_texel_directions,
    cube_to_latlong,
    cube_to_sphere_map,
    latlong_to_cube,
    normalization_cube_map,
    sphere_map_by_ray_tracing,
    sphere_map_to_cube,
)
from softpipe.textures.spheremap import sphere_map_coords
from softpipe.textures.texture import Texture2D
from tests.conftest import set_camera

CENTER = np.array([0.13, 0.21, -0.17])
"""Off the origin, so that no axis ray hits a vertex of the ground grid or the walls."""
SIZE = 33
"""Odd, so that each face's middle texel is centred on its axis."""

GL_TABLE = (  # the direction on each face at (sc, tc), |ma| = 1: GL's table solved for r
    lambda sc, tc: (1.0, -tc, -sc),    # +X: sc = -rz, tc = -ry
    lambda sc, tc: (-1.0, -tc, sc),    # -X: sc = +rz, tc = -ry
    lambda sc, tc: (sc, 1.0, tc),      # +Y: sc = +rx, tc = +rz
    lambda sc, tc: (sc, -1.0, -tc),    # -Y: sc = +rx, tc = -rz
    lambda sc, tc: (sc, -tc, 1.0),     # +Z: sc = +rx, tc = -ry
    lambda sc, tc: (-sc, -tc, -1.0),   # -Z: sc = -rx, tc = -ry
)


def texel_direction(face, i, j, size):
    c = lambda k: (k + 0.5) / size * 2.0 - 1.0  # noqa: E731
    return np.array(GL_TABLE[face](c(i), c(j)))


def camera_pixel(direction, hdr):
    """The scene seen along ``direction`` from CENTER: the middle pixel of a 5x5 render
    (its centre lies on the view axis)."""
    ctx = sp.Context(5, 5, hdr=hdr)
    d = np.asarray(direction, dtype=np.float64)
    up = (1.0, 0.0, 0.0) if abs(d[1]) > 0.9 * np.linalg.norm(d) else (0.0, 1.0, 0.0)
    set_camera(ctx, CENTER, 30.0, near=0.05, far=100.0, center=CENTER + d, up=up)
    procedural_environment(ctx)
    return ctx.read_pixels_float()[2, 2]


@pytest.fixture(scope="module", params=[True, False], ids=["hdr", "rgba8"])
def rendered(request):
    cube = render_cube_map(procedural_environment, CENTER, SIZE, hdr=request.param,
                           min_filter=sp.NEAREST, mag_filter=sp.NEAREST)
    return cube, request.param


def _cases():
    rng = np.random.default_rng(7)
    axes = [(f, SIZE // 2, SIZE // 2) for f in range(6)]
    texels = [(int(rng.integers(6)), int(rng.integers(SIZE)), int(rng.integers(SIZE)))
              for _ in range(20)]
    return axes + texels


def test_rendered_cube_map_looks_up_what_a_camera_along_the_direction_sees(rendered):
    """6 axes and 20 random texel-centre directions: the cube map sampled (NEAREST) along
    each equals the centre pixel of a camera looking that way. Both renders hit the same
    point of the same triangle, and colours are interpolated on the unsnapped triangle,
    so they agree to float32 rounding: measured exactly equal, HDR and RGBA8; the test
    allows 1e-6 (HDR) and one 8-bit step (RGBA8, a rounding flip)."""
    cube, hdr = rendered
    tolerance = 1e-6 if hdr else 1.0 / 255.0 + 1e-7
    cases = _cases()
    directions = np.array([texel_direction(f, i, j, SIZE) for f, i, j in cases])
    looked_up = cube.sample(directions)
    for (face, i, j), direction, value in zip(cases, directions, looked_up, strict=True):
        seen = camera_pixel(direction, hdr)
        np.testing.assert_allclose(value, seen, rtol=0, atol=tolerance,
                                   err_msg=f"face {face} texel ({i}, {j}) along {direction}")
        np.testing.assert_array_equal(cube.faces[face, j, i], value.astype(np.float32))


def test_rendered_faces_have_the_sky_up_and_the_walls_where_they_stand(rendered):
    """Orientation at a glance: +Y is sky blue, -Y the grey ground; the side faces have
    sky in row 0 (t = 0 is up: tc = -ry) and their wall colour in the middle."""
    cube, _ = rendered
    faces = cube.faces
    mid = SIZE // 2
    assert faces[2, mid, mid, 2] > 0.7 and faces[2, mid, mid, 0] < 0.4       # +Y: zenith
    ground = faces[3, mid, mid, :3]
    assert np.ptp(ground) < 0.06                                              # -Y: grey
    walls = {0: 0, 1: 2, 4: 1, 5: (0, 1)}           # +X red, -X cyan (blue), +Z green, -Z yellow
    for face, channel in walls.items():
        top, middle = faces[face, 0, mid, :3], faces[face, mid - 2, mid, :3]
        assert top[2] > top[0], f"face {face}: row 0 should be sky"
        others = np.delete(middle, channel)
        assert np.min(middle[list(np.atleast_1d(channel))]) > np.max(others), face


def test_render_cube_map_validates_its_arguments():
    with pytest.raises(TypeError, match="scene_callback"):
        render_cube_map(None, (0, 0, 0), 4)
    with pytest.raises(ValueError, match="size"):
        render_cube_map(procedural_environment, (0, 0, 0), 0)
    with pytest.raises(ValueError, match="near, far"):
        render_cube_map(procedural_environment, (0, 0, 0), 4, near=2.0, far=1.0)
    with pytest.raises(ValueError, match="center"):
        render_cube_map(procedural_environment, (0, np.nan, 0), 4)


# -- smooth content for the round trips ----------------------------------------------
def smooth(directions):
    """A low-frequency RGBA function of direction (degree <= 2 in the components)."""
    x, y, z = np.moveaxis(np.asarray(directions, dtype=np.float64), -1, 0)
    return np.stack([0.5 + 0.3 * x + 0.1 * y * z, 0.5 + 0.25 * y - 0.15 * x * x,
                     0.45 + 0.3 * z + 0.1 * x * y, np.ones_like(x)], axis=-1)


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def reference_cube_directions(size):
    """(6, size, size, 3) texel-centre directions from this file's own GL table."""
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    tc, sc = np.meshgrid(c, c, indexing="ij")
    return unit(np.stack([np.stack(np.broadcast_arrays(*GL_TABLE[f](sc, tc)), axis=-1)
                          for f in range(6)]))


def reference_latlong_directions(width, height):
    """rho = pi v, phi = 2 pi u, r = (sin rho cos phi, sin rho sin phi, -cos rho)."""
    v, u = np.meshgrid((np.arange(height) + 0.5) / height, (np.arange(width) + 0.5) / width,
                       indexing="ij")
    rho, phi = np.pi * v, 2.0 * np.pi * u
    return np.stack([np.sin(rho) * np.cos(phi), np.sin(rho) * np.sin(phi), -np.cos(rho)],
                    axis=-1)


def test_cube_texel_directions_follow_the_gl_table():
    np.testing.assert_allclose(cube_texel_directions(5), reference_cube_directions(5),
                               atol=1e-15)


def test_latlong_to_cube_to_latlong_round_trip():
    """256 x 128 lat-long -> 64^3 cube -> 256 x 128 lat-long, smooth content: every
    texel within 0.003 of the exact value (measured 0.00195; the poles and the seam
    included), and the cube within 1e-4 of the exact value at its texel centres
    (measured 5.8e-5)."""
    width, height, size = 256, 128, 64
    latlong = smooth(reference_latlong_directions(width, height)).astype(np.float32)
    cube = latlong_to_cube(latlong, size)
    np.testing.assert_allclose(cube.faces, smooth(reference_cube_directions(size)),
                               rtol=0, atol=1e-4)
    back = cube_to_latlong(cube, width, height)
    assert isinstance(back, Texture2D)
    assert (back.wrap_s, back.wrap_t) == (sp.REPEAT, sp.CLAMP_TO_EDGE)
    np.testing.assert_allclose(back.levels[0], latlong, rtol=0, atol=0.003)


def test_cube_to_sphere_to_cube_round_trip_away_from_the_rim():
    """64^3 cube -> 256^2 sphere map -> 64^3 cube, smooth content: within 0.002 of the
    exact value (measured 0.0012) for every texel whose direction is more than 30 degrees
    from (0, 0, -1). Those nearer are excluded: the sphere map squeezes that whole cap
    into the ring n_x^2 + n_y^2 > cos(15 deg)^2 at the rim, 4 texels wide here, where one
    texel spans a large solid angle and bilinear filtering reaches outside the disk
    (within 10 degrees of (0, 0, -1) the error reaches 0.010)."""
    size, sphere_size = 64, 256
    directions = reference_cube_directions(size)
    cube = CubeMap(smooth(directions).astype(np.float32))
    sphere = cube_to_sphere_map(cube, sphere_size)
    back = sphere_map_to_cube(sphere, size)
    kept = directions[..., 2] > -np.cos(np.radians(30.0))
    error = np.abs(back.faces - smooth(directions))[kept]
    assert error.max() < 0.002, error.max()


def sphere_reference_directions(size):
    """Each texel's reflection vector from the lecture's construction: normal
    n = (2s - 1, 2t - 1, sqrt(1 - ...)), view ray (0, 0, -1), r = e - 2 (n.e) n."""
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    ny, nx = np.meshgrid(c, c, indexing="ij")
    inside = nx * nx + ny * ny <= 1.0
    nz = np.sqrt(np.clip(1.0 - nx * nx - ny * ny, 0.0, None))
    r = np.stack([2.0 * nz * nx, 2.0 * nz * ny, 2.0 * nz * nz - 1.0], axis=-1)
    return r, inside, np.sqrt(nx * nx + ny * ny)


def test_cube_to_sphere_map_texels_look_up_their_reflection_vectors():
    """Each sphere-map texel centre inside the disk is the cube's colour along the
    direction GL_SPHERE_MAP maps to that centre (checked both ways: with the texture
    core's sphere_map_coords and with the lecture's construction); outside the disk
    every texel is the colour along (0, 0, -1)."""
    size = 64
    cube = CubeMap(smooth(reference_cube_directions(32)).astype(np.float32))
    image = cube_to_sphere_map(cube, size).levels[0]
    r, inside, _ = sphere_reference_directions(size)
    np.testing.assert_allclose(image[inside], cube.sample(r[inside]), atol=1e-6)
    np.testing.assert_array_equal(image[~inside], np.broadcast_to(
        cube.sample([[0.0, 0.0, -1.0]]).astype(np.float32), image[~inside].shape))
    st = np.array([sphere_map_coords(*d) for d in r[inside][::7]])
    centres = (np.argwhere(inside)[::7, ::-1] + 0.5) / size
    np.testing.assert_allclose(st, centres, atol=1e-9)


def test_ray_traced_sphere_map_matches_the_projected_cube_inside_the_disk():
    """The same environment two ways. With ``cube.sample`` as the lookup the two maps
    see the same directions: equal within 1e-6 inside the disk and outside it (measured
    equal). With the analytic environment (no cube in between) against the projected
    64^3 cube: within 0.004 everywhere (measured 0.0026 for 128^2, rim included: both
    maps compute each texel's direction, so only the cube's resampling differs)."""
    size = 128
    cube = CubeMap(smooth(reference_cube_directions(64)).astype(np.float32))
    projected = cube_to_sphere_map(cube, size).levels[0]
    traced = sphere_map_by_ray_tracing(cube.sample, size).levels[0]
    np.testing.assert_allclose(traced, projected, atol=1e-6)
    exact = sphere_map_by_ray_tracing(smooth, size).levels[0]
    r, inside, _ = sphere_reference_directions(size)
    np.testing.assert_allclose(exact[inside], smooth(r[inside]), atol=1e-6)
    assert np.abs(exact - projected).max() < 0.004


def test_ray_traced_supersampling_averages_sub_texel_rays():
    """samples=3 is the mean of the 3x3 stratified rays: a 1-texel map of 3x3 rays is
    the mean of the 3x3 map's texels."""
    fine = sphere_map_by_ray_tracing(smooth, 3).levels[0]
    coarse = sphere_map_by_ray_tracing(smooth, 1, samples=3).levels[0]
    np.testing.assert_allclose(coarse[0, 0], fine.mean(axis=(0, 1)), atol=1e-6)


def test_normalization_cube_map_decodes_to_unit_vectors_along_each_texel():
    """expand(v) = 2v - 1 of every texel: length within sqrt(3)/255 of 1 and within the
    8-bit quantisation (per component 1/255) of the texel centre's unit direction."""
    size = 16
    cube = normalization_cube_map(size)
    decoded = 2.0 * cube.faces[..., :3].astype(np.float64) - 1.0
    expected = reference_cube_directions(size)
    assert np.all(np.abs(decoded - expected) <= 1.0 / 255.0 + 1e-6)
    assert np.all(np.abs(np.linalg.norm(decoded, axis=-1) - 1.0) <= np.sqrt(3) / 255.0)
    assert np.all(cube.faces[..., 3] == 1.0)
    assert np.all(np.rint(cube.faces[..., :3] * 255.0) == cube.faces[..., :3] * 255.0)
    exact = normalization_cube_map(size, quantize=False)
    np.testing.assert_allclose(2.0 * exact.faces[..., :3] - 1.0, expected, atol=1e-6)


def test_conversions_reject_what_is_not_a_map():
    with pytest.raises(TypeError, match="cube"):
        cube_to_latlong(np.zeros((6, 4, 4, 4)), 8, 4)
    with pytest.raises(TypeError, match="cube"):
        cube_to_sphere_map("cube", 8)
    with pytest.raises(TypeError, match="sphere"):
        sphere_map_to_cube(np.zeros((8, 8, 4)), 8)
    with pytest.raises(TypeError, match="environment_lookup"):
        sphere_map_by_ray_tracing(None, 8)
    with pytest.raises(ValueError, match="environment_lookup"):
        sphere_map_by_ray_tracing(lambda d: np.zeros((len(d), 5)), 8)
    with pytest.raises(ValueError, match="size"):
        normalization_cube_map(0)
    with pytest.raises(ValueError, match="image"):
        latlong_to_cube(np.zeros((0, 4, 3), dtype=np.float32), 4)
