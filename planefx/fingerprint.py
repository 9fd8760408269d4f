"""The by-value key of a project's parts for :class:`planefx.Renderer` (is everything but the
camera as it was last call?): their pickle, made in half the time.

Two things cost most of a plain ``pickle.dumps`` of a project: every class is looked up by its
module and name once per dump, and every dataclass goes through ``object.__reduce_ex__``
(``copyreg`` and ``__getnewargs__`` looked up per object). Here the scene model's classes are
in the pickler's memo before it starts (a class is then one reference to its memo entry) and
its dataclasses are reduced to ``(class, (), their __dict__)``: what the default reduction
keeps of them (the class, every field by name and value, types exact). The bytes are a key,
never unpickled; a class this does not know (a plugin's settings) is pickled as usual.
"""
from __future__ import annotations

import dataclasses
import io
import pathlib
import pickle
from itertools import chain
from operator import is_

import numpy as np

from planefx.editor import scene
from planefx.editor.declared import Model
from planefx.passes.settings import Settings
from planefx.passes.builtin_settings import ChainSettings

_known: tuple[dict, dict] | None = None  # (memo seed, dispatch table), made on first use


def fingerprint(value) -> bytes:
    """Bytes equal for equal ``value`` (of the same types, in the same order), different for
    any other; ``pickle`` errors for what does not pickle."""
    seed, table = _known or _make_known()
    out = io.BytesIO()
    pickler = pickle.Pickler(out, pickle.HIGHEST_PROTOCOL)
    pickler.memo = seed
    pickler.dispatch_table = table
    pickler.dump(value)
    return out.getvalue()


def _reduce(obj) -> tuple:
    return type(obj), (), obj.__dict__


def _subclasses(cls: type) -> list[type]:
    out = []
    for sub in cls.__subclasses__():
        out += [sub, *_subclasses(sub)]
    return out


def _make_known() -> tuple[dict, dict]:
    """The memo seed (id -> (index, class)) of the model's classes and the dispatch table of
    its plain dataclasses."""
    global _known
    classes = [*_subclasses(Model), *(v for v in vars(scene).values() if isinstance(v, type)
                                      and dataclasses.is_dataclass(v)),
               ChainSettings, *_subclasses(Settings),
               type(pathlib.Path()), type(pathlib.PurePath())]
    plain = [c for c in classes if dataclasses.is_dataclass(c)
             and c.__reduce_ex__ is object.__reduce_ex__ and c.__reduce__ is object.__reduce__
             and c.__getstate__ is object.__getstate__ and "__slots__" not in vars(c)]
    classes = list(dict.fromkeys(classes))
    _known = ({id(c): (i, c) for i, c in enumerate(classes)}, {c: _reduce for c in plain})
    return _known


def watch(value: tuple | list, after=None):
    """What a value seen again is compared with (its ``holds(value)``: is it as it was?): its
    fingerprint, or None when it does not pickle (``after``: a watch whose ``holds`` was just
    asked of this very ``value``: the fingerprint that made is not made again). Once a value
    holds, ``held(value)`` gives what to compare the next ones with: a :class:`Watch` of it
    where it can be made (it costs a walk of the value once, then less than a pickle per
    call), else the same."""
    made = getattr(after, "_made", None)
    if made is not None and made[0] is value:
        return _Pickled(made[1])
    try:
        return _Pickled(fingerprint(value))
    except Exception:
        return None


class _Pickled:
    """A value's :func:`fingerprint`: :meth:`holds` one that pickles alike."""

    __slots__ = ("_key", "_made")

    def __init__(self, key: bytes):
        self._key, self._made = key, None  # _made: (the value last asked of, its fingerprint)

    def holds(self, value) -> bool:
        try:
            key = fingerprint(value)
        except Exception:
            return False
        self._made = (value, key)  # kept alive: no other value takes its identity
        return key == self._key

    def held(self, value):
        """A :class:`Watch` of ``value`` (which :meth:`holds`), or else this."""
        self._made = None
        return Watch.of(value) or self


#: values that cannot change: compared by identity, the same object is the same value
_LEAVES = frozenset((type(None), bool, int, float, complex, str, bytes,
                     type(pathlib.Path()), type(pathlib.PurePath()),
                     np.float64, np.float32, np.int64, np.int32, np.bool_))
_from = chain.from_iterable


class Watch:
    """The parts of a tuple or list of values (a project's but its camera), by identity:
    :meth:`holds` a value whose every part is as it was when watched (then its
    :func:`fingerprint` is as it was); :meth:`of` makes one, or None for a value with parts
    it cannot tell unchanged (then compare fingerprints)."""

    __slots__ = ("_top", "_objects", "_types", "_dicts", "_lists", "_sizes", "_parts")

    @classmethod
    def of(cls, value: tuple | list) -> "Watch | None":
        objects, dicts, lists, seen = [], [], [], set()
        table = _known_table()[1]

        def known(v) -> bool:  # v immutable, or its mutable parts listed, recursively
            kind = type(v)
            if kind in _LEAVES:
                return True
            if kind is tuple:
                return all(map(known, v))
            if id(v) in seen:
                return True  # a part met before: listed once
            seen.add(id(v))
            if kind is list:
                lists.append(v)
                return all(map(known, v))
            if kind is dict or issubclass(kind, Settings) and _items_only(kind):
                dicts.append(v)
            elif table.get(kind) is _reduce:
                objects.append(v)
                v = v.__dict__
            else:
                return False
            return all(map(known, dict.keys(v))) and all(map(known, dict.values(v)))

        if not all(map(known, value)):
            return None
        w = object.__new__(cls)
        w._top, w._objects, w._dicts, w._lists = tuple(value), objects, dicts, lists
        w._types = [*map(type, objects), *map(type, dicts)]
        w._sizes, w._parts = w._now()
        return w

    def _now(self) -> tuple[list, list]:
        """The sizes of the parts and what they hold, in order."""
        dicts = [*map(vars, self._objects), *self._dicts]
        sizes = [*map(len, dicts), *map(len, self._lists)]
        return sizes, [*_from(map(dict.keys, dicts)), *_from(map(dict.values, dicts)),
                       *_from(self._lists)]

    def held(self, value) -> "Watch":
        return self

    def holds(self, value: tuple | list) -> bool:
        """Is ``value`` (its items the same objects as the watched value's) as it was?"""
        top = self._top
        if len(value) != len(top) or not all(map(is_, value, top)):
            return False
        if [*map(type, self._objects), *map(type, self._dicts)] != self._types:
            return False  # a class assigned to an object or a settings group
        sizes, parts = self._now()
        return sizes == self._sizes and all(map(is_, parts, self._parts))


def _known_table() -> tuple[dict, dict]:
    return _known or _make_known()


def _items_only(kind: type) -> bool:
    """Does a settings group of class ``kind`` pickle as its items alone (its own
    reduction, not a plugin's)?"""
    return kind.__reduce__ is Settings.__reduce__ and kind.__reduce_ex__ is Settings.__reduce_ex__
