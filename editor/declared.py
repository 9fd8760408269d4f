"""The scene's fields declared once: each field of the model's dataclasses
(:mod:`editor.scene`) is a :class:`Decl` in its ``dataclasses.field`` metadata, and the rest is
derived from it, the way pass settings derive from :mod:`passes.settings`:

- the loader's checks with their JSON paths (:meth:`Model.parse`, :meth:`Model.checked`) and
  the editor's edits (the same check, so a bad value reads the same everywhere);
- the defaults (the dataclass's own) and the file's form (:meth:`Model.to_json`);
- the JSON Schema (:meth:`Model.json_schema`) and the docs' field table (:func:`docs_rows`);
- the inspector's rows and tooltips (:meth:`Model.rows`, drawn by ``editor/ui/fields.py``).

::

    @dataclass
    class MaterialSpec(Model):
        color: Vec3 = rgb((0.8, 0.8, 0.8), help="the surface's base colour")
        alpha: float = number(1.0, ge=0, le=1, help="opacity")

A new material field is that one line plus its meaning in the GL chain and the reference.
Rules that span fields (a camera's target distinct from its eye, a torus's radii) are the
model class's :meth:`Model.rules`; they run after its fields are checked.
"""
from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from typing import Any, ClassVar

from planefx.passes.validate import At, Fields

__all__ = ["Decl", "Model", "number", "integer", "vector", "rgb", "boolean", "text", "choice",
           "group", "docs_rows"]

#: inspector rows of numbers bounded by ``gt`` stop dragging this far above the bound
_DRAG_FLOOR = 0.001


@dataclass(frozen=True)
class Decl:
    """One declared field. ``kind``: bool, int, float, str, choice (one of ``choices``),
    vector, rgb or group; ``length``
    of a vector (``item`` "int" or "float"); inclusive ``ge``/``le``, exclusive ``gt``/``lt``,
    ``max_abs`` a bound on the magnitude (each applies to a vector's items); ``key`` the file's
    name when it is not the attribute's; ``required`` in a file; ``unit``/``help`` words for
    people; ``ui`` the inspector's hints (``label``, ``speed``, ``format``, ``widget``,
    ``min``/``max`` overriding the bounds, ``range`` overriding how they are said; None: no
    inspector row); ``group`` the nested model class."""

    kind: str
    length: int = 0
    item: str = "float"
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    max_abs: float | None = None
    nonempty: bool = True
    key: str | None = None
    required: bool = False
    unit: str = ""
    help: str = ""
    ui: dict | None = None
    group: Any = None
    choices: tuple = ()

    def _scalar(self, at: At) -> Any:
        if self.item == "int":
            return at.integer(self.ge, self.le)
        return at.number(gt=self.gt, ge=self.ge, lt=self.lt, le=self.le, max_abs=self.max_abs)

    def check(self, at: At) -> Any:
        """The value at ``at`` as this field wants it, or InputError there."""
        if self.kind == "group":
            return self.group.parse(at)
        if self.kind == "bool":
            return at.boolean()
        if self.kind == "str":
            return at.string(nonempty=self.nonempty)
        if self.kind == "choice":
            return at.choice(self.choices)
        if self.kind in ("vector", "rgb"):
            return self.plain_vector(at.value) or at.vector(self.length, self._scalar)
        return self._scalar(at)

    def plain_vector(self, v: Any) -> tuple | None:
        """``v`` as :meth:`check` gives it when it is a list of plain numbers each within the
        bounds (no place made per item), else None (and :meth:`check` says what is wrong)."""
        if type(v) is not list or len(v) != self.length:
            return None
        out = []
        for x in v:
            if type(x) is not float and type(x) is not int:
                return None
            try:
                f = float(x)
            except OverflowError:
                return None
            if not math.isfinite(f):
                return None
            if self.item == "int":  # At.integer: whole, within ge and le
                if not f.is_integer():
                    return None
                x = int(x)
                if not ((self.ge is None or x >= self.ge) and (self.le is None or x <= self.le)):
                    return None
                out.append(x)
            elif self._within(f):
                out.append(f)
            else:
                return None
        return tuple(out)

    def _within(self, f: float) -> bool:
        """Within every bound At.number checks."""
        return ((self.gt is None or f > self.gt) and (self.ge is None or f >= self.ge)
                and (self.lt is None or f < self.lt) and (self.le is None or f <= self.le)
                and (self.max_abs is None or abs(f) <= self.max_abs))

    def bounds_text(self) -> str:
        """The bounds in words: ``in [0, 1]``, ``> 0``, ``>= 0`` (``each`` for vectors)."""
        lo = (f"> {self.gt:g}" if self.gt is not None else
              f">= {self.ge:g}" if self.ge is not None else "")
        hi = (f"< {self.lt:g}" if self.lt is not None else
              f"<= {self.le:g}" if self.le is not None else "")
        if self.ge is not None and self.le is not None:
            text = f"in [{self.ge:g}, {self.le:g}]"
        else:
            text = " and ".join(t for t in (lo, hi) if t)
        return f"each {text}" if text and self.kind == "vector" else text

    def row(self, key: str, attr: str) -> dict:
        """The inspector's row (:mod:`editor.ui.fields`): ``key``, ``attr``, ``label``,
        ``kind``, ``length``, ``min``/``max`` (a ``gt`` bound: a drag floor just above it),
        ``range`` (for exclusive bounds), ``unit``, ``help``, then the ``ui`` hints."""
        row: dict[str, Any] = {"key": key, "attr": attr, "label": attr.replace("_", " "),
                               "kind": self.kind, "help": self.help}
        if self.kind == "vector":
            row["length"] = self.length
        if self.kind == "choice":
            row["choices"] = list(self.choices)
        if self.unit:
            row["unit"] = self.unit
        lo = self.ge if self.ge is not None else (
            self.gt + _DRAG_FLOOR if self.gt is not None else None)
        if lo is not None:
            row["min"] = lo
        if self.le is not None:
            row["max"] = self.le
        if self.gt is not None or self.lt is not None:
            row["range"] = self.bounds_text()
        row.update(self.ui or {})
        return row

    def docs_row(self, path: str, default: Any) -> str:
        """The docs table's row ``| path | type | default | meaning |``."""
        kind = {"vector": f"{self.length} {'integers' if self.item == 'int' else 'numbers'}",
                "rgb": "colour", "bool": "bool", "str": "string", "int": "integer",
                "float": "number",
                "choice": "one of " + ", ".join(f"`{c}`" for c in self.choices)}[self.kind]
        bounds = self.bounds_text()
        if bounds:
            kind += f", {bounds}"
        shown = ("required" if self.required else "see meaning" if default is None
                 else f"`{json.dumps(_jsonable(default))}`")
        unit = f" ({self.unit})" if self.unit else ""
        return f"| {path} | {kind} | {shown} | {self.help}{unit} |"

    def schema(self, default: Any) -> dict:
        """The JSON Schema of this field's value."""
        if self.kind == "group":
            return self.group.json_schema()
        b = {**({"exclusiveMinimum": self.gt} if self.gt is not None else {}),
             **({"minimum": self.ge} if self.ge is not None else {}),
             **({"exclusiveMaximum": self.lt} if self.lt is not None else {}),
             **({"maximum": self.le} if self.le is not None else {})}
        num = {"type": "integer" if self.item == "int" else "number", **b}
        if self.kind in ("vector", "rgb"):
            s = {"type": "array", "minItems": self.length, "maxItems": self.length, "items": num}
        else:
            s = {"bool": {"type": "boolean"},
                 "str": {"type": "string", **({"minLength": 1} if self.nonempty else {})},
                 "choice": {"enum": list(self.choices)},
                 }.get(self.kind, num)
        if self.help:
            s["description"] = self.help + (f" ({self.unit})" if self.unit else "")
        if default is not None and not self.required:
            s["default"] = _jsonable(default)
        return s


def _jsonable(v: Any) -> Any:
    if isinstance(v, Model):
        return v.to_json()
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    return v.tolist() if hasattr(v, "tolist") else v  # numpy arrays and scalars


def _field(decl: Decl, default: Any) -> Any:
    if isinstance(default, type):  # a group: a fresh default per instance
        return dataclasses.field(default_factory=default, metadata={"decl": decl})
    return dataclasses.field(default=default, metadata={"decl": decl})


def number(default, **kw) -> Any:
    """A finite number (``kw``: the :class:`Decl`'s bounds and words)."""
    return _field(Decl("float", **kw), default)


def integer(default, **kw) -> Any:
    return _field(Decl("int", item="int", **kw), default)


def vector(default, n: int, **kw) -> Any:
    """``n`` numbers (``item="int"`` for integers), each within the bounds."""
    return _field(Decl("vector", length=n, **kw), default)


def rgb(default, **kw) -> Any:
    """A linear RGB colour: three numbers in [0, 1]."""
    return _field(Decl("rgb", length=3, ge=0.0, le=1.0, unit="linear RGB", **kw), default)


def choice(default, choices, **kw) -> Any:
    """One of the strings ``choices`` (the default first, by convention)."""
    return _field(Decl("choice", choices=tuple(choices), **kw), default)


def boolean(default, **kw) -> Any:
    return _field(Decl("bool", **kw), default)


def text(default, **kw) -> Any:
    return _field(Decl("str", **kw), default)


def group(cls, **kw) -> Any:
    """A nested model (``transform``, ``material``), its own defaults by default."""
    return _field(Decl("group", group=cls, **kw), cls)


class Model:
    """A dataclass whose fields are declared (see the module docstring). ``WHAT`` names it in
    "unknown field of ..." messages."""

    WHAT: ClassVar[str] = ""

    @classmethod
    def declared(cls) -> dict[str, Decl]:
        """{attribute: declaration}, in declaration order."""
        own = cls.__dict__.get("_declared")
        if own is None:
            own = {f.name: f.metadata["decl"] for f in dataclasses.fields(cls)
                   if "decl" in f.metadata}
            type.__setattr__(cls, "_declared", own)
        return own

    @classmethod
    def file_key(cls, attr: str) -> str:
        return cls.declared()[attr].key or attr

    @classmethod
    def defaults(cls) -> dict[str, Any]:
        """{attribute: default} of the declared fields."""
        out = {}
        for f in dataclasses.fields(cls):
            if "decl" in f.metadata:
                out[f.name] = (f.default_factory() if f.default is dataclasses.MISSING
                               else f.default)
        return out

    @classmethod
    def _parsing(cls) -> tuple[tuple, tuple[str, ...]]:
        """``(attr, file key, decl, default, default factory)`` per declared field, and the
        file keys: made once per class (the loader reads thousands of objects)."""
        own = cls.__dict__.get("_parsing_table")
        if own is None:
            table = tuple((f.name, f.metadata["decl"].key or f.name, f.metadata["decl"],
                           f.default, None if f.default is not dataclasses.MISSING
                           else f.default_factory)
                          for f in dataclasses.fields(cls) if "decl" in f.metadata)
            own = table, tuple(row[1] for row in table)
            type.__setattr__(cls, "_parsing_table", own)
        return own

    @classmethod
    def parse_fields(cls, f: Fields) -> dict[str, Any]:
        """The declared fields of the object ``f`` reads: checked, defaults filled in."""
        out, given = {}, f.at.value
        for attr, key, decl, default, factory in cls._parsing()[0]:
            if decl.required:
                out[attr] = decl.check(f.req(key))
            elif key in given or factory is None:
                out[attr] = f.get(key, decl.check, default)
            else:
                out[attr] = factory()  # a group's own defaults, fresh
        return out

    @classmethod
    def parse(cls, at: At, extra=()):
        """The model of the JSON object at ``at``: unknown keys refused, each declared field
        checked, then :meth:`rules`; InputError at the offending path."""
        keys = cls._parsing()[1]
        f = at.fields([*keys, *extra] if extra else keys, cls.WHAT)
        obj = cls(**cls.parse_fields(f))
        obj.rules(at)
        return obj

    def rules(self, at: At) -> None:
        """Checks across fields (after each field is checked); ``at`` the object's place."""

    @classmethod
    def checked(cls, attr: str, value: Any, path: str | None = None) -> Any:
        """``value`` for field ``attr`` as a file would give it, checked: the stored value, or
        InputError at ``path`` (default: the field's file key)."""
        decl = cls.declared()[attr]
        return decl.check(At(None, path or decl.key or attr, value))

    def to_json(self) -> dict:
        """The declared fields in the file's form (a None value is left out: the default)."""
        out = {}
        for attr, decl in self.declared().items():
            v = getattr(self, attr)
            if v is not None:
                out[decl.key or attr] = _jsonable(v)
        return out

    @classmethod
    def json_schema(cls, extra: dict | None = None, required=()) -> dict:
        decl = cls.declared()
        defaults = cls.defaults()
        props = {d.key or a: d.schema(defaults[a]) for a, d in decl.items()}
        props.update(extra or {})
        req = [*(d.key or a for a, d in decl.items() if d.required), *required]
        return {"type": "object", "additionalProperties": False, "properties": props,
                **({"required": req} if req else {})}

    @classmethod
    def rows(cls, prefix: str = "") -> list[dict]:
        """The inspector's rows of the fields with ``ui`` (:meth:`Decl.row`), keyed
        ``prefix`` + attribute."""
        return [d.row(prefix + a, a) for a, d in cls.declared().items() if d.ui is not None]


def docs_rows(cls: type[Model], prefix: str) -> list[str]:
    """Markdown rows ``| path | type | default | meaning |`` of ``cls``'s declared fields
    (groups flattened, ``prefix`` like ``objects[].``)."""
    out = []
    defaults = cls.defaults()
    for attr, d in cls.declared().items():
        path = prefix + (d.key or attr)
        if d.kind == "group":
            out += docs_rows(d.group, path + ".")
        else:
            out.append(d.docs_row(f"`{path}`", defaults[attr]))
    return out
