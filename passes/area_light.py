"""The sample lights of an area light (SPEC "Extensions", "Soft shadows"): pure float64 math.

The GL shadow pass and the CPU reference both cast soft shadows from these samples, so they
shadow from the very same points and directions.

Conventions
-----------
- World space, right-handed, +Y up; lengths in scene units; angles in radians (the file's
  ``angle_deg`` is converted once, at load).
- A light is homogeneous (4,): w = 1 a point light at xyz (any w ≠ 0 means xyz / w), w = 0 a
  directional light whose xyz points from the scene towards the light.
- Sample i of k (i = 0 … k − 1) turns by the golden angle: φᵢ = i · π · (3 − √5).
- Sample lights are returned homogeneous, ``(k, 4)`` float64: points ``(Sᵢ, 1)``, unit
  directions ``(dᵢ, 0)``.
"""
from __future__ import annotations

import math
import numbers

import numpy as np

from . import math3d

__all__ = ["GOLDEN_ANGLE", "golden_angles", "sphere_points", "disc_basis", "disc_directions",
           "disc_points", "sample_lights", "physical_samples"]

#: φᵢ = i · GOLDEN_ANGLE (radians)
GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))


def _count(count) -> int:
    if isinstance(count, bool) or not isinstance(count, numbers.Integral):
        raise TypeError(f"sample count must be an integer, got {count!r}")
    if count < 1:
        raise ValueError(f"sample count must be >= 1, got {count!r}")
    return int(count)


def golden_angles(count: int, /) -> np.ndarray:
    """``(k,)`` φᵢ = i · π · (3 − √5), radians (not reduced modulo 2π)."""
    return np.arange(_count(count), dtype=np.float64) * GOLDEN_ANGLE


def sphere_points(center, /, *, radius: float, count: int) -> np.ndarray:
    """``(k, 3)`` Fibonacci points on the sphere of ``radius`` about ``center`` (world xyz):
    Sᵢ = center + r · (ρᵢ cos φᵢ, zᵢ, ρᵢ sin φᵢ), zᵢ = 1 − (2i + 1)/k, ρᵢ = √(1 − zᵢ²).

    zᵢ (world y) runs from near the top (1 − 1/k) to near the bottom; radius 0 gives k copies
    of ``center``. Raises ValueError for a negative or non-finite radius."""
    k = _count(count)
    radius = float(radius)
    if not (radius >= 0.0 and math.isfinite(radius)):
        raise ValueError(f"area light radius must be finite and >= 0, got {radius!r}")
    c = np.asarray(center, dtype=np.float64).reshape(3)
    phi = golden_angles(k)
    z = 1.0 - (2.0 * np.arange(k, dtype=np.float64) + 1.0) / k
    rho = np.sqrt(1.0 - z * z)
    unit = np.stack([rho * np.cos(phi), z, rho * np.sin(phi)], axis=1)
    return c + radius * unit


def disc_basis(direction, /) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(ℓ, u, v)``: ℓ = normalize(direction); e = world X if |ℓ·X| < 0.9 else world Z;
    u = normalize(ℓ × e), v = ℓ × u. An orthonormal right-handed frame (u × v = ℓ).
    A zero or non-finite direction raises :class:`math3d.DegenerateError`."""
    ell = math3d.normalize(direction, what="light direction")
    e = np.array([1.0, 0.0, 0.0]) if abs(ell[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    u = math3d.normalize(np.cross(ell, e), what="disc basis vector")
    return ell, u, np.cross(ell, u)


def disc_directions(direction, /, *, angle_rad: float, count: int) -> np.ndarray:
    """``(k, 3)`` unit directions filling the cone of half-angle ``angle_rad`` about
    ``direction`` (a Fibonacci disc on the tangent plane, centrally projected):
    (xᵢ, yᵢ) = √((i + ½)/k) · (cos φᵢ, sin φᵢ), dᵢ = normalize(ℓ + tan θ · (xᵢ u + yᵢ v)),
    with (ℓ, u, v) from :func:`disc_basis`.

    Every dᵢ makes the angle atan(tan θ · √((i + ½)/k)) < θ with ℓ. Angle 0 gives k copies of
    ℓ itself (not renormalised). Raises ValueError unless 0 ≤ angle < π/2."""
    k = _count(count)
    angle_rad = float(angle_rad)
    if not (0.0 <= angle_rad < math.pi / 2):
        raise ValueError(f"area light angle must be in [0, pi/2) radians, got {angle_rad!r}")
    ell, u, v = disc_basis(direction)
    if angle_rad == 0.0:
        return np.tile(ell, (k, 1))
    phi = golden_angles(k)
    s = np.sqrt((np.arange(k, dtype=np.float64) + 0.5) / k)
    x, y = s * np.cos(phi), s * np.sin(phi)
    d = ell + math.tan(angle_rad) * (x[:, None] * u + y[:, None] * v)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def disc_points(center, normal, /, *, radius: float, count: int) -> np.ndarray:
    """``(k, 3)`` Fibonacci points on the disc of ``radius`` through ``center`` facing
    ``normal`` (SPEC "Physical light": the receiver's plane normal):
    Sᵢ = center + r · √((i + ½)/k) · (cos φᵢ u + sin φᵢ v), (u, v) from
    :func:`disc_basis` (``normal``). Radius 0 gives k copies of ``center``."""
    k = _count(count)
    radius = float(radius)
    if not (radius >= 0.0 and math.isfinite(radius)):
        raise ValueError(f"area light radius must be finite and >= 0, got {radius!r}")
    _, u, v = disc_basis(normal)
    phi = golden_angles(k)
    s = radius * np.sqrt((np.arange(k, dtype=np.float64) + 0.5) / k)
    c = np.asarray(center, dtype=np.float64).reshape(3)
    return c + (s * np.cos(phi))[:, None] * u + (s * np.sin(phi))[:, None] * v


def physical_samples(light, normal, /) -> np.ndarray:
    """The sample lights of ``light`` for a receiver of plane normal ``normal`` in the
    physical light model, ``(k, 4)``: a point light with a radius samples the disc facing
    the receiver (:func:`disc_points`), a directional one its cone (as
    :func:`sample_lights`); a light without either is itself alone."""
    pos = np.asarray(light.position, dtype=np.float64).reshape(4)
    if not light.area or pos[3] == 0.0:
        return sample_lights(light)
    s = disc_points(pos[:3] / pos[3], normal, radius=light.radius, count=light.samples)
    return np.concatenate([s, np.ones((len(s), 1))], axis=1)


def sample_lights(light, /) -> np.ndarray:
    """The sample lights a :class:`passes.frame.Light` casts shadows from, ``(k, 4)``.

    An area light (``light.area``: radius > 0 or angle > 0) gives its ``light.samples`` sample
    lights (:func:`sphere_points` with w = 1, :func:`disc_directions` with w = 0); any other
    light gives itself alone, ``light.position`` as one row (SPEC: k only matters when r > 0 or
    θ > 0; with one sample, f = count / 1 is today's hard shadow)."""
    pos = np.asarray(light.position, dtype=np.float64).reshape(4)
    if not light.area:
        return pos[None].copy()
    k = _count(light.samples)
    if pos[3] == 0.0:
        d = disc_directions(pos[:3], angle_rad=light.angle_rad, count=k)
        return np.concatenate([d, np.zeros((k, 1))], axis=1)
    s = sphere_points(pos[:3] / pos[3], radius=light.radius, count=k)
    return np.concatenate([s, np.ones((k, 1))], axis=1)
