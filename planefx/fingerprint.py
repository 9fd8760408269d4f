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
