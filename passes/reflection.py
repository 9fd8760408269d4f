"""Placeholder: the reflection pass is being written (see its issue)."""
from .base import Pass


class ReflectionPass(Pass):
    name = "reflection"

    def skip_reason(self, frame):
        return "not implemented yet"
