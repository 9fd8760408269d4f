"""Small pure float64 matrix math shared by the GL passes and the CPU reference.

Conventions
-----------
- Right-handed world, +Y up; the camera looks down its −Z axis.
- Matrices are ``(4, 4)`` float64 numpy arrays acting on column vectors: ``p2 = M @ p``.
  Names give direction: ``view_from_world``, ``clip_from_view``.
- Angles are radians here (the project file's degrees are converted once, at load).
- OpenGL clip space: depth in [−1, 1].
- A plane is ``(n, d)`` with unit normal ``n`` (3,) and offset ``d``: points x with n·x + d = 0.
  Its front side is where n·x + d > 0.
- GLSL reads column-major: :func:`gl_bytes` is the one place that transposes for upload.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = [
    "DegenerateError", "look_at", "camera_axes", "world_per_pixel", "project_to_pixels",
    "perspective", "near_corner_distance", "translation", "rotation_x", "rotation_y",
    "rotation_z", "scaling", "model_matrix", "model_matrices", "normal_matrix", "reflection_matrix",
    "shadow_matrix", "plane_from_point_normal", "transform_plane", "gl_bytes", "normalize",
]


class DegenerateError(ValueError):
    """A geometric construction has no meaningful answer (a zero normal, a light on a plane...)."""


def normalize(v, /, *, what: str = "vector") -> np.ndarray:
    """Return ``v / |v|`` in float64; raise :class:`DegenerateError` for a zero or non-finite v.

    Components of any finite magnitude work (1e-320 .. 1e308): outside |v| in (1e-150, 1e150),
    where |v|² would underflow or overflow, v is first divided by its largest |component|.
    """
    v = np.asarray(v, dtype=np.float64)
    with np.errstate(over="ignore", under="ignore"):
        n = float(np.linalg.norm(v))
    if not (1e-150 < n < 1e150):  # also NaN
        big = float(np.max(np.abs(v))) if v.size else 0.0
        if not math.isfinite(big) or big == 0.0:
            why = "zero length" if big == 0.0 else "not finite"
            raise DegenerateError(f"{what} {v.tolist()!r} has no direction ({why})")
        v = v / big
        n = float(np.linalg.norm(v))
    return v / n


def cross3(a, b, /) -> np.ndarray:
    """``np.cross`` of two 3-vectors, to the bit (the same products and differences), in
    Python floats: a tenth of the time for one pair."""
    a0, a1, a2 = np.asarray(a, dtype=np.float64).tolist()
    b0, b1, b2 = np.asarray(b, dtype=np.float64).tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def look_at(eye, target, up, /) -> np.ndarray:
    """``view_from_world`` of a camera at ``eye`` looking at ``target`` (gluLookAt). The axes
    in Python floats (the same products, sums and square roots as :func:`normalize` and
    :func:`cross3`, to the bit; a third of the time), the translation ``-R @ eye`` by numpy."""
    eye = np.asarray(eye, dtype=np.float64)
    ex, ey, ez = eye.tolist()
    tx, ty, tz = np.asarray(target, dtype=np.float64).tolist()
    f = _unit(tx - ex, ty - ey, tz - ez)
    if f is None:
        f = normalize(np.asarray(target, dtype=np.float64) - eye, what="view direction").tolist()
    fx, fy, fz = f
    ux, uy, uz = np.asarray(up, dtype=np.float64).tolist()
    s = _unit(fy * uz - fz * uy, fz * ux - fx * uz, fx * uy - fy * ux)
    if s is None:
        s = normalize(cross3(f, up), what="camera right vector (up is parallel to the view "
                      "direction)").tolist()
    sx, sy, sz = s
    m = np.array([[sx, sy, sz, 0.0],
                  [sy * fz - sz * fy, sz * fx - sx * fz, sx * fy - sy * fx, 0.0],
                  [-fx, -fy, -fz, 0.0], [0.0, 0.0, 0.0, 1.0]])
    m[:3, 3] = (-m[:3, :3]).dot(eye)  # ndarray.dot: the sums of @ at less of its cost
    return m


def _unit(x: float, y: float, z: float) -> tuple[float, float, float] | None:
    """(x, y, z) / |(x, y, z)| as :func:`normalize` gives it, or None where it would rescale
    first or raise (|v| outside (1e-150, 1e150), or not finite)."""
    n = math.sqrt(x * x + y * y + z * z)
    if not 1e-150 < n < 1e150:
        return None
    return x / n, y / n, z / n


def camera_axes(eye, target, up, /) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``(right, up, back, distance)``: the camera's view-space x, y and z axes in world
    space (unit; z points from the target back to the eye) and |target − eye|."""
    m = look_at(eye, target, up)
    dist = float(np.linalg.norm(np.subtract(target, eye)))
    return m[0, :3].copy(), m[1, :3].copy(), m[2, :3].copy(), dist


def world_per_pixel(depth: float, fov_y_rad: float, height_px: int, /) -> float:
    """Scene units one pixel spans at view depth ``depth`` with vertical field of view
    ``fov_y_rad`` over ``height_px`` pixels."""
    return 2.0 * float(depth) * math.tan(fov_y_rad / 2.0) / max(1, int(height_px))


def project_to_pixels(points, clip_from_world, size_px, /) -> tuple[np.ndarray, np.ndarray]:
    """World points (N, 3) to window pixels (N, 2), x right and y *down* from the top-left
    corner (as Dear PyGui draws), and a (N,) mask of the points in front of the eye."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    clip = p @ np.asarray(clip_from_world)[:, :3].T + np.asarray(clip_from_world)[:, 3]
    front = clip[:, 3] > 1e-9
    w = np.where(front, clip[:, 3], 1.0)
    ndc = clip[:, :2] / w[:, None]
    width, height = size_px
    return np.c_[(ndc[:, 0] + 1.0) * 0.5 * width, (1.0 - ndc[:, 1]) * 0.5 * height], front


def perspective(fov_y_rad: float, aspect: float, near: float, far: float, /) -> np.ndarray:
    """``clip_from_view`` of gluPerspective: vertical field of view ``fov_y_rad``, depth to [−1, 1]."""
    if not (0 < fov_y_rad < math.pi and aspect > 0 and 0 < near < far):
        raise DegenerateError(
            f"perspective needs 0 < fov_y < pi, aspect > 0 and 0 < near < far, got "
            f"{fov_y_rad!r}, {aspect!r}, {near!r}, {far!r}")
    f = 1.0 / math.tan(fov_y_rad / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def near_corner_distance(clip_from_view, /) -> float:
    """Distance from the eye to the corners of the near plane of the projection
    ``clip_from_view`` (:func:`perspective`'s form; scene units)."""
    p = clip_from_view
    near = p[2, 3] / (p[2, 2] - 1.0)
    return float(abs(near) * np.sqrt(1.0 + 1.0 / p[0, 0] ** 2 + 1.0 / p[1, 1] ** 2))


def translation(t, /) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = np.asarray(t, dtype=np.float64)
    return m


#: the (row, column) pair a rotation about X, Y or Z turns
_PLANES = ((1, 2), (2, 0), (0, 1))


def _rot(axis: int, angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    i, j = _PLANES[axis]
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def rotation_x(angle_rad: float, /) -> np.ndarray:
    """Right-handed rotation about +X (y towards z)."""
    return _rot(0, angle_rad)


def rotation_y(angle_rad: float, /) -> np.ndarray:
    """Right-handed rotation about +Y (z towards x)."""
    return _rot(1, angle_rad)


def rotation_z(angle_rad: float, /) -> np.ndarray:
    """Right-handed rotation about +Z (x towards y)."""
    return _rot(2, angle_rad)


def scaling(s, /) -> np.ndarray:
    return np.diag([*np.asarray(s, dtype=np.float64), 1.0])


def model_matrix(translation_xyz, rotation_rad, scale, /) -> np.ndarray:
    """``world_from_local`` = T · Rz · Ry · Rx · S (rotate about X first, then Y, then Z)."""
    return model_matrices([translation_xyz], [rotation_rad], [scale])[0]


def model_matrices(translations, rotations_rad, scales, /) -> np.ndarray:
    """``(N, 4, 4)``: :func:`model_matrix` of N transforms at once (each an (N, 3) list of
    translations, rotations in radians and scales), by the very same products (stacked
    matrices multiply slice by slice, as one pair would); sines and cosines by :mod:`math`."""
    t = np.asarray(translations, dtype=np.float64).reshape(-1, 3)
    s = np.asarray(scales, dtype=np.float64).reshape(-1, 3)
    n = len(t)
    eye = np.broadcast_to(np.eye(4), (n, 4, 4))
    out = eye.copy()
    out[:, :3, 3] = t
    for axis in (2, 1, 0):
        angles = [float(r[axis]) for r in rotations_rad]
        c = np.array([math.cos(a) for a in angles])
        sn = np.array([math.sin(a) for a in angles])
        i, j = _PLANES[axis]
        rot = eye.copy()
        rot[:, i, i], rot[:, i, j], rot[:, j, i], rot[:, j, j] = c, -sn, sn, c
        out = out @ rot
    scale = np.zeros((n, 4, 4))
    scale[:, [0, 1, 2], [0, 1, 2]] = s
    scale[:, 3, 3] = 1.0
    return out @ scale


def normal_matrix(m, /) -> np.ndarray:
    """``(3, 3)`` inverse transpose of the upper 3x3 of ``m``: maps normals as ``m`` maps points."""
    return np.linalg.inv(np.asarray(m, dtype=np.float64)[:3, :3]).T


def plane_from_point_normal(point, normal, /) -> tuple[np.ndarray, float]:
    """Plane ``(n, d)`` through ``point`` with unit normal along ``normal`` (normalised)."""
    n = normalize(normal, what="plane normal")
    return n, -float(n @ np.asarray(point, dtype=np.float64))


def transform_plane(m, n, d, /) -> tuple[np.ndarray, float]:
    """The plane ``(n, d)`` carried by the affine map ``m``, normal renormalised."""
    m = np.asarray(m, dtype=np.float64)
    p4 = np.linalg.inv(m).T @ np.array([*n, d])
    scale = np.linalg.norm(p4[:3])
    if scale == 0.0 or not math.isfinite(scale):
        raise DegenerateError("plane collapses under the transform")
    return p4[:3] / scale, float(p4[3] / scale)


def reflection_matrix(point, normal, /) -> np.ndarray:
    """Mirror about the plane through ``point`` with normal ``normal`` (eq. 2 of the seed).

    ``M = [[I − 2VVᵀ, 2(P·V)V], [0, 1]]`` with V = normal / |normal|. Properties: M·M = I,
    det M = −1 (it flips triangle winding), points of the plane are fixed, V maps to −V.
    A zero normal raises :class:`DegenerateError`.
    """
    v = normalize(normal, what="mirror normal")
    p = np.asarray(point, dtype=np.float64)
    m = np.eye(4)
    m[:3, :3] -= 2.0 * np.outer(v, v)
    m[:3, 3] = 2.0 * float(p @ v) * v
    return m


def shadow_matrix(light, n, d, /) -> np.ndarray:
    """Project from the homogeneous ``light`` onto the plane n·x + d = 0 (eq. 3 of the seed).

    ``M = (P·L)·I − L·Pᵀ`` with P = (n, d) and L = (x, y, z, w): w = 1 a point light at xyz,
    w = 0 a directional light whose xyz points from the scene towards the light. A projected
    point X (w = 1) gets w' = P·L − L_w·(P·X): for a point light w' = n·(L − X), positive below
    the light's height, 0 at it (sent to infinity) and negative beyond it, whichever side of the
    plane X is on (the shadow pass clips casters to the slab between plane and light); for a
    directional light w' = n·xyz for every X (a parallel projection). The light itself maps to 0.
    Raises :class:`DegenerateError` when P·L = 0 (light on the plane / direction parallel to it).
    ``light`` (K, 4) gives the K lights' matrices at once, (K, 4, 4).
    """
    light = np.asarray(light, dtype=np.float64)
    plane = np.array([*np.asarray(n, dtype=np.float64), float(d)])
    dot = light @ plane
    if np.any(dot == 0.0):
        raise DegenerateError("light lies on the receiver plane (or is parallel to it)")
    return dot[..., None, None] * np.eye(4) - light[..., :, None] * plane


def gl_bytes(m, /) -> bytes:
    """float32 bytes of ``m`` in the column-major order GLSL reads (the one transpose for upload)."""
    return np.ascontiguousarray(np.asarray(m, dtype=np.float64).T, dtype=np.float32).tobytes()
