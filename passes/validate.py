"""Checking decoded JSON with its path: one toolkit for project files, pass settings (built-in
and plugin alike) and the editor's edits, so every bad value gets the same one-line reason.

``At(file, "$", data)`` wraps a value with its JSON path; its checks return the checked value
or raise :class:`InputError` whose ``str`` is SPEC's line ``FILE: $.path: reason`` (``file``
None: ``$.path: reason``). Paths are written as SPEC writes them: ``$.objects[1].mesh.radius``,
keys that are not identifiers quoted (``$["my key"]``). Nothing a file says reaches a message
whole (SPEC "Limits and trust"): values are shown cut to 40 characters (:func:`show`), names
and other strings to about 80 (:func:`quote`), long keys in a path are cut, and the line itself
is kept to a few hundred characters.

:func:`read_json` and :func:`scan` bound what a document may make the checks do: a text of more
values and keys than the ``json_items`` budget is refused from its punctuation before it is
decoded (:func:`json_items`), integer literals too long to convert are refused with their
path, and so is nesting deeper than the ``json_depth`` budget (:mod:`passes.limits`), before
anything walks the document recursively.
"""
from __future__ import annotations

import copy
import difflib
import json
import math
import re
from typing import Any, Callable, NoReturn

from .limits import DEFAULT_LIMITS

__all__ = ["InputError", "WrongKind", "At", "Fields", "child", "kind", "show", "quote",
           "clip", "num_str", "json_items", "read_json", "scan", "plain"]

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
#: longest key written whole in a JSON path, longest path and reason in a message
_KEY_CHARS, _PATH_CHARS, _REASON_CHARS = 40, 200, 300


def clip(text: str, n: int) -> str:
    """``text`` cut to about ``n`` characters, the cut said: ``abc... (12345 characters)``."""
    return text if len(text) <= n else f"{text[:n]}... ({len(text)} characters)"


def quote(text: str, n: int = 80) -> str:
    """``repr(text)`` for a message, cut to about ``n`` characters (a name, a file path)."""
    return repr(text) if len(text) <= n else f"{text[:n]!r}... ({len(text)} characters)"


def child(path: str, key: str | int) -> str:
    """The path of ``key`` (an array index or an object key) below ``path``; a long key is
    cut (``$["aaaa...(5000 characters)"]``)."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    if len(key) > _KEY_CHARS:
        return f"{path}[{json.dumps(f'{key[:_KEY_CHARS]}... ({len(key)} characters)')}]"
    return f"{path}.{key}" if _IDENT.match(key) else f"{path}[{json.dumps(key)}]"


def _clip_middle(text: str, n: int) -> str:
    return text if len(text) <= n else f"{text[:n // 2]}...{text[-n // 2:]}"


class InputError(ValueError):
    """A bad input value. ``str(e)`` is ``FILE: JSON_PATH: REASON`` (parts that are None left
    out: ``json_path`` None for an unreadable file or invalid JSON)."""

    def __init__(self, file: str | None, json_path: str | None, reason: str):
        self.file = None if file is None else str(file)
        self.json_path = json_path
        self.reason = reason
        super().__init__(str(self))

    def __str__(self) -> str:
        path = None if self.json_path is None else _clip_middle(self.json_path, _PATH_CHARS)
        reason = clip(self.reason, _REASON_CHARS)
        return ": ".join(p for p in (self.file, path, reason) if p is not None)


class WrongKind(InputError, TypeError):
    """A value of the wrong kind (a string where a number belongs...): also a TypeError."""


def kind(value: Any) -> str:
    """What a JSON value is, in words: "a number", "an array", ..."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (list, tuple)):
        return "an array"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def show(value: Any) -> str:
    """``value`` as JSON, at most 40 characters."""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e16:
        return repr(value)
    if isinstance(value, int) and value.bit_length() > 128:
        return f"an integer of {len(str(value)) if value.bit_length() < 14000 else 'many'} digits"
    if isinstance(value, str) and len(value) > 40:
        value = value[:40]  # (cut before encoding: the value may be megabytes long)
    try:
        text = json.dumps(value)
    except Exception:  # not JSON, or nested too deeply to encode
        text = f"<{type(value).__name__}>"
    return text if len(text) <= 40 else text[:37] + "..."


def num_str(x: float) -> str:
    return f"{x:g}"


class At:
    """A JSON value together with its path; the checks raise :class:`InputError` there.
    A place made by :meth:`at` keeps its parent and key and writes its path out only when
    asked (an error, mostly), so walking a valid document builds no path text."""

    __slots__ = ("file", "_path", "_up", "_key", "value")

    def __init__(self, file: str | None, path: str, value: Any):
        self.file, self._path, self._up, self._key, self.value = file, path, None, None, value

    @property
    def path(self) -> str:
        """``$.objects[1].mesh``: the parents' paths written out first, without recursion."""
        if self._path is None:
            chain, a = [], self
            while a._path is None:
                chain.append(a)
                a = a._up
            for a in reversed(chain):
                a._path = child(a._up._path, a._key)
        return self._path

    def fail(self, reason: str) -> NoReturn:
        raise InputError(self.file, self.path, reason)

    def wrong_kind(self, what: str) -> NoReturn:
        raise WrongKind(self.file, self.path,
                        f"must be {what}, got {kind(self.value)} ({show(self.value)})")

    def at(self, key: str | int, value: Any) -> "At":
        a = object.__new__(At)
        a.file, a._path, a._up, a._key, a.value = self.file, None, self, key, value
        return a

    # scalars
    def number(self, *, gt=None, ge=None, lt=None, le=None, max_abs=None) -> float:
        """A finite number within the bounds given; ``max_abs`` bounds its magnitude."""
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.wrong_kind("a number")
        try:
            f = float(v)
        except OverflowError:
            f = math.inf
        if not math.isfinite(f):
            self.fail(f"must be a finite number, got "
                      f"{show(v) if isinstance(v, float) else 'a huge integer'}")
        if ge is not None and le is not None and not ge <= f <= le:
            self.fail(f"must be in [{num_str(ge)}, {num_str(le)}], got {show(v)}")
        if gt is not None and not f > gt:
            self.fail(f"must be > {num_str(gt)}, got {show(v)}")
        if ge is not None and not f >= ge:
            self.fail(f"must be >= {num_str(ge)}, got {show(v)}")
        if lt is not None and not f < lt:
            self.fail(f"must be < {num_str(lt)}, got {show(v)}")
        if le is not None and not f <= le:
            self.fail(f"must be <= {num_str(le)}, got {show(v)}")
        if max_abs is not None and not abs(f) <= max_abs:
            self.fail(f"must be at most {num_str(max_abs)} in magnitude, got {show(v)}")
        return f

    def unit(self) -> float:
        """A number in [0, 1]."""
        return self.number(ge=0.0, le=1.0)

    def integer(self, lo: int | None = None, hi: int | None = None) -> int:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.wrong_kind("an integer")
        if isinstance(v, float):
            if not math.isfinite(v):
                self.fail(f"must be a finite integer, got {show(v)}")
            if not v.is_integer():
                self.fail(f"must be an integer, got {show(v)}")
        i = int(v)
        if lo is not None and i < lo:
            self.fail(f"must be >= {lo}, got {show(v)}")
        if hi is not None and i > hi:
            self.fail(f"must be <= {hi}, got {show(v)}")
        return i

    def boolean(self) -> bool:
        if not isinstance(self.value, bool):
            self.wrong_kind("true or false")
        return self.value

    def string(self, *, nonempty: bool = True) -> str:
        if not isinstance(self.value, str):
            self.wrong_kind("a string")
        if nonempty and not self.value.strip():
            self.fail("must be a non-empty string")
        return self.value

    def choice(self, options) -> Any:
        """One of ``options`` (strings, numbers or booleans, compared by type and value)."""
        v = self.value
        if isinstance(v, str) and all(isinstance(o, str) for o in options):
            if v not in options:
                self.fail(f"must be one of {', '.join(map(repr, options))}, got {quote(v)}")
            return v
        if not any(v == o and type(v) is type(o) for o in options):
            self.fail(f"must be one of {', '.join(json.dumps(o) for o in options)}, "
                      f"got {show(v)}")
        return v

    # containers
    def array(self, n: int | None = None) -> list["At"]:
        v = self.value
        if not isinstance(v, (list, tuple)):
            self.wrong_kind(f"an array of {n} numbers" if n else "an array")
        if n is not None and len(v) != n:
            self.fail(f"must have {n} elements, got {len(v)}")
        return [self.at(i, x) for i, x in enumerate(v)]

    def vector(self, n: int, check: Callable[["At"], Any] | None = None) -> tuple:
        check = check or (lambda a: a.number())
        return tuple(check(a) for a in self.array(n))

    def color(self) -> tuple[float, float, float]:
        return self.vector(3, At.unit)

    def fields(self, allowed, what: str = "") -> "Fields":
        return Fields(self, allowed, what)


class Fields:
    """An object's fields: rejects unknown keys up front (with a "did you mean"), then hands
    out checked values."""

    def __init__(self, at: At, allowed, what: str):
        if not isinstance(at.value, dict):
            at.wrong_kind("an object")
        self.at = at
        allowed = list(allowed)
        for key in at.value:
            if key not in allowed:
                hint = difflib.get_close_matches(key[:100], allowed, n=1)
                extra = (f" (did you mean {hint[0]!r}?)" if hint else
                         f" (expected {', '.join(allowed)})" if allowed else "")
                at.at(key, None).fail(f"unknown field{(' of ' + what) if what else ''}{extra}")

    def has(self, key: str) -> bool:
        return key in self.at.value

    def req(self, key: str) -> At:
        if key not in self.at.value:
            self.at.at(key, None).fail("required field is missing")
        return self.at.at(key, self.at.value[key])

    def get(self, key: str, check: Callable[[At], Any], default: Any) -> Any:
        """The checked value of ``key``, or a copy of ``default`` when it is missing (the
        default itself when it cannot change: a number, string, None or a tuple of them)."""
        value = self.at.value
        if key not in value:
            return default if _frozen(default) else copy.deepcopy(default)
        return check(self.at.at(key, value[key]))


_ATOMS = frozenset({type(None), bool, int, float, str})


def _frozen(v: Any) -> bool:
    """Is ``v`` a value no one can change (what ``copy.deepcopy`` gives back as it is)?"""
    return type(v) in _ATOMS or (type(v) is tuple and all(type(x) in _ATOMS for x in v))


# --- reading JSON text ------------------------------------------------------------------------

class _Obj(dict):
    """A JSON object that remembers keys given more than once."""

    dup_keys: list[str]


def _pairs(pairs):
    d = dict(pairs)
    if len(d) == len(pairs):
        return d  # a plain dict: the common case, the lightest
    o = _Obj()
    o.dup_keys = []
    for k, v in pairs:
        if k in o:
            o.dup_keys.append(k)
        o[k] = v
    return o


class _HugeInt:
    """An integer literal too long to convert (Python refuses more than 4300 digits)."""

    __slots__ = ("digits",)

    def __init__(self, digits: int):
        self.digits = digits


def _int(text: str):
    return int(text) if len(text) <= 4000 else _HugeInt(len(text.lstrip("-")))


def scan(at: At, limits=DEFAULT_LIMITS) -> None:
    """Reject NaN / infinity, integer literals too long to convert, duplicate keys and nesting
    deeper than ``limits.json_depth`` anywhere in the document, with their path; the first in
    document order. Iterative: any depth is walked without recursion. A document of plain
    values (:func:`_plain`, a walk that keeps no paths) passes at once."""
    if _plain(at.value, limits.json_depth):
        return
    stack = [(at, 1)]
    while stack:
        a, depth = stack.pop()
        v = a.value
        if isinstance(v, float) and not math.isfinite(v):
            a.fail(f"must be a finite number, got {show(v)}")
        if isinstance(v, _HugeInt):
            a.fail(f"an integer literal of {v.digits} digits is out of range")
        if isinstance(v, (dict, list)):
            if depth > limits.json_depth:
                a.fail(limits.over("json_depth", f"nested {depth} levels deep"))
            if isinstance(v, dict):
                for k in getattr(v, "dup_keys", ()):
                    a.at(k, None).fail("field given more than once")
                children = [(a.at(k, x), depth + 1) for k, x in v.items()]
            else:
                children = [(a.at(i, x), depth + 1) for i, x in enumerate(v)]
            stack.extend(reversed(children))


def _plain(doc: Any, max_depth: int) -> bool:
    """True when nothing in ``doc`` is what :func:`scan` refuses: plain dicts and lists at
    most ``max_depth`` deep, strings, finite floats, ints, booleans, None. False says only
    "look closer" (anything else, a tuple say, is left to :func:`scan`'s own walk)."""
    if type(doc) is not dict and type(doc) is not list:
        return False
    finite, atoms = math.isfinite, _ATOMS
    stack = [(doc, 1)]
    while stack:
        v, depth = stack.pop()
        if depth > max_depth:
            return False
        for x in (v.values() if type(v) is dict else v):
            t = type(x)
            if t is float:
                if not finite(x):
                    return False
            elif t is dict or t is list:
                stack.append((x, depth + 1))
            elif t not in atoms:
                return False
    return True


def plain(v: Any) -> Any:
    """A deep copy of decoded JSON with plain dicts (no duplicate-key bookkeeping)."""
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [plain(x) for x in v]
    return v


#: a JSON string literal (what the counting of :func:`json_items` leaves out)
_STRING = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"')
_STRING_BYTES = re.compile(rb'"[^"]*"')
#: every byte but the quote and the punctuation :func:`json_items` counts
_NOT_COUNTED = bytes(sorted(set(range(256)) - set(b'",:[{')))


def json_items(text: str) -> int:
    """The values and keys of JSON ``text``, an empty ``{}`` or ``[]`` counting one, found
    without decoding it: one for the document, plus its commas, colons and opening brackets
    outside strings (an object of k pairs has k colons and k - 1 commas after its bracket, an
    array of m values m - 1 commas). Exact for valid JSON; time and memory linear in the text,
    in C. Without escapes (no backslash), the text is cut to its quotes and that punctuation
    first, where a string with none of it is ``""`` (a closing quote is never followed by an
    opening one there: a ``,`` ``:`` ``[`` or ``{`` comes between), dropped by a replace."""
    if "\\" in text:
        bare = _STRING.sub("", text)
        return 1 + sum(bare.count(c) for c in ",:[{")
    bare = text.encode("utf-8", "surrogatepass").translate(None, _NOT_COUNTED)
    bare = bare.replace(b'""', b"")
    if b'"' in bare:
        bare = _STRING_BYTES.sub(b"", bare)
    return 1 + sum(bare.count(c) for c in (b",", b":", b"[", b"{"))


def read_json(text: str, file: str | None, limits=DEFAULT_LIMITS) -> Any:
    """Decode ``text`` within the ``json_items`` budget of ``limits`` (refused, from its
    punctuation, before anything is decoded); invalid JSON is an :class:`InputError`
    (``FILE: line L column C: not valid JSON (...)``). Objects remember keys given twice and
    integer literals too long to convert are kept as markers: :func:`scan` the result before
    using it."""
    rough = 1 + sum(text.count(c) for c in ",:[{")  # strings too: at least json_items
    n = json_items(text) if rough > limits.json_items else rough
    if n > limits.json_items:
        raise InputError(file, None, limits.over("json_items", f"{n} JSON values and keys"))
    try:
        return json.loads(text, object_pairs_hook=_pairs, parse_int=_int)
    except json.JSONDecodeError as e:
        raise InputError(file, None, f"line {e.lineno} column {e.colno}: not valid JSON "
                                     f"({e.msg})") from None
    except RecursionError:
        raise InputError(file, None, "not valid JSON (nested too deeply to decode)") from None
