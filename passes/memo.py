"""Work one frame repeats from the frame before, kept by value.

A frame of an unchanged scene (or of one where only some items moved) asks the same questions
again: the same draw's instance rows and culled triangles, the same screen rectangles, the
same shadow extents. :class:`Memo` keeps the answers of the current generation and of the
one before it, keyed by the *values* they depend on (matrix bytes, mesh keys, settings: never
object identities, so an editor that rebuilds its frame still hits), and drops older ones, so
what it holds stays bounded by about two frames' worth. Keys are built by the caller; a key
must hold everything the answer depends on.

Things it keys on are assumed not to change after they are made (a :class:`~passes.frame.
DrawItem`'s arrays, like its cached ``world_positions``).
"""
from __future__ import annotations

import numpy as np

class Memo:
    """Answers by key, for this generation and the last. ``next_frame()`` starts a new
    generation (the chain calls it per frame); one also starts by itself once this one holds
    ``limit`` answers or ``max_bytes`` (the sizes given to :meth:`put`). Each answer is held
    with its size, so a key is hashed once per lookup or store."""

    def __init__(self, limit: int = 512, max_bytes: int = 16 << 20) -> None:
        self.limit, self.max_bytes = limit, max_bytes
        self._new: dict = {}  # key -> (answer, nbytes), this generation
        self._old: dict = {}  # the same, the last generation
        self._bytes = 0  # what this generation holds
        self._marker = None

    def get(self, key, default=None):
        hit = self._new.get(key)
        if hit is None:
            hit = self._old.pop(key, None)  # the last generation's: moved into this one
            if hit is None:
                return default
            self._store(key, hit)
        return hit[0]

    def put(self, key, value, nbytes: int = 0):
        """Keep ``value`` for ``key`` (``nbytes``: what it holds, towards ``max_bytes``);
        returns ``value``."""
        self._store(key, (value, nbytes))
        return value

    def _store(self, key, held: tuple) -> None:
        if len(self._new) >= self.limit or self._bytes + held[1] > self.max_bytes:
            self.next_frame()
        self._new[key] = held
        self._bytes += held[1]

    def start(self, marker) -> None:
        """:meth:`next_frame` when ``marker`` is not the one of the last call: a pass passes
        the frame's :class:`~passes.base.RenderContext` (one per frame) from its ``draw``."""
        if marker is not self._marker:
            self._marker = marker
            self.next_frame()

    def next_frame(self) -> None:
        self._old, self._new, self._bytes = self._new, {}, 0

    def clear(self) -> None:
        self._new, self._old, self._bytes = {}, {}, 0
        self._marker = None


def array_key(a):
    """A hashable key of None, a number, a sequence or an array: its float64 bytes."""
    if a is None:
        return None
    return np.asarray(a, dtype=np.float64).tobytes()
