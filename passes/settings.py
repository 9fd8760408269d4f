"""Declared pass settings: each pass (built-in or plugin) declares its settings once, as a
:class:`PassSettings` subclass, and everything else is derived from that declaration: the
project loader and its ``FILE: $.passes.NAME.KEY: reason`` errors, defaults, the editor's
inspector rows and tooltips, the docs table and the JSON Schema of the project file.

::

    class ShadowSettings(PassSettings):
        stencil_clip: bool = Field(True, help="keep shadows on the receiver")
        alpha: float = Field(0.5, ge=0.0, le=1.0, help="shadow opacity a_s")

Field types: ``bool``, ``int``, ``float``, ``str``, ``Literal[...]`` (a choice), :data:`RGB`
(three floats in [0, 1]), ``tuple[float, float, float]`` (fixed length), ``list[str]``, and a
nested :class:`Settings` subclass (a group, e.g. ``stitching_offset``). Bounds are ``ge`` /
``le`` (inclusive), ``unit`` and ``help`` are words for people. A settings object is a ``dict``
of JSON-ready values (fixed-length vectors as tuples) with attribute access
(``settings.alpha``); equality is by value.

Plugins may still declare ``settings_schema = {key: (type, default)}`` (types optionally
``Annotated[T, Range(lo, hi)]``): :func:`settings_class` turns it into the same class.
"""
from __future__ import annotations

import copy
import json
import typing
from dataclasses import dataclass
from typing import Annotated, Any, ClassVar, Literal

from .validate import At, InputError, child, show

__all__ = ["Field", "Range", "RGB", "Settings", "PassSettings", "SettingsError",
           "settings_class", "describe_setting", "docs_table", "json_ready"]


@dataclass(frozen=True)
class Range:
    """``Annotated[int | float, Range(lo, hi)]``: inclusive bounds (None: unbounded)."""

    lo: float | None = None
    hi: float | None = None


#: A linear RGB colour: three floats in [0, 1] (the editor draws a colour picker).
RGB = Annotated[tuple[float, float, float], Range(0.0, 1.0), "rgb"]


class SettingsError(InputError):
    """A pass setting is wrong; ``json_path`` like ``$.passes.outline.width_px``, ``str(e)``
    ``JSON_PATH: REASON`` (the CLI puts the file name in front)."""

    def __init__(self, json_path: str, reason: str):
        super().__init__(None, json_path, reason)


_MISSING = object()


class Field:
    """A setting's declaration: its default (or ``default_factory``), inclusive bounds
    ``ge``/``le``, its ``unit`` and ``help`` text."""

    def __init__(self, default: Any = _MISSING, *, default_factory=None, ge=None, le=None,
                 unit: str = "", help: str = ""):
        if (default is _MISSING) == (default_factory is None):
            raise TypeError("give a Field exactly one of default and default_factory")
        self.default, self.default_factory = default, default_factory
        self.ge, self.le, self.unit, self.help = ge, le, unit, help


@dataclass(frozen=True)
class _Spec:
    """One declared setting, resolved: ``kind`` is bool, int, float, str, choice, rgb,
    vector, list or group."""

    key: str
    kind: str
    field: Field
    choices: tuple = ()
    length: int = 0
    item: str = ""
    group: type | None = None

    def default(self) -> Any:
        f = self.field
        return f.default_factory() if f.default_factory is not None else copy.deepcopy(f.default)

    def check(self, at: At) -> Any:
        """The value at ``at`` as this setting wants it, or InputError there."""
        k = self.kind
        if k == "group":
            return self.group.parse(at)
        if k == "bool":
            return at.boolean()
        if k == "choice":
            return at.choice(self.choices)
        if k == "str":
            return at.string(nonempty=False)
        if k == "list":
            return [a.string(nonempty=False) for a in at.array()]
        if k in ("rgb", "vector"):
            out = []
            for a in at.array(self.length):
                out.append(self._bounded(a, a.integer() if self.item == "int" else a.number()))
            return tuple(out)
        return self._bounded(at, at.integer() if k == "int" else at.number())

    def _bounded(self, at: At, v):
        lo, hi = self.field.ge, self.field.le
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            at.fail(f"must be in [{'-inf' if lo is None else f'{lo:g}'}, "
                    f"{'inf' if hi is None else f'{hi:g}'}], got {show(at.value)}")
        return v

    def describe(self) -> dict:
        """What an inspector needs: ``kind`` (+ ``choices``, ``length``, ``item``), ``min`` /
        ``max`` when bounded, ``unit`` and ``help`` when given."""
        d: dict[str, Any] = {"kind": self.kind}
        if self.kind == "choice":
            d["choices"] = list(self.choices)
        if self.kind == "vector":
            d["length"], d["item"] = self.length, self.item
        if self.kind == "list":
            d["item"] = "str"
        if self.field.ge is not None:
            d["min"] = self.field.ge
        if self.field.le is not None:
            d["max"] = self.field.le
        for attr in ("unit", "help"):
            if getattr(self.field, attr):
                d[attr] = getattr(self.field, attr)
        return d

    def schema(self) -> dict:
        """The JSON Schema of this setting's value."""
        k, f = self.kind, self.field
        bounds = {**({"minimum": f.ge} if f.ge is not None else {}),
                  **({"maximum": f.le} if f.le is not None else {})}
        if k == "group":
            s = self.group.json_schema()
        elif k == "bool":
            s = {"type": "boolean"}
        elif k == "choice":
            s = {"enum": list(self.choices)}
        elif k == "str":
            s = {"type": "string"}
        elif k == "list":
            s = {"type": "array", "items": {"type": "string"}}
        elif k in ("rgb", "vector"):
            s = {"type": "array", "minItems": self.length, "maxItems": self.length,
                 "items": {"type": "integer" if self.item == "int" else "number", **bounds}}
        else:
            s = {"type": "integer" if k == "int" else "number", **bounds}
        if f.help:
            s["description"] = f.help + (f" ({f.unit})" if f.unit else "")
        if k != "group":
            s["default"] = json_ready(self.default())
        return s


def json_ready(v: Any) -> Any:
    """``v`` with tuples as lists and settings as plain dicts (what ``json`` writes)."""
    if isinstance(v, dict):
        return {k: json_ready(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [json_ready(x) for x in v]
    return v


def _resolve(key: str, tp, field: Field) -> _Spec:
    """A :class:`_Spec` from a type annotation (``Annotated`` ranges fill ``field``'s bounds)."""
    if typing.get_origin(tp) is Annotated:
        inner, *meta = typing.get_args(tp)
        rng = next((m for m in meta if isinstance(m, Range)), None)
        if rng is not None:
            field.ge = rng.lo if field.ge is None else field.ge
            field.le = rng.hi if field.le is None else field.le
        if "rgb" in meta:
            return _Spec(key, "rgb", field, length=3, item="float")
        tp = inner
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if isinstance(tp, type) and issubclass(tp, Settings):
        return _Spec(key, "group", field, group=tp)
    if origin is Literal:
        return _Spec(key, "choice", field, choices=args)
    if origin is tuple and args and not (len(args) == 2 and args[1] is Ellipsis):
        item = {float: "float", int: "int"}.get(args[0])
        if item is None or len(set(args)) != 1:
            raise TypeError(f"a vector must hold floats or ints, not {tp!r}")
        return _Spec(key, "vector", field, length=len(args), item=item)
    if origin in (list, tuple) and args and args[0] is str:
        return _Spec(key, "list", field, item="str")
    simple = {bool: "bool", int: "int", float: "float", str: "str"}.get(tp)
    if simple is None:
        raise TypeError(f"unsupported type {tp!r}")
    return _Spec(key, simple, field)


class Settings(dict):
    """A group of declared settings (see the module docstring): a dict with attribute access.

    Constructing one (``ShadowSettings(alpha=0.3)``) fills the defaults in and checks nothing:
    input from files and users goes through :meth:`parse` and :meth:`checked`.
    """

    _specs: ClassVar[dict[str, _Spec]] = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        own = {k: v for k, v in vars(cls).items() if isinstance(v, Field)}
        hints = typing.get_type_hints(cls, include_extras=True) if own else {}
        specs = {k: v for base in reversed(cls.__bases__) for k, v in
                 getattr(base, "_specs", {}).items()}
        for key, field in own.items():  # in declaration order; a bad one is the class's error
            if hasattr(dict, key):
                raise TypeError(f"setting name {key!r} is reserved (a dict method)")
            try:
                spec = specs[key] = _resolve(key, hints[key], copy.copy(field))
            except TypeError as e:
                raise TypeError(f"{cls.__name__}.{key}: {e}") from None
            try:
                spec.check(At(None, key, spec.default()))
            except InputError as e:
                raise ValueError(f"{cls.__name__}.{key}: default {e.reason}") from None
            delattr(cls, key)  # values live in the dict, never as class attributes
        cls._specs = specs

    def __init__(self, **values):
        super().__init__()
        for key, spec in self._specs.items():
            self[key] = values.pop(key) if key in values else spec.default()
        if values:
            raise TypeError(f"{type(self).__name__} has no settings {sorted(values)}")

    def __getattr__(self, key: str):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(f"{type(self).__name__} has no setting {key!r}") from None

    def __setattr__(self, key: str, value) -> None:
        if key not in self._specs:
            raise AttributeError(f"{type(self).__name__} has no setting {key!r}")
        self[key] = value

    def __eq__(self, other):
        """By value, as the file would hold it: a settings object equals the plain dict a
        project file gives for it (vectors as lists or tuples alike)."""
        if not isinstance(other, dict):
            return NotImplemented
        return json_ready(dict(self)) == json_ready(dict(other))

    def __ne__(self, other):
        eq = self.__eq__(other)
        return eq if eq is NotImplemented else not eq

    __hash__ = None

    def __deepcopy__(self, memo):
        out = type(self).__new__(type(self))
        dict.update(out, {k: copy.deepcopy(v, memo) for k, v in self.items()})
        return out

    def __reduce__(self):
        return (_rebuild, (type(self), dict(self)))

    # -- derived from the declaration

    @classmethod
    def keys_declared(cls) -> list[str]:
        return list(cls._specs)

    @classmethod
    def parse(cls, at: At):
        """The settings of the JSON object at ``at`` (missing keys get their defaults);
        InputError at the offending key (unknown keys get a "did you mean")."""
        f = at.fields(cls._specs, at.path[2:] if at.path.startswith("$.") else at.path)
        out = cls()
        for key, spec in cls._specs.items():
            if f.has(key):
                out[key] = spec.check(at.at(key, at.value[key]))
        return out

    @classmethod
    def checked(cls, key: str, value: Any, *, path: str = "$"):
        """``value`` for setting ``key`` as a file would give it (lists for vectors), checked:
        the stored value, or InputError at ``path.key``."""
        if key not in cls._specs:
            raise InputError(None, child(path, key),
                             f"no such setting (known: {', '.join(cls._specs)})")
        return cls._specs[key].check(At(None, child(path, key), value))

    def to_json(self) -> dict:
        """The file's form: every setting, in declaration order, JSON-ready."""
        return {k: (v.to_json() if isinstance(v, Settings) else json_ready(v))
                for k, v in self.items()}

    @classmethod
    def describe(cls) -> list[dict]:
        """One row per setting for an inspector: ``{"key", "default", **describe}``; a group
        adds its rows under ``"fields"``."""
        rows = []
        for key, spec in cls._specs.items():
            row = {"key": key, "default": json_ready(spec.default()), **spec.describe()}
            if spec.kind == "group":
                row["fields"] = spec.group.describe()
            rows.append(row)
        return rows

    @classmethod
    def json_schema(cls) -> dict:
        return {"type": "object", "additionalProperties": False,
                **({"description": _first_line(cls.__doc__)} if cls.__doc__ else {}),
                "properties": {k: s.schema() for k, s in cls._specs.items()}}


def _rebuild(cls, values):
    out = cls.__new__(cls)
    dict.update(out, values)
    return out


def _first_line(doc: str) -> str:
    return " ".join(doc.strip().split("\n\n")[0].split())


class PassSettings(Settings):
    """The settings every pass has: ``enabled``."""

    enabled: bool = Field(True, help="run this pass")


def describe_setting(tp) -> dict:
    """The inspector description of a bare type annotation (``kind``, ``min``/``max``...)."""
    return _resolve("value", tp, Field(None)).describe()


def settings_class(pass_cls) -> type[PassSettings]:
    """The :class:`PassSettings` subclass of a pass: its ``Settings`` attribute, or one made
    from a plugin's ``settings_schema`` dict ``{key: (type, default)}`` (cached on the class).
    TypeError/ValueError for a schema that is not well formed."""
    own = pass_cls.__dict__.get("_settings_class")
    if own is not None:
        return own
    declared = getattr(pass_cls, "Settings", PassSettings)
    schema = getattr(pass_cls, "settings_schema", {}) or {}
    if not schema:
        cls = declared
    else:
        if declared is not PassSettings:
            raise TypeError("declare settings either as a Settings class or as "
                            "settings_schema, not both")
        cls = _from_schema(pass_cls.__name__, schema)
    type.__setattr__(pass_cls, "_settings_class", cls)
    return cls


def _from_schema(name: str, schema) -> type[PassSettings]:
    if not isinstance(schema, dict):
        raise TypeError(f"settings_schema must be a dict, not {type(schema).__name__}")
    ns: dict[str, Any] = {"__annotations__": {}, "__module__": __name__}
    for key, spec in schema.items():
        if not isinstance(key, str) or not key or key == "enabled":
            raise ValueError(f"settings_schema key {key!r} is not allowed "
                             f"(non-empty strings other than 'enabled')")
        if not (isinstance(spec, tuple) and len(spec) == 2):
            raise TypeError(f"settings_schema[{key!r}] must be (type, default), got {spec!r}")
        tp, default = spec
        ns["__annotations__"][key] = tp
        ns[key] = Field(default)
    try:
        return type(f"{name}Settings", (PassSettings,), ns)
    except (TypeError, ValueError) as e:  # "Cls.key: why" -> "settings_schema['key']: why"
        where, _, reason = str(e).partition(": ")
        raise type(e)(f"settings_schema[{where.split('.', 1)[1]!r}]: {reason}") from None


def docs_table(cls: type[Settings], prefix: str = "") -> list[str]:
    """Markdown rows ``| key | type | default | meaning |`` of ``cls`` (groups flattened as
    ``group.key``)."""
    rows = []
    for row in cls.describe():
        key = prefix + row["key"]
        if row["kind"] == "group":
            rows += docs_table(cls._specs[row["key"]].group, key + ".")
            continue
        kind = row["kind"]
        if kind == "choice":
            kind = " \\| ".join(json.dumps(c) for c in row["choices"])
        elif "min" in row or "max" in row:
            kind += f" in [{row.get('min', '-inf')}, {row.get('max', 'inf')}]"
        unit = f" ({row['unit']})" if row.get("unit") else ""
        rows.append(f"| `{key}` | {kind} | `{json.dumps(row['default'])}` | "
                    f"{row.get('help', '')}{unit} |")
    return rows
