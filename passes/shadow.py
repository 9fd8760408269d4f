"""Placeholder: the shadow pass is being written (see its issue)."""
from .base import Pass


class ShadowPass(Pass):
    name = "shadow"

    def skip_reason(self, frame):
        return "not implemented yet"
