"""Placeholder: the transparent pass is being written (see its issue)."""
from .base import Pass


class TransparentPass(Pass):
    name = "transparent"

    def skip_reason(self, frame):
        return "not implemented yet"
