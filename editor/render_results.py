"""What the editor's render thread (:mod:`editor.render_thread`) hands back — a viewport
frame or a PNG export — and when a new frame is only a camera move (rendered without MSAA
while it moves)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planefx.passes.frame import Frame

__all__ = ["ViewResult", "ExportResult", "camera_moved"]

_VIEW = ("eye", "target", "up", "fov_y_rad", "near", "far")  # what of a camera may move


@dataclass(frozen=True)
class ViewResult:
    """A finished viewport frame: ``image`` (h, w, 3) uint8 top row first (None when the
    render failed: see ``error``), the chain's ``stats``, ``tag`` as given to
    :meth:`RenderThread.request`, ``wall_ms`` render + readback as the thread measured it,
    ``gl_objects`` the buffers and vertex arrays the renderer's painter holds afterwards."""

    tag: object
    image: np.ndarray | None
    stats: object = None
    wall_ms: float = 0.0
    error: str | None = None
    gl_objects: int = 0


@dataclass(frozen=True)
class ExportResult:
    """A finished PNG export: ``path`` written, or ``error`` saying why not."""

    path: Path
    size_px: tuple[int, int]
    error: str | None = None
    stats: object = None



def camera_moved(before: Frame, after: Frame) -> bool:
    """Does ``after`` differ from ``before`` only by its camera's view (eye, target, up,
    field of view, clip planes; not its size)? Items, lights and settings by value."""
    a, b = before.camera, after.camera
    if tuple(a.size_px) != tuple(b.size_px) or len(before.items) != len(after.items) or all(
            np.array_equal(getattr(a, k), getattr(b, k)) for k in _VIEW):
        return False  # another size or other objects, or nothing moved
    try:
        return (all(x is y or x.key == y.key for x, y in zip(before.items, after.items))
                and [li.key for li in before.lights] == [li.key for li in after.lights]
                and np.array_equal(before.background, after.background)
                and before.ambient == after.ambient and bool(before.passes == after.passes))
    except (ValueError, TypeError):  # settings that do not compare by value: not a move
        return False
