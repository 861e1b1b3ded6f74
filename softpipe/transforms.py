"""The matrices of glTranslate, glRotate, glScale and the glu helpers.

Every function returns the *math* matrix, a (4, 4) float64 array acting on column
vectors (``clip = P @ MV @ v``), exactly the matrix that the OpenGL 2.1 specification
(section 2.11.2) and the GLU 1.3 specification print. To hand one to glLoadMatrixf /
glMultMatrixf, which read 16 floats in column-major order, pass ``m.T.ravel()``.

Every matrix returned is finite: one that finite arguments would overflow (a frustum
1e-320 wide) is refused with a ValueError naming the function.
"""

from __future__ import annotations

import functools

import numpy as np

from .validation import finite_matrix, finite_scalar, finite_vector, positive_finite


def _finite(build):
    """``build`` with NumPy's overflow warnings off and its matrix checked by
    :func:`~softpipe.validation.finite_matrix` under the function's name."""
    @functools.wraps(build)
    def checked(*args, **kwargs) -> np.ndarray:
        with np.errstate(over="ignore", invalid="ignore"):
            matrix = build(*args, **kwargs)
        return finite_matrix(build.__name__, matrix)
    return checked


def _components(x, y, z) -> np.ndarray:
    """(x, y, z) as a float64 vector, each checked under its own name."""
    return np.array([finite_scalar("x", x), finite_scalar("y", y), finite_scalar("z", z)])


def translation(x: float, y: float, z: float) -> np.ndarray:
    """glTranslatef(x, y, z): T with the offset in the last column.

    Parameters
    ----------
    x, y, z : float
        The offset.

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    m = np.eye(4)
    m[:3, 3] = _components(x, y, z)
    return m


def scaling(x: float, y: float, z: float) -> np.ndarray:
    """glScalef(x, y, z): diag(x, y, z, 1).

    Parameters
    ----------
    x, y, z : float
        The scale factors (any finite value, 0 and negative included).

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    return np.diag(np.append(_components(x, y, z), 1.0))


def rotation(angle_degrees: float, x: float, y: float, z: float) -> np.ndarray:
    """glRotatef: right-handed rotation by ``angle_degrees`` about the unit axis.

    R = u u^T + cos(a) (I - u u^T) + sin(a) [u]x, with ``u = (x, y, z) / |(x, y, z)|``
    (OpenGL 2.1 spec, eq. 2.7).

    Parameters
    ----------
    angle_degrees : float
    x, y, z : float
        The axis, any nonzero length (1e308 and 5e-324 included).

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    angle = np.radians(finite_scalar("angle_degrees", angle_degrees))
    u = _direction(_components(x, y, z))
    if u is None:
        raise ValueError("axis: the rotation axis (x, y, z) must not be the zero vector")
    cross = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    outer = np.outer(u, u)
    m = np.eye(4)
    m[:3, :3] = outer + np.cos(angle) * (np.eye(3) - outer) + np.sin(angle) * cross
    return m


@_finite
def frustum(left: float, right: float, bottom: float, top: float,
            near: float, far: float) -> np.ndarray:
    """glFrustum: the perspective projection onto the near plane (GL 2.1 eq. 2.8).

    Parameters
    ----------
    left, right, bottom, top : float
        The near plane's window, eye space (left != right, bottom != top).
    near, far : float
        The distances to the clip planes (> 0, near != far).

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    left, right, bottom, top = (finite_scalar(name, v) for name, v in (
        ("left", left), ("right", right), ("bottom", bottom), ("top", top)))
    near, far = positive_finite("near", near), positive_finite("far", far)
    if left == right or bottom == top or near == far:
        raise ValueError("frustum: left != right, bottom != top and near != far are required")
    return np.array([
        [2 * near / (right - left), 0, (right + left) / (right - left), 0],
        [0, 2 * near / (top - bottom), (top + bottom) / (top - bottom), 0],
        [0, 0, -(far + near) / (far - near), -2 * far * near / (far - near)],
        [0, 0, -1, 0],
    ], dtype=np.float64)


@_finite
def ortho(left: float, right: float, bottom: float, top: float,
          near: float, far: float) -> np.ndarray:
    """glOrtho: the parallel projection of the box onto [-1, 1]^3 (GL 2.1 eq. 2.9).

    Parameters
    ----------
    left, right, bottom, top, near, far : float
        The box, eye space (near and far are distances along -z, either sign;
        left != right, bottom != top, near != far).

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    left, right, bottom, top, near, far = (finite_scalar(name, v) for name, v in (
        ("left", left), ("right", right), ("bottom", bottom), ("top", top),
        ("near", near), ("far", far)))
    if left == right or bottom == top or near == far:
        raise ValueError("ortho: left != right, bottom != top and near != far are required")
    return np.array([
        [2 / (right - left), 0, 0, -(right + left) / (right - left)],
        [0, 2 / (top - bottom), 0, -(top + bottom) / (top - bottom)],
        [0, 0, -2 / (far - near), -(far + near) / (far - near)],
        [0, 0, 0, 1],
    ], dtype=np.float64)


@_finite
def perspective(fovy_degrees: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective: f = cot(fovy / 2); diag(f / aspect, f, ...) (GLU 1.3, 4.1).

    Parameters
    ----------
    fovy_degrees : float
        The vertical field of view, in (0, 180).
    aspect : float
        Width / height (> 0).
    near, far : float
        The distances to the clip planes (> 0, near != far).

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    fovy = finite_scalar("fovy_degrees", fovy_degrees)
    if not 0.0 < fovy < 180.0:
        raise ValueError(f"fovy_degrees: must lie in (0, 180), got {fovy}")
    aspect = positive_finite("aspect", aspect)
    near, far = positive_finite("near", near), positive_finite("far", far)
    if near == far:
        raise ValueError("perspective: near != far is required")
    f = 1.0 / np.tan(np.radians(fovy) / 2.0)
    return np.array([
        [f / aspect, 0, 0, 0],
        [0, f, 0, 0],
        [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
        [0, 0, -1, 0],
    ], dtype=np.float64)


@_finite
def look_at(eye, center, up) -> np.ndarray:
    """gluLookAt: rows s, u, -f with f = normalize(center - eye), s = f x up, u = s x f,
    then a translation by -eye (GLU 1.3, 4.3; s is normalized as Mesa's GLU does).

    Parameters
    ----------
    eye, center : (3,) float
        The camera position and the point it looks at (they must differ).
    up : (3,) float
        Not parallel to center - eye; any nonzero length.

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    eye = finite_vector("eye", eye, 3)
    f = _direction(finite_vector("center", center, 3) - eye)
    up = _direction(finite_vector("up", up, 3))
    if f is None:
        raise ValueError("center: must differ from eye")
    s = np.zeros(3) if up is None else np.cross(f, up)
    if np.linalg.norm(s) <= 1e-12:
        raise ValueError("up: must not be parallel to the viewing direction")
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    return m @ translation(*(-eye))


@_finite
def planar_reflection(normal, point) -> np.ndarray:
    """The mirror matrix of the plane through ``point`` with ``normal`` (Sík tükröződés)::

        M = [[I - 2 n n^T, 2 (n . p) n], [0, 1]],   n = normal / |normal|,

    the Householder form of the lecture's M = F^-1 S(1, -1, 1) F. It is defined for every
    normal (F's rotation is not at n = (0, -1, 0): see
    :func:`planar_reflection_by_rotation`). Its determinant is -1, so it flips facing.

    Parameters
    ----------
    normal : (3,) float
        The plane's normal, any nonzero length.
    point : (3,) float
        A point of the plane.

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    n = _unit_vector("normal", normal)
    p = finite_vector("point", point, 3)
    m = np.eye(4)
    m[:3, :3] -= 2.0 * np.outer(n, n)
    m[:3, 3] = 2.0 * np.dot(n, p) * n
    return m


@_finite
def planar_reflection_by_rotation(normal, point) -> np.ndarray:
    """The lecture's construction M = F^-1 S(1, -1, 1) F with F = R(n, (0, 1, 0)) T(-p):
    translate p to the origin, rotate n onto +y (about n x y by arccos(n . y)), mirror y.

    Kept to show why :func:`planar_reflection` is the one to use: the rotation axis
    n x y vanishes at n = (0, -1, 0), so F is undefined there (ValueError) and loses
    accuracy as n approaches it.

    Parameters
    ----------
    normal : (3,) float
        The plane's normal, any nonzero length other than a multiple of (0, -1, 0).
    point : (3,) float
        A point of the plane.

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    n = _unit_vector("normal", normal)
    p = finite_vector("point", point, 3)
    up = np.array([0.0, 1.0, 0.0])
    axis = np.cross(n, up)
    angle = np.degrees(np.arccos(np.clip(np.dot(n, up), -1.0, 1.0)))
    if np.linalg.norm(axis) == 0.0:
        if n[1] < 0.0:
            raise ValueError("normal: R(n, (0, 1, 0)) is undefined for n = (0, -1, 0)")
        rotate = np.eye(4)
    else:
        rotate = rotation(angle, *axis)
    f = rotate @ translation(*(-p))
    return np.linalg.inv(f) @ scaling(1.0, -1.0, 1.0) @ f


@_finite
def projected_shadow(plane, light) -> np.ndarray:
    """The matrix projecting points from ``light`` onto ``plane`` (Vetített árnyék).

    plane = (n_x, n_y, n_z, d) for n . x + d = 0; light = (l_x, l_y, l_z, l_w), l_w = 1
    for a point light, 0 for a directional one (light coming *from* direction l). With
    P = plane and L = light, M = (P . L) I - L P^T: for n = (0, 1, 0), d = 0 and a point
    light it is the lecture's y = 0 matrix [[l_y, -l_x, 0, 0], [0, 0, 0, 0],
    [0, -l_z, l_y, 0], [0, -1, 0, l_y]]. A vertex at or above the light's height maps to
    w <= 0 (the "anti-shadow"), which clipping removes.

    Parameters
    ----------
    plane : (4,) float
        (n_x, n_y, n_z, d), n nonzero.
    light : (4,) float
        The light's homogeneous position, not zero.

    Returns
    -------
    (4, 4) float64
        The math matrix (column vectors).
    """
    p = finite_vector("plane", plane, 4)
    if not np.any(p[:3]):
        raise ValueError("plane: the normal (first three values) must not be zero")
    light = finite_vector("light", light, 4)
    if not np.any(light):
        raise ValueError("light: must not be the zero vector")
    return np.dot(p, light) * np.eye(4) - np.outer(light, p)


def _unit_vector(name: str, value) -> np.ndarray:
    u = _direction(finite_vector(name, value, 3))
    if u is None:
        raise ValueError(f"{name}: must not be the zero vector")
    return u


def _direction(v: np.ndarray) -> np.ndarray | None:
    """v / |v|, or None for the zero vector. Where |v| would overflow (1e308) or lose
    the squares of its components to underflow (1e-200), v is first divided by its
    largest |v_i|; other vectors are divided by |v| directly, as they always were."""
    with np.errstate(over="ignore"):
        length = np.linalg.norm(v)
    if not 1e-150 < length < np.inf:
        largest = np.abs(v).max()
        if largest == 0.0:
            return None
        v = v / largest
        length = np.linalg.norm(v)
    return v / length
