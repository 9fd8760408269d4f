"""The opaque pass: every non-transparent item with SPEC §1 shading, depth test and writes on,
no blending. Mirrors are drawn with their own shaded colour, except those an earlier pass has
already made final in the view (``rc.resolved``: the reflection pass's reflected mirrors).

Both faces of a triangle are shaded (a back face with the negated normal, SPEC §1), but a
closed item (:func:`topology.closed`) seen from outside never shows a back face: its back faces
are culled, which halves what llvmpipe spends on them. Items the eye may be inside of are drawn
whole, and so are those the near plane may cut open. A mirror's clip plane can open a closed
item in a reflected view, but only where the item itself, in the real scene, covers the mirror.
"""
from __future__ import annotations

from . import topology
from .base import Pass, RenderContext, View
from .frame import Frame
from .glstate import GLState, changed


class OpaquePass(Pass):
    name = "opaque"
    in_reflections = True
    state = GLState()

    def skip_reason(self, frame: Frame) -> str | None:
        if not any(not it.transparent for it in frame.items):
            return "no opaque objects"
        return None

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        done = rc.resolved(view)
        items = [it for it in frame.items
                 if not it.transparent and view.draws(it) and it.name not in done]
        if not items:
            return
        rc.painter.set_lights(frame, view)
        near = view.near_radius
        closed = [topology.closed(it.mesh) and not topology.encloses(it, view.eye, near)
                  for it in items]
        for culled in (True, False):
            group = [it for it, c in zip(items, closed) if c == culled]
            if group:
                rc.apply(changed(self.state, cull="back") if culled else self.state, view)
                rc.painter.draw_batch(group, view, faces="front" if culled else "all")
