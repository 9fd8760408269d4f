"""Load, validate and save project files (SPEC "Project file").

Every bad input raises :class:`ProjectError` naming the file, the JSON path of the offending
field and what is wrong, e.g. ``scene.json: $.objects[1].mesh.radius: must be > 0, got -1``.
The loader fills every default in; :func:`project_to_json` writes every field explicitly in a
stable order, so load → save → load gives back an equal :class:`~editor.scene.Project`.
:func:`save_project` is atomic: a temporary file in the same directory, fsync, ``os.replace``.
"""
from __future__ import annotations

import copy
import difflib
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, NoReturn

import numpy as np

from planefx.passes.jsonpath import child as _child
from planefx.passes.lit import MAX_LIGHTS
from planefx.passes.math3d import DegenerateError

from . import meshes
from .scene import (FORMAT, PRIMITIVES, SORT_MODES, VERSION, CameraSpec,
                    LightSpec, MaterialSpec, MeshSpec, ObjectSpec, PassesSpec, Project,
                    ReflectionSpec, ShadowSpec, StitchingOffsetSpec, TransformSpec,
                    TransparentSpec, default_light_name)

__all__ = ["ProjectError", "load_project", "parse_project", "project_to_json", "save_project",
           "check_project", "format_project_json"]

_MAX_SIZE_PX = 16384


class ProjectError(ValueError):
    """Bad project input. ``str(e)`` is SPEC's one line: ``FILE: JSON_PATH: REASON``, or
    ``FILE: REASON`` when no JSON path applies (``json_path`` None: unreadable file, or invalid
    JSON, whose reason starts with ``line L column C: not valid JSON (...)``)."""

    def __init__(self, file: str, json_path: str | None, reason: str):
        self.file = str(file)
        self.json_path = json_path
        self.reason = reason
        super().__init__(str(self))

    def __str__(self) -> str:
        if self.json_path is None:
            return f"{self.file}: {self.reason}"
        return f"{self.file}: {self.json_path}: {self.reason}"


# --- a path-tracking validator --------------------------------------------------------------



def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def _show(value: Any) -> str:
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e16:
        return repr(value)
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _num_str(x: float) -> str:
    return f"{x:g}"


class _At:
    """A JSON value together with its path; the checks below raise with that path."""

    __slots__ = ("file", "path", "value")

    def __init__(self, file: str, path: str, value: Any):
        self.file, self.path, self.value = file, path, value

    def fail(self, reason: str) -> NoReturn:
        raise ProjectError(self.file, self.path, reason)

    def at(self, key: str | int, value: Any) -> "_At":
        return _At(self.file, _child(self.path, key), value)

    # scalars
    def number(self, *, gt=None, ge=None, lt=None, le=None) -> float:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(f"must be a number, got {_kind(v)} ({_show(v)})")
        try:
            f = float(v)
        except OverflowError:
            f = math.inf
        if not math.isfinite(f):
            self.fail(f"must be a finite number, got {_show(v) if isinstance(v, float) else 'a huge integer'}")
        if gt is not None and not f > gt:
            self.fail(f"must be > {_num_str(gt)}, got {_show(v)}")
        if ge is not None and not f >= ge:
            self.fail(f"must be >= {_num_str(ge)}, got {_show(v)}")
        if lt is not None and not f < lt:
            self.fail(f"must be < {_num_str(lt)}, got {_show(v)}")
        if le is not None and not f <= le:
            self.fail(f"must be <= {_num_str(le)}, got {_show(v)}")
        return f

    def unit(self) -> float:
        """A number in [0, 1]."""
        f = self.number()
        if not 0.0 <= f <= 1.0:
            self.fail(f"must be in [0, 1], got {_show(self.value)}")
        return f

    def integer(self, lo: int, hi: int) -> int:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(f"must be an integer, got {_kind(v)} ({_show(v)})")
        if isinstance(v, float):
            if not math.isfinite(v):
                self.fail(f"must be a finite integer, got {_show(v)}")
            if not v.is_integer():
                self.fail(f"must be an integer, got {_show(v)}")
        i = int(v)
        if i < lo:
            self.fail(f"must be >= {lo}, got {_show(v)}")
        if i > hi:
            self.fail(f"must be <= {hi}, got {_show(v)}")
        return i

    def boolean(self) -> bool:
        if not isinstance(self.value, bool):
            self.fail(f"must be true or false, got {_kind(self.value)} ({_show(self.value)})")
        return self.value

    def string(self, *, nonempty: bool = True) -> str:
        if not isinstance(self.value, str):
            self.fail(f"must be a string, got {_kind(self.value)} ({_show(self.value)})")
        if nonempty and not self.value.strip():
            self.fail("must be a non-empty string")
        return self.value

    def choice(self, options) -> str:
        s = self.string()
        if s not in options:
            self.fail(f"must be one of {', '.join(map(repr, options))}, got {s!r}")
        return s

    # containers
    def array(self, n: int | None = None) -> list["_At"]:
        v = self.value
        if not isinstance(v, list):
            what = f"an array of {n} numbers" if n else "an array"
            self.fail(f"must be {what}, got {_kind(v)} ({_show(v)})")
        if n is not None and len(v) != n:
            self.fail(f"must have {n} elements, got {len(v)}")
        return [self.at(i, x) for i, x in enumerate(v)]

    def vector(self, n: int, check: Callable[["_At"], float] | None = None) -> tuple:
        check = check or (lambda a: a.number())
        return tuple(check(a) for a in self.array(n))

    def color(self) -> tuple[float, float, float]:
        return self.vector(3, _At.unit)

    def fields(self, allowed, what: str = "") -> "_Fields":
        return _Fields(self, allowed, what)


class _Fields:
    """An object's fields: rejects unknown keys up front, then hands out checked values."""

    def __init__(self, at: _At, allowed, what: str):
        if not isinstance(at.value, dict):
            at.fail(f"must be an object, got {_kind(at.value)} ({_show(at.value)})")
        self.at = at
        allowed = list(allowed)
        for key in at.value:
            if key not in allowed:
                hint = difflib.get_close_matches(key, allowed, n=1)
                extra = (f" (did you mean {hint[0]!r}?)" if hint else
                         f" (expected {', '.join(allowed)})" if allowed else "")
                at.at(key, None).fail(f"unknown field{(' of ' + what) if what else ''}{extra}")

    def has(self, key: str) -> bool:
        return key in self.at.value

    def req(self, key: str) -> _At:
        if key not in self.at.value:
            self.at.at(key, None).fail("required field is missing")
        return self.at.at(key, self.at.value[key])

    def get(self, key: str, check: Callable[[_At], Any], default: Any) -> Any:
        if key not in self.at.value:
            return copy.deepcopy(default)
        return check(self.at.at(key, self.at.value[key]))


# --- JSON reading -----------------------------------------------------------------------------

class _Obj(dict):
    """A JSON object that remembers keys given more than once."""

    dup_keys: list[str]


def _pairs(pairs):
    d = _Obj()
    d.dup_keys = []
    for k, v in pairs:
        if k in d:
            d.dup_keys.append(k)
        d[k] = v
    return d


def _scan(at: _At) -> None:
    """Reject NaN / infinity and duplicate keys anywhere in the document, with their path."""
    v = at.value
    if isinstance(v, float) and not math.isfinite(v):
        at.fail(f"must be a finite number, got {_show(v)}")
    if isinstance(v, dict):
        for k in getattr(v, "dup_keys", ()):
            at.at(k, None).fail("field given more than once")
        for k, x in v.items():
            _scan(at.at(k, x))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            _scan(at.at(i, x))


def load_project(path) -> Project:
    """Read, parse and validate the project file at ``path`` (errors name ``str(path)``)."""
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except OSError as e:
        raise ProjectError(file, None, f"cannot read ({e.strerror or e})") from None
    except UnicodeDecodeError as e:
        raise ProjectError(file, None, f"cannot read (not UTF-8 text: byte {e.start})") from None
    try:
        data = json.loads(text, object_pairs_hook=_pairs)
    except json.JSONDecodeError as e:
        raise ProjectError(file, None, f"line {e.lineno} column {e.colno}: not valid JSON "
                                       f"({e.msg})") from None
    except RecursionError:
        raise ProjectError(file, None, "not valid JSON (nested too deeply)") from None
    project = parse_project(data, file, Path(path).parent)
    project.path = Path(path)
    return project


# --- parsing --------------------------------------------------------------------------------

def parse_project(data: dict, file: str, base_dir) -> Project:
    """Validate the decoded JSON ``data`` and build the model; defaults filled in.

    ``file`` names the file in errors; relative mesh files resolve against ``base_dir``.
    The returned project's ``path`` is ``base_dir / basename(file)``.
    """
    file = str(file)
    root = _At(file, "$", data)
    try:
        _scan(root)
    except RecursionError:
        raise ProjectError(file, "$", "nested too deeply") from None
    top = root.fields(("format", "version", "camera", "background", "ambient", "lights",
                       "objects", "passes"))
    fmt = top.req("format")
    if fmt.value != FORMAT:
        fmt.fail(f"must be {FORMAT!r}, got {_show(fmt.value)}")
    ver = top.req("version")
    if isinstance(ver.value, bool) or not isinstance(ver.value, (int, float)):
        ver.fail(f"must be the number {VERSION}, got {_kind(ver.value)} ({_show(ver.value)})")
    if ver.value != VERSION:
        ver.fail(f"unsupported version {_show(ver.value)} (this planefx reads version {VERSION})")

    lights = top.get("lights", _At.array, [])
    if len(lights) > MAX_LIGHTS:
        root.at("lights", lights).fail(f"at most {MAX_LIGHTS} lights are supported, got {len(lights)}")
    project = Project(
        camera=_camera(top.req("camera")),
        background=top.get("background", _At.color, (0.0, 0.0, 0.0)),
        ambient=top.get("ambient", _At.unit, 0.2),
        lights=[_light(a, i) for i, a in enumerate(lights)],
        objects=[],
        passes=top.get("passes", _passes, PassesSpec()),
        path=Path(base_dir) / Path(file).name,
    )
    seen: dict[str, str] = {}
    for a in top.req("objects").array():
        obj = _object(a, base_dir)
        if obj.name in seen:
            a.at("name", None).fail(f"duplicate name {obj.name!r} (also {seen[obj.name]})")
        seen[obj.name] = a.path
        project.objects.append(obj)
    return project


def _camera(a: _At) -> CameraSpec:
    f = a.fields(("eye", "target", "up", "fov_y", "near", "far", "size"), "camera")
    eye = f.req("eye").vector(3)
    target_at = f.req("target")
    target = target_at.vector(3)
    up = f.get("up", lambda x: x.vector(3), (0.0, 1.0, 0.0))
    view = np.subtract(target, eye)
    if not np.linalg.norm(view) > 0:
        target_at.fail("must differ from camera.eye (zero-length view direction)")
    up_at = a.at("up", up)
    if not np.linalg.norm(up) > 0:
        up_at.fail("must not be zero (zero-length direction)")
    cross = np.cross(view / np.linalg.norm(view), np.divide(up, np.linalg.norm(up)))
    if not np.linalg.norm(cross) > 1e-9:
        up_at.fail("must not be parallel to the view direction (camera.target - camera.eye)")
    fov = f.get("fov_y", lambda x: x.number(gt=0, lt=180), 45.0)
    near = f.get("near", lambda x: x.number(gt=0), 0.1)
    far = f.get("far", _At.number, 100.0)
    if not far > near:
        a.at("far", far).fail(f"must be > camera.near ({_num_str(near)}), got {_show(far)}")
    size = f.get("size", lambda x: x.vector(2, lambda e: e.integer(1, _MAX_SIZE_PX)),
                 (1280, 720))
    return CameraSpec(eye=eye, target=target, up=up, fov_y_deg=fov, near=near, far=far,
                      size=size)


def _light(a: _At, index: int) -> LightSpec:
    f = a.fields(("name", "position", "color", "intensity"), "a light")
    pos_at = f.req("position")
    pos = pos_at.vector(4)
    if pos[3] not in (0.0, 1.0):
        pos_at.at(3, pos[3]).fail(f"w must be 0 (directional) or 1 (point), got {_show(pos[3])}")
    if pos[3] == 0.0 and not any(pos[:3]):
        pos_at.fail("a directional light (w = 0) needs a non-zero direction xyz")
    return LightSpec(
        name=f.get("name", _At.string, default_light_name(index)),
        position=pos,
        color=f.get("color", _At.color, (1.0, 1.0, 1.0)),
        intensity=f.get("intensity", lambda x: x.number(ge=0), 1.0),
    )


def _object(a: _At, base_dir) -> ObjectSpec:
    f = a.fields(("name", "mesh", "transform", "material", "mirror", "shadow_receiver",
                  "casts_shadow"), "an object")
    name = f.req("name").string()
    mesh_at = f.req("mesh")
    mesh = _mesh(mesh_at)
    obj = ObjectSpec(
        name=name,
        mesh=mesh,
        transform=f.get("transform", _transform, TransformSpec()),
        material=f.get("material", _material, MaterialSpec()),
        mirror=f.get("mirror", _At.boolean, False),
        shadow_receiver=f.get("shadow_receiver", _At.boolean, False),
        casts_shadow=f.get("casts_shadow", _At.boolean, None),
    )
    if mesh.file is not None or obj.planar:
        try:
            built = meshes.build_mesh(mesh, base_dir)
        except meshes.MeshLoadError as e:
            mesh_at.at("file", None).fail(e.reason)
    if obj.planar:
        flag = "mirror" if obj.mirror else "shadow_receiver"
        try:
            dev, tol = meshes.plane_deviation(built)
        except DegenerateError:
            dev, tol = meshes.fit_deviation(built)
            if not dev <= tol:  # not flat at all (a closed mesh): say so
                a.at(flag, True).fail(
                    f"the mesh is not planar (a vertex lies {dev:.3g} from its best-fit "
                    f"plane; at most {tol:.3g}, 1e-6 of the bounding-box diagonal)")
            mesh_at.fail(f"has no plane normal (zero area-weighted normal), but a {flag} "
                         f"must be planar")
        if not dev <= tol:
            a.at(flag, True).fail(
                f"the mesh is not planar (a vertex lies {dev:.3g} from its plane; at most "
                f"{tol:.3g}, 1e-6 of the bounding-box diagonal)")
    return obj


def _mesh(a: _At) -> MeshSpec:
    d = a.value
    if not isinstance(d, dict):
        a.fail(f"must be an object, got {_kind(d)} ({_show(d)})")
    if "file" in d:
        f = a.fields(("file",), "a mesh file")
        return MeshSpec.from_file(f.req("file").string())
    if "primitive" not in d:
        a.fail('needs "primitive" (one of ' + ", ".join(PRIMITIVES) + ') or "file"')
    prim_at = a.at("primitive", d["primitive"])
    prim = prim_at.string()
    if prim not in PRIMITIVES:
        prim_at.fail(f"unknown primitive {prim!r} (expected one of {', '.join(PRIMITIVES)}, "
                     f'or a "file" instead)')
    table = PRIMITIVES[prim]
    f = a.fields(("primitive", *table), f"a {prim}")
    params: dict[str, Any] = {}
    for key, p in table.items():
        if p.kind == "length":
            check = lambda x: x.number(gt=0)
        elif p.kind in ("lengths2", "lengths3"):
            n = 2 if p.kind == "lengths2" else 3
            check = lambda x, n=n: x.vector(n, lambda e: e.number(gt=0))
        else:
            check = lambda x, p=p: x.integer(p.lo, p.hi)
        params[key] = f.get(key, check, p.default)
    if prim == "torus" and not params["minor_radius"] < params["major_radius"]:
        a.at("minor_radius", None).fail(
            f"must be < major_radius ({_num_str(params['major_radius'])}), got "
            f"{_show(params['minor_radius'])}")
    return MeshSpec(primitive=prim, params=params)


def _transform(a: _At) -> TransformSpec:
    f = a.fields(("translation", "rotation_deg", "scale"), "transform")
    return TransformSpec(
        translation=f.get("translation", lambda x: x.vector(3), (0.0, 0.0, 0.0)),
        rotation_deg=f.get("rotation_deg", lambda x: x.vector(3), (0.0, 0.0, 0.0)),
        scale=f.get("scale", lambda x: x.vector(3, lambda e: e.number(gt=0)), (1.0, 1.0, 1.0)),
    )


def _material(a: _At) -> MaterialSpec:
    f = a.fields(("color", "alpha"), "material")
    return MaterialSpec(color=f.get("color", _At.color, (0.8, 0.8, 0.8)),
                        alpha=f.get("alpha", _At.unit, 1.0))


def _passes(a: _At) -> PassesSpec:
    if not isinstance(a.value, dict):
        a.fail(f"must be an object, got {_kind(a.value)} ({_show(a.value)})")
    out = PassesSpec()
    for key, value in a.value.items():
        at = a.at(key, value)
        if key == "transparent":
            f = at.fields(("enabled", "sort", "peel_layers"), "passes.transparent")
            out.transparent = TransparentSpec(
                enabled=f.get("enabled", _At.boolean, True),
                sort=f.get("sort", lambda x: x.choice(SORT_MODES), "sorted"),
                peel_layers=f.get("peel_layers", lambda x: x.integer(1, 64),
                                  TransparentSpec.peel_layers))
        elif key == "reflection":
            f = at.fields(("enabled", "stencil_clip"), "passes.reflection")
            out.reflection = ReflectionSpec(enabled=f.get("enabled", _At.boolean, True),
                                            stencil_clip=f.get("stencil_clip", _At.boolean, True))
        elif key == "shadow":
            f = at.fields(("enabled", "stencil_clip", "color", "alpha", "stitching_offset"),
                          "passes.shadow")
            out.shadow = ShadowSpec(
                enabled=f.get("enabled", _At.boolean, True),
                stencil_clip=f.get("stencil_clip", _At.boolean, True),
                color=f.get("color", _At.color, (0.0, 0.0, 0.0)),
                alpha=f.get("alpha", _At.unit, 0.5),
                stitching_offset=f.get("stitching_offset", _stitching, StitchingOffsetSpec()))
        else:
            if not key.strip():
                at.fail("a plugin pass needs a non-empty name")
            if not isinstance(value, dict):
                at.fail(f"plugin pass settings must be an object, got {_kind(value)} "
                        f"({_show(value)})")
            enabled = True
            if "enabled" in value:
                enabled = at.at("enabled", value["enabled"]).boolean()
            settings = {"enabled": enabled}
            settings.update({k: _plain(v) for k, v in value.items() if k != "enabled"})
            out.plugins[key] = settings
    return out


def _plain(v: Any) -> Any:
    """Deep copy of decoded JSON with plain dicts (no duplicate-key bookkeeping)."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _stitching(a: _At) -> StitchingOffsetSpec:
    f = a.fields(("enabled", "factor", "units"), "passes.shadow.stitching_offset")
    d = StitchingOffsetSpec()
    return StitchingOffsetSpec(enabled=f.get("enabled", _At.boolean, d.enabled),
                               factor=f.get("factor", _At.number, d.factor),
                               units=f.get("units", _At.number, d.units))


# --- writing --------------------------------------------------------------------------------

def _l(v) -> list:
    return [x for x in v]


def project_to_json(project: Project) -> dict:
    """The project as a JSON-ready dict: every field explicit (defaults filled in), stable
    order. ``casts_shadow`` is written only when set (None = the default rule)."""
    c = project.camera
    p = project.passes
    s = p.shadow
    objects = []
    for o in project.objects:
        d = {
            "name": o.name,
            "mesh": o.mesh.to_dict(),
            "transform": {"translation": _l(o.transform.translation),
                          "rotation_deg": _l(o.transform.rotation_deg),
                          "scale": _l(o.transform.scale)},
            "material": {"color": _l(o.material.color), "alpha": o.material.alpha},
            "mirror": o.mirror,
            "shadow_receiver": o.shadow_receiver,
        }
        if o.casts_shadow is not None:
            d["casts_shadow"] = o.casts_shadow
        objects.append(d)
    passes = {
        "transparent": {"enabled": p.transparent.enabled, "sort": p.transparent.sort,
                        "peel_layers": p.transparent.peel_layers},
        "reflection": {"enabled": p.reflection.enabled,
                       "stencil_clip": p.reflection.stencil_clip},
        "shadow": {"enabled": s.enabled, "stencil_clip": s.stencil_clip, "color": _l(s.color),
                   "alpha": s.alpha,
                   "stitching_offset": {"enabled": s.stitching_offset.enabled,
                                        "factor": s.stitching_offset.factor,
                                        "units": s.stitching_offset.units}},
    }
    for name, settings in p.plugins.items():
        passes[name] = {"enabled": settings.get("enabled", True),
                        **{k: copy.deepcopy(v) for k, v in settings.items() if k != "enabled"}}
    return {
        "format": FORMAT,
        "version": VERSION,
        "camera": {"eye": _l(c.eye), "target": _l(c.target), "up": _l(c.up),
                   "fov_y": c.fov_y_deg, "near": c.near, "far": c.far, "size": _l(c.size)},
        "background": _l(project.background),
        "ambient": project.ambient,
        "lights": [{"name": li.name, "position": _l(li.position), "color": _l(li.color),
                    "intensity": li.intensity} for li in project.lights],
        "objects": objects,
        "passes": passes,
    }


def format_project_json(data: dict) -> str:
    """Indented JSON text with short arrays of numbers kept on one line. NaN is refused
    (ValueError), non-JSON values raise TypeError."""
    def fmt(v, indent):
        pad = "  " * (indent + 1)
        if isinstance(v, dict):
            if not v:
                return "{}"
            items = [f"{pad}{json.dumps(k)}: {fmt(x, indent + 1)}" for k, x in v.items()]
            if all("\n" not in i for i in items):
                one = "{" + ", ".join(i.strip() for i in items) + "}"
                if len(one) + 2 * indent <= 88:
                    return one
            return "{\n" + ",\n".join(items) + "\n" + "  " * indent + "}"
        if isinstance(v, (list, tuple)):
            if not v:
                return "[]"
            if all(isinstance(x, (int, float, bool, str)) or x is None for x in v):
                one = "[" + ", ".join(json.dumps(x, allow_nan=False) for x in v) + "]"
                if len(one) <= 80:
                    return one
            return ("[\n" + ",\n".join(pad + fmt(x, indent + 1) for x in v) + "\n"
                    + "  " * indent + "]")
        if isinstance(v, (np.floating, np.integer, np.bool_)):
            v = v.item()
        return json.dumps(v, allow_nan=False)
    return fmt(data, 0) + "\n"


def check_project(project: Project) -> None:
    """Validate an in-memory project exactly as a file would be; raises :class:`ProjectError`."""
    name = project.path.name if project.path else "<unsaved project>"
    parse_project(json.loads(format_project_json(project_to_json(project))), name,
                  project.base_dir)


def save_project(project: Project, path) -> None:
    """Write ``project`` to ``path`` atomically (temp file in the same directory, fsync,
    ``os.replace``); on any failure the old file is untouched and no temp file is left.

    Saving to another directory rewrites relative mesh file paths so they still point at the
    same files. Sets ``project.path`` to ``path`` on success.
    """
    path = Path(path)
    target_dir = path.parent if str(path.parent) else Path(".")
    rebased = {}
    if project.path is not None:
        old_dir = project.base_dir.resolve()
        new_dir = target_dir.resolve()
        if old_dir != new_dir:
            for o in project.objects:
                if o.mesh.file is not None and not Path(o.mesh.file).is_absolute():
                    rebased[id(o)] = Path(os.path.relpath(old_dir / o.mesh.file, new_dir)
                                          ).as_posix()
    data = project_to_json(project)
    for o, d in zip(project.objects, data["objects"]):
        if id(o) in rebased:
            d["mesh"] = {"file": rebased[id(o)]}
    text = format_project_json(data)  # serialise first: a failure here touches no file

    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=target_dir)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        try:
            mode = os.stat(path).st_mode & 0o7777
        except OSError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    try:  # make the rename itself durable (best effort; not possible everywhere)
        dfd = os.open(target_dir, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass
    for o in project.objects:
        if id(o) in rebased:
            o.mesh.file = rebased[id(o)]
    project.path = path
