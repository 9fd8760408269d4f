"""The opaque pass: every non-transparent item with SPEC §1 shading, depth test and writes on,
no blending, both faces drawn. Mirrors are drawn with their own shaded colour, except those an
earlier pass has already made final in the view (``rc.resolved``: the reflection pass's
reflected mirrors)."""
from __future__ import annotations

from .base import Pass, RenderContext, View
from .frame import Frame
from .glstate import GLState


class OpaquePass(Pass):
    name = "opaque"
    in_reflections = True
    state = GLState()

    def skip_reason(self, frame: Frame) -> str | None:
        if not any(not it.transparent for it in frame.items):
            return "no opaque objects"
        return None

    def draw(self, rc: RenderContext, frame: Frame, view: View) -> None:
        rc.apply(self.state, view)
        rc.painter.set_lights(frame, view)
        done = rc.resolved(view)
        rc.painter.draw_batch([it for it in frame.items if not it.transparent and view.draws(it)
                               and it.name not in done], view)
