"""The frame as plugin passes see it: read-only, so a plugin cannot change what the other
passes draw (emptying ``frame.items`` used to blank the image).

:func:`read_only` gives a view of a :class:`~passes.frame.Frame` in O(items): its ``items``
and ``lights`` are tuples, the frame, its items, camera, lights and meshes refuse assignment
(``dataclasses.FrozenInstanceError``), every numpy array in them is a read-only view, and
``passes`` gives a fresh copy of the pass settings at each access (reading works as on the
real frame; changing the copy changes nothing). ``dataclasses.replace`` and ``copy`` of a
read-only object give an ordinary, mutable one: a plugin's own copy.
"""
from __future__ import annotations

import copy
from dataclasses import FrozenInstanceError

import numpy as np

from .frame import Camera, DrawItem, Frame, Light, Mesh, Plane

__all__ = ["read_only", "ReadOnlyFrame", "ReadOnlyItem"]


class _ReadOnly:
    """Mixin: refuses assignment; ``replace`` / ``copy`` give a plain ``_base`` object."""

    __slots__ = ()
    _base: type

    def __new__(cls, *args, **kwargs):  # dataclasses.replace() -> an ordinary object
        return cls._base(*args, **kwargs)

    def __setattr__(self, name, value):
        raise FrozenInstanceError(f"the frame is read-only for plugin passes (cannot set "
                                  f"{type(self).__name__}.{name})")

    def __delattr__(self, name):
        raise FrozenInstanceError(f"the frame is read-only for plugin passes (cannot delete "
                                  f"{type(self).__name__}.{name})")

    def __copy__(self):
        new = object.__new__(self._base)
        new.__dict__.update(self.__dict__)
        return new

    def __deepcopy__(self, memo):
        new = object.__new__(self._base)
        new.__dict__.update(copy.deepcopy(self.__dict__, memo))
        return new


def _kind(base: type) -> type:
    return type(f"ReadOnly{base.__name__}", (_ReadOnly, base), {"_base": base})


ReadOnlyItem = _kind(DrawItem)
_ReadOnlyMesh, _ReadOnlyCamera = _kind(Mesh), _kind(Camera)
_ReadOnlyLight, _ReadOnlyPlane = _kind(Light), _kind(Plane)


class ReadOnlyFrame(_kind(Frame)):
    """A read-only view of a frame (see the module docstring)."""

    _base = Frame

    @property
    def passes(self):  # a copy each time: the settings objects are mutable
        return copy.deepcopy(self.__dict__["_passes"])


def _view(value):
    if isinstance(value, np.ndarray):
        v = value.view()
        v.flags.writeable = False
        return v
    return value


def _frozen(obj, cls, **over):
    new = object.__new__(cls)
    new.__dict__.update({k: _view(v) for k, v in vars(obj).items()})
    new.__dict__.update(over)
    return new


def _item(it: DrawItem) -> DrawItem:
    over = {"mesh": _frozen(it.mesh, _ReadOnlyMesh)}
    if it.plane is not None:
        over["plane"] = _frozen(it.plane, _ReadOnlyPlane)
    return _frozen(it, ReadOnlyItem, **over)


def read_only(frame: Frame) -> Frame:
    """A read-only view of ``frame`` (itself if it is one already)."""
    if isinstance(frame, ReadOnlyFrame):
        return frame
    d = vars(frame)
    return _frozen(frame, ReadOnlyFrame, items=tuple(_item(it) for it in frame.items),
                   lights=tuple(_frozen(li, _ReadOnlyLight) for li in frame.lights),
                   camera=_frozen(frame.camera, _ReadOnlyCamera), _passes=d["passes"])
