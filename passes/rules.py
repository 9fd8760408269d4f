"""Small pure decisions shared by the GL passes and the reference renderer (so their reasons agree).

Each returns ``(ok, reason)``: ``ok`` True means the effect is computed, else ``reason`` is a
short human sentence for the ``--stats`` "reason" field ("" when ``ok``).
"""
from __future__ import annotations

import numpy as np

#: relative tolerance (times the scene size) for "a light lies on a receiver's plane"
ON_PLANE_REL = 1e-6
#: |cos| below which a directional light counts as parallel to a receiver's plane
PARALLEL_COS = 1e-6

REASON_ON_PLANE = "light lies on the receiver plane"
REASON_PARALLEL = "directional light is parallel to the receiver plane"
REASON_BEHIND = "light is behind the receiver"
REASON_MIRROR_BEHIND = "mirror seen from behind"
REASON_MIRROR_EDGE_ON = "mirror seen edge-on"


def _plane_nd(plane):
    if hasattr(plane, "normal"):
        return np.asarray(plane.normal, dtype=np.float64), float(plane.d)
    n, d = plane
    return np.asarray(n, dtype=np.float64), float(d)


def light_casts_on(plane, light, scene_size: float) -> tuple[bool, str]:
    """Whether ``light`` (a :class:`passes.frame.Light` or a homogeneous (4,) position) casts
    projected shadows onto the front side of the receiver ``plane`` (a
    :class:`passes.frame.Plane` or ``(n, d)``).

    Point light L: nothing when |n·L + d| ≤ 1e-6·scene_size (light on the plane), nothing when
    n·L + d < 0 (light behind). Directional light xyz: nothing when |n·xyz|/|xyz| ≤ 1e-6
    (parallel: the same degenerate shadow matrix, P·L = 0), nothing when n·xyz < 0 (behind).
    """
    n, d = _plane_nd(plane)
    pos = np.asarray(getattr(light, "position", light), dtype=np.float64)
    xyz, w = pos[:3], float(pos[3])
    if w == 0.0:
        ln = float(np.linalg.norm(xyz))
        c = float(n @ xyz) / ln if ln > 0 else 0.0
        if abs(c) <= PARALLEL_COS:
            return False, REASON_PARALLEL
        if c < 0.0:
            return False, REASON_BEHIND
        return True, ""
    dist = float(n @ (xyz / w)) + d
    if abs(dist) <= ON_PLANE_REL * float(scene_size):
        return False, REASON_ON_PLANE
    if dist < 0.0:
        return False, REASON_BEHIND
    return True, ""


def mirror_faces_eye(plane, eye, scene_size: float) -> tuple[bool, str]:
    """Whether a mirror on ``plane`` can show a reflection to a camera at ``eye``: the eye must
    be on its front side, farther than 1e-6·scene_size from the plane. (Per pixel the
    reference tests the ray against the plane normal, which agrees for any visible point.)"""
    n, d = _plane_nd(plane)
    dist = float(n @ np.asarray(eye, dtype=np.float64)) + d
    if abs(dist) <= ON_PLANE_REL * float(scene_size):
        return False, REASON_MIRROR_EDGE_ON
    if dist < 0.0:
        return False, REASON_MIRROR_BEHIND
    return True, ""


def plane_of(item) -> tuple[np.ndarray, float]:
    """``(n, d)`` of a mirror or receiver: ``item.plane`` when set, else the area-weighted face
    normal through the corner centroid (only a fallback; the editor sets ``plane``)."""
    if item.plane is not None:
        return np.asarray(item.plane.normal, dtype=np.float64), float(item.plane.d)
    p = np.asarray(item.world_positions, dtype=np.float64).reshape(-1, 3, 3)
    a = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]).sum(axis=0)
    ln = float(np.linalg.norm(a))
    n = a / ln if ln > 0 else np.array([0.0, 1.0, 0.0])
    return n, -float(n @ p.reshape(-1, 3).mean(axis=0))


def casting_samples(plane, light, samples, scene_size: float) -> tuple[list[int], str | None]:
    """The indices of the sample lights ``samples`` (k, 4) of ``light`` that cast on the
    receiver ``plane`` (:func:`light_casts_on` each), and what to report: none casts: the
    light's own reason; some do not: how many of k lie on or behind the plane (they still
    count in k); all cast: None."""
    casting = [i for i, s in enumerate(samples) if light_casts_on(plane, s, scene_size)[0]]
    k = len(samples)
    if not casting:
        ok, why = light_casts_on(plane, light, scene_size)
        return casting, why if not ok else "no sample casts on the receiver"
    if len(casting) < k:
        return casting, (f"{k - len(casting)} of {k} samples lie on or behind the receiver "
                         "plane (cast nothing)")
    return casting, None
