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


def _view(a: np.ndarray) -> np.ndarray:
    v = a.view()
    v.flags.writeable = False
    return v


def _frozen(obj, cls, **over):
    new = object.__new__(cls)
    d = new.__dict__
    for k, v in vars(obj).items():
        d[k] = _view(v) if type(v) is np.ndarray else v
    d.update(over)
    return new


def _mesh(mesh: Mesh, seen: dict) -> Mesh:
    """``mesh`` itself when it is read-only already (frozen, arrays not writeable: the
    editor's meshes), else a read-only copy; one per mesh however many items share it."""
    if not (mesh.positions.flags.writeable or mesh.normals.flags.writeable):
        return mesh
    hit = seen.get(id(mesh))
    if hit is None:
        hit = seen[id(mesh)] = _frozen(mesh, _ReadOnlyMesh)
    return hit


def _item(it: DrawItem, seen: dict) -> DrawItem:
    over = {"mesh": _mesh(it.mesh, seen)}
    if it.plane is not None:
        over["plane"] = _frozen(it.plane, _ReadOnlyPlane)
    return _frozen(it, ReadOnlyItem, **over)


def read_only(frame: Frame) -> Frame:
    """A read-only view of ``frame`` (itself if it is one already)."""
    if isinstance(frame, ReadOnlyFrame):
        return frame
    d, seen = vars(frame), {}
    return _frozen(frame, ReadOnlyFrame, items=tuple(_item(it, seen) for it in frame.items),
                   lights=tuple(_frozen(li, _ReadOnlyLight) for li in frame.lights),
                   camera=_frozen(frame.camera, _ReadOnlyCamera), _passes=d["passes"])
