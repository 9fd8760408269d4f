"""What the passes keep across frames holds no frame once its renderer is released: a script
that renders a frame of its own meshes (the Python API's ``render_frame``) and moves on gets
the frame's memory back (its meshes, its items and what they keep: world corners, normals,
bounding boxes), as it did when the main view was kept weakly."""
from __future__ import annotations

import gc
import weakref
from dataclasses import replace
from pathlib import Path

import numpy as np

from planefx.editor.build import build_frame
from planefx.editor.project import load_project
from planefx.passes import gl
from planefx.passes.frame import Mesh

ROOT = Path(__file__).resolve().parents[2]


def _own_meshes(frame):
    """``frame`` with copies of its items and meshes that no cache of the loader holds."""
    return replace(frame, items=[replace(it, mesh=Mesh(
        f"own:{it.name}", np.array(it.mesh.positions), np.array(it.mesh.normals)))
        for it in frame.items])


def test_a_released_renderers_last_frame_is_freed(gl_ctx):
    from planefx.passes.renderer import Renderer
    frame = _own_meshes(build_frame(load_project(ROOT / "projects" / "showcase.json"),
                                    size=(32, 18)))
    r = Renderer(ctx=gl_ctx)
    r.render(frame)
    gone = weakref.ref(frame)
    meshes = [weakref.ref(it.mesh) for it in frame.items]
    r.release()
    gl.glBindFramebuffer(gl.FRAMEBUFFER, 0)  # as the make_renderer fixture leaves the context
    del frame, r
    gc.collect()
    holders = [type(o).__name__ for o in gc.get_referrers(gone())] if gone() else []
    assert gone() is None, f"the frame is still held (by {holders})"
    assert all(m() is None for m in meshes)
