"""``cached``: a property computed once per object, stored in its ``__dict__``.

As :class:`functools.cached_property` (which it replaces for the frame's data and views), but
without the lock Python 3.11's takes on every first access (~1.5 us against ~0.4 us: a
moving camera's frame makes ~20 first accesses on new views, cameras and frames). The first
access computes the value and stores it under the property's name in the instance's
``__dict__`` (frozen dataclasses too, as ``cached_property`` does), which later accesses read
without calling the descriptor: a non-data descriptor.
"""
from __future__ import annotations


class cached:  # noqa: N801 (named like the property it stands for)
    """A non-data descriptor: ``fn(obj)`` worked out on the first access, kept in ``obj``."""

    def __init__(self, fn):
        self.fn = fn
        self.name = fn.__name__
        self.__doc__ = fn.__doc__

    def __set_name__(self, owner, name: str) -> None:
        self.name = name

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        value = obj.__dict__[self.name] = self.fn(obj)
        return value
