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
from .memo import Memo


class OpaquePass(Pass):
    name = "opaque"
    in_reflections = True
    state = GLState()

    def __init__(self) -> None:
        super().__init__()
        # (ids of a frame's items, the view's exclusions, names resolved in it) -> (the
        # frame's items, the opaque ones to draw, which are closed): no view moves them; for
        # this frame and the last (no older frame's items or meshes held)
        self._drawn = Memo()

    def skip_reason(self, frame: Frame) -> str | None:
        if not any(not it.transparent for it in frame.items):
            return "no opaque objects"
        return None

    def _opaque(self, frame: Frame, view: View, done) -> tuple[list, list]:
        """The items to draw in ``view`` and which of them are closed (kept by the identity
        of the frame's items, held by the entry: items are not changed once made)."""
        key = (*map(id, frame.items), view.exclude, tuple(sorted(done)) if done else ())
        hit = self._drawn.get(key)
        if hit is None:
            items = [it for it in frame.items
                     if not it.transparent and view.draws(it) and it.name not in done]
            hit = self._drawn.put(key, (tuple(frame.items), items,
                                        [topology.closed(it.mesh) for it in items]))
        return hit[1], hit[2]

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        self._drawn.start(rc)
        items, closed = self._opaque(frame, view, rc.resolved(view))
        if not items:
            return
        rc.painter.set_lights(frame, view)
        near = view.near_radius
        outside = [c and not topology.encloses(it, view.eye_xyz, near)
                   for it, c in zip(items, closed)]
        for culled in (True, False):
            group = [it for it, c in zip(items, outside) if c == culled]
            if group:
                rc.apply(changed(self.state, cull="back") if culled else self.state, view)
                rc.painter.draw_batch(group, view, faces="front" if culled else "all")
