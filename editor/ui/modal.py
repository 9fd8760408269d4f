"""G, R, S with the mouse and typed numbers: pure math, no Dear PyGui (the navigator feeds it
the mouse and the keys, :func:`actions.apply_transform` applies what it returns).

A transform is always computed from where it started: the mouse's whole offset from the
point where the key was pressed (never added up move by move), so moving back to that point
gives the start again exactly, and a number typed replaces the mouse. A move that starts
where the last one ended (same view, same selection, nothing else changed) keeps its pixels'
worth of scene units (``scale_of``), so G 40 px right, G 40 px left gives the same float64.

- **move** (G): the offset in pixels times the scene units a pixel spans at the pivot's
  depth, along the screen's right and up (free), or, along an axis, the offset's part along
  that axis's direction on screen; a typed number is the distance along the axis (X when
  none is chosen). The distance is rounded to a tenth of a pixel's worth, a power of ten
  (:attr:`Modal.step`), so a move and the same move back cancel exactly. Ctrl puts the
  active object's position on the world grid of ``snap_length`` (the moved components).
- **turn** (R): the angle the mouse turned about the pivot's pixel, about the view
  direction (free) or a world axis; typed: degrees. Ctrl: steps of ``snap_angle_deg``.
- **scale** (S): the ratio of the mouse's distances from the pivot's pixel, uniform (free)
  or along the active object's own axis; typed: the factor. Ctrl: steps of ``snap_factor``.
"""
from __future__ import annotations

import math

import numpy as np

from planefx.passes import frame as fr
from planefx.passes import math3d

from .gizmo import axis_rotation

__all__ = ["Modal", "LABELS", "TYPED_KEYS", "HINT"]

LABELS = {"translate": "Move", "rotate": "Rotate", "scale": "Scale"}
#: the keys of a running G/R/S (on the status line after the readout)
HINT = "X/Y/Z: axis; type a number; Ctrl: snap; Enter or click: done; Esc: cancel"
#: what a typed key adds to the number
TYPED_KEYS = tuple("0123456789.-")


class Modal:
    """One G/R/S: ``kind`` (translate, rotate, scale) seen through ``camera``, about
    ``pivot`` (world), started with the mouse at ``start_px``; ``own_axes`` (3, 3) the active
    object's axes as rows (scale), ``anchor`` the active object's starting translation (grid
    snapping). ``axis`` 0, 1, 2 or None; ``typed`` the number typed so far."""

    def __init__(self, kind: str, camera: fr.Camera, pivot, start_px, *, own_axes=None,
                 anchor=None, scale_of: "Modal | None" = None):
        self.kind, self.camera = kind, camera
        self.pivot = np.asarray(pivot, dtype=np.float64)
        self.start = np.asarray(start_px, dtype=np.float64)
        self.own_axes = np.eye(3) if own_axes is None else np.asarray(own_axes, np.float64)
        self.anchor = np.zeros(3) if anchor is None else np.asarray(anchor, np.float64)
        self.axis: int | None = None
        self.typed = ""
        (c,), _ = math3d.project_to_pixels([self.pivot], camera.clip_from_world,
                                           camera.size_px)
        self.centre = np.asarray(c, dtype=np.float64)
        vfw = camera.view_from_world
        self.right, self.up = vfw[0, :3].copy(), vfw[1, :3].copy()
        self.back = vfw[2, :3].copy()
        if scale_of is not None:  # the move before, ended here: the same pixels, the same units
            self.per_px, self.step, self.places = scale_of.per_px, scale_of.step, \
                scale_of.places
            self.dirs = scale_of.dirs
            return
        depth = max(-float((vfw @ np.array([*self.pivot, 1.0]))[2]), camera.near)
        #: scene units one pixel spans at the pivot's depth
        self.per_px = math3d.world_per_pixel(depth, camera.fov_y_rad, camera.size_px[1])
        #: the power of ten at most a tenth of a pixel: what moves are rounded to
        self.step = 10.0 ** math.floor(math.log10(self.per_px / 10.0))
        self.places = max(0, -int(math.floor(math.log10(self.step))))
        #: pixels per scene unit along each world axis at the pivot (None: the axis points
        #: at the viewer)
        self.dirs = [self._screen_dir(np.eye(3)[k]) for k in range(3)]

    # -- keys

    def constrain(self, axis: int) -> None:
        """X, Y, Z: along that axis; the same again: free."""
        self.axis = None if self.axis == axis else axis

    def type_key(self, ch: str) -> None:
        """A digit, '.', '-' (toggles the sign) or '\\b' (backspace)."""
        if ch == "\b":
            self.typed = self.typed[:-1]
        elif ch == "-":
            self.typed = self.typed[1:] if self.typed.startswith("-") else "-" + self.typed
        elif ch == "." and "." in self.typed:
            return
        else:
            self.typed += ch

    def number(self) -> float | None:
        """The typed number (None: none, or only a sign or a point so far)."""
        try:
            return float(self.typed)
        except ValueError:
            return None

    # -- the change so far

    def _axis_vector(self) -> np.ndarray:
        if self.kind == "scale":
            return self.own_axes[self.axis]
        return np.eye(3)[self.axis]

    def _screen_dir(self, axis) -> np.ndarray | None:
        """Pixels per scene unit along world ``axis`` at the pivot (None: it points at us)."""
        ln = self.per_px * 50.0
        pts, ok = math3d.project_to_pixels([self.pivot, self.pivot + ln * axis],
                                           self.camera.clip_from_world, self.camera.size_px)
        d = (pts[1] - pts[0]) / ln
        if not ok.all() or float(np.linalg.norm(d)) * self.per_px < 0.05:
            return None
        return d

    def change(self, pos_px, *, snap=None) -> dict:
        """``{"translate": vec}``, ``{"rotate": 3x3, "pivot": p}`` or ``{"scale": factors,
        "pivot": p}`` for the mouse at ``pos_px`` (or the typed number); ``snap`` the
        (length, angle_deg, factor) steps with Ctrl held, else None."""
        d_px = np.asarray(pos_px, dtype=np.float64) - self.start
        typed = self.number()
        if self.kind == "translate":
            return {"translate": self._move(d_px, typed, snap)}
        if self.kind == "rotate":
            axis = self.back if self.axis is None else np.eye(3)[self.axis]
            if typed is not None:
                angle = math.radians(typed)
            else:
                a0 = math.atan2(*(self.start - self.centre)[::-1])
                a1 = math.atan2(*(self.start + d_px - self.centre)[::-1])
                turn = (a1 - a0 + math.pi) % (2.0 * math.pi) - math.pi
                facing = float(axis @ (np.asarray(self.camera.eye) - self.pivot)) > 0
                angle = -turn if facing else turn
                if snap:
                    angle = math.radians(round(math.degrees(angle) / snap[1]) * snap[1])
                angle = math.radians(round(math.degrees(angle), 3))
            return {"rotate": axis_rotation(axis, angle), "pivot": self.pivot,
                    "angle_deg": math.degrees(angle)}
        if typed is not None:
            f = typed
        else:
            r0 = float(np.linalg.norm(self.start - self.centre))
            f = float(np.linalg.norm(self.start + d_px - self.centre)) / max(r0, 1e-9)
            if snap:
                f = round(f / snap[2]) * snap[2]
            f = round(max(f, 0.01), 4)
        factors = (f, f, f) if self.axis is None else tuple(
            f if k == self.axis else 1.0 for k in range(3))
        return {"scale": factors, "pivot": self.pivot}

    def _move(self, d_px, typed, snap) -> np.ndarray:
        if self.axis is not None:
            axis = self._axis_vector()
            if typed is not None:
                amount = typed
            else:
                s = self.dirs[self.axis]
                amount = 0.0 if s is None else float(d_px @ s) / float(s @ s)
                amount = round(amount, self.places)
            delta = amount * axis
            if snap and typed is None:
                delta[self.axis] = self._on_grid(self.axis, delta[self.axis], snap[0])
            return delta
        if typed is not None:
            return np.array([typed, 0.0, 0.0])
        delta = (float(d_px[0]) * self.right - float(d_px[1]) * self.up) * self.per_px
        delta = np.array([round(float(x), self.places) for x in delta])
        if snap:
            delta = np.array([self._on_grid(k, delta[k], snap[0]) for k in range(3)])
        return delta

    def _on_grid(self, k: int, dk: float, step: float) -> float:
        """The change of component ``k`` that puts the anchor on the world grid."""
        target = round((self.anchor[k] + dk) / step) * step
        return round(target - float(self.anchor[k]), 12) + 0.0

    def readout(self, change: dict) -> str:
        """The header while it runs, e.g. ``Move X: 2.000 (typed)``."""
        axis = "" if self.axis is None else f" {'XYZ'[self.axis]}"
        if self.kind == "scale" and self.axis is not None:
            axis += " (own axis)"
        typed = f"  [typed {self.typed}]" if self.typed else ""
        if self.kind == "translate":
            d = change["translate"]
            if self.axis is not None:
                amount = f"{float(d[self.axis]):.{min(self.places, 6)}f}"
            else:
                amount = ", ".join(f"{float(x):.{min(self.places, 6)}f}" for x in d)
                amount += f"  (|d| {float(np.linalg.norm(d)):.{min(self.places, 6)}f})"
        elif self.kind == "rotate":
            amount = f"{change['angle_deg']:.3f} deg"
        else:
            amount = f"x{change['scale'][0 if self.axis is None else self.axis]:.4g}"
        return f"{LABELS[self.kind]}{axis}: {amount}{typed}"

    def guide(self) -> tuple[np.ndarray, np.ndarray, int] | None:
        """The axis line to draw through the pivot: two world points and the axis (None when
        free)."""
        if self.axis is None:
            return None
        axis = self._axis_vector()
        ln = self.per_px * max(self.camera.size_px) * 2.0
        return self.pivot - ln * axis, self.pivot + ln * axis, self.axis
