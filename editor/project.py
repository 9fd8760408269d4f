"""Load, validate and save project files (SPEC "Project file").

Every bad input raises :class:`ProjectError` naming the file, the JSON path of the offending
field and what is wrong, e.g. ``scene.json: $.objects[1].mesh.radius: must be > 0, got -1``
(the checks are :mod:`passes.validate`'s; pass settings are checked against each pass's own
declaration, :mod:`passes.settings`). The loader fills every default in;
:func:`project_to_json` writes every field explicitly in a stable order, so load → save →
load gives back an equal :class:`~editor.scene.Project`. :func:`save_project` is atomic
(:func:`editor.files.atomic_write`).

A project may come from someone else (SPEC "Limits and trust"): the file is read with
:func:`editor.inputs.read_json_file` (a regular file within the ``project_bytes`` budget), the
document is scanned for depth and non-finite numbers before anything else walks it, numbers
stay within :data:`~editor.scene.MAX_MAGNITUDE`, and :mod:`editor.checks`
keeps mesh paths in the project's folder, the triangles within budget and every mesh sound.
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from planefx.passes.builtin import ChainSettings
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import At, InputError, kind, num_str, plain, quote, scan, show

from .files import write_text
from .inputs import path_text_problem, read_json_file
from .checks import check_counts, check_meshes, check_projection
from .inmemory import check_parts, document
from .workload import check_workload
from .scene import (FORMAT, PRIMITIVES, VERSION, CameraSpec, LightSpec, MeshSpec, ObjectSpec,
                    Project, default_light_name, mesh_params_problem)

__all__ = ["ProjectError", "load_project", "parse_project", "project_to_json", "save_project",
           "check_project", "format_project_json", "parse_camera", "camera_json", "parse_light",
           "light_json"]


class ProjectError(InputError):
    """Bad project input. ``str(e)`` is SPEC's one line: ``FILE: JSON_PATH: REASON``, or
    ``FILE: REASON`` when no JSON path applies (``json_path`` None: unreadable file, or invalid
    JSON, whose reason starts with ``line L column C: not valid JSON (...)``)."""

    @classmethod
    def of(cls, e: InputError, file) -> "ProjectError":
        """``e`` (a check's error, maybe without a file) as a ProjectError of ``file``."""
        return cls(str(file), e.json_path, e.reason)


def load_project(path, *, limits: Limits = DEFAULT_LIMITS,
                 allow_outside_meshes: bool = False) -> Project:
    """Read, parse and validate the project file at ``path`` (errors name ``str(path)``)
    within ``limits``; mesh files outside its folder are refused unless
    ``allow_outside_meshes``."""
    file = str(path)
    try:
        data = read_json_file(path, "project_bytes", limits)
    except InputError as e:
        raise ProjectError.of(e, file) from None
    project = parse_project(data, file, Path(path).parent, limits=limits,
                            allow_outside_meshes=allow_outside_meshes)
    project.path = Path(path)
    return project


# --- parsing --------------------------------------------------------------------------------

def parse_project(data: dict, file: str, base_dir, *, limits: Limits = DEFAULT_LIMITS,
                  allow_outside_meshes: bool = False) -> Project:
    """Validate the decoded JSON ``data`` and build the model; defaults filled in.

    ``file`` names the file in errors; relative mesh files resolve against ``base_dir`` and
    must stay inside it unless ``allow_outside_meshes``. The returned project's ``path`` is
    ``base_dir / basename(file)``.
    """
    try:
        return _parse(data, str(file), base_dir, limits, allow_outside_meshes)
    except ProjectError:
        raise
    except InputError as e:
        raise ProjectError.of(e, file) from None


def _parse(data: dict, file: str, base_dir, limits: Limits, allow_outside: bool) -> Project:
    root = At(file, "$", data)
    check_counts(root, limits)
    scan(root, limits)
    top = root.fields(("$schema", "format", "version", *Project.declared(), "lights", "objects",
                       "passes"))
    fmt = top.req("format")
    if fmt.value != FORMAT:
        fmt.fail(f"must be {FORMAT!r}, got {show(fmt.value)}")
    ver = top.req("version")
    if isinstance(ver.value, bool) or not isinstance(ver.value, (int, float)):
        ver.fail(f"must be the number {VERSION}, got {kind(ver.value)} ({show(ver.value)})")
    if ver.value != VERSION:
        ver.fail(f"unsupported version {show(ver.value)} (this planefx reads version {VERSION})")

    lights = top.get("lights", At.array, [])
    declared = Project.parse_fields(top)
    check_camera_rules(declared["camera"], root.at("camera", data["camera"]))
    project = Project(
        **declared,
        lights=[parse_light(a, i) for i, a in enumerate(lights)],
        objects=[],
        passes=top.get("passes", _passes, ChainSettings()),
        path=Path(base_dir) / Path(file).name,
        schema=top.get("$schema", At.string, None),
    )
    seen: dict[str, At] = {}
    ats = top.req("objects").array()
    for a in ats:
        obj = _object(a)
        if obj.name in seen:
            a.at("name", None).fail(f"duplicate name {quote(obj.name)} "
                                    f"(also {seen[obj.name].path})")
        seen[obj.name] = a
        project.objects.append(obj)
    triangles = check_meshes(project.objects, ats, base_dir, limits, allow_outside)
    check_workload(root, project, triangles, limits)
    return project


def parse_camera(a: At) -> CameraSpec:
    """The camera at ``a``: its declared fields, then the rules across them."""
    cam = CameraSpec.parse(a)
    check_camera_rules(cam, a)
    return cam


def check_camera_rules(cam: CameraSpec, a: At) -> None:
    """Target distinct from eye, up not zero nor parallel to the view
    (:func:`check_view_rules`), far > near, and a projection float32 can hold
    (:func:`editor.checks.check_projection`)."""
    check_view_rules(cam, a)
    if not cam.far > cam.near:
        a.at("far", cam.far).fail(f"must be > camera.near ({num_str(cam.near)}), "
                                  f"got {show(cam.far)}")
    check_projection(a, cam.fov_y_deg, cam.near, cam.far)


def check_view_rules(cam: CameraSpec, a: At) -> None:
    """The camera's rules a move of its eye or target can break (:func:`view_rule_problem`),
    failing at the field that breaks one."""
    problem = view_rule_problem(cam)
    if problem is not None:
        key, reason = problem
        a.at(key, getattr(cam, key)).fail(reason)


def view_rule_problem(cam: CameraSpec) -> tuple[str, str] | None:
    """``(field, reason)`` of the first of the camera's rules a move of its eye or target can
    break (target distinct from eye, up not zero nor parallel to the view direction), or None.
    In Python floats (``math.hypot``: no overflow), a moving camera's check costing a few
    microseconds."""
    (t0, t1, t2), (e0, e1, e2) = cam.target, cam.eye
    v0, v1, v2 = float(t0) - float(e0), float(t1) - float(e1), float(t2) - float(e2)
    length = math.hypot(v0, v1, v2)
    if not length > 0:
        return "target", "must differ from camera.eye (zero-length view direction)"
    w0, w1, w2 = map(float, cam.up)
    up = math.hypot(w0, w1, w2)
    if not up > 0:
        return "up", "must not be zero (zero-length direction)"
    u0, u1, u2, w0, w1, w2 = v0 / length, v1 / length, v2 / length, w0 / up, w1 / up, w2 / up
    if not math.hypot(u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0) > 1e-9:
        return "up", "must not be parallel to the view direction (camera.target - camera.eye)"
    return None


def parse_light(a: At, index: int) -> LightSpec:
    """The light at ``a`` (index ``index``: its default name)."""
    light = LightSpec.parse(a)
    if "name" not in a.value:
        light.name = default_light_name(index)
    return light


def _object(a: At) -> ObjectSpec:
    """An object: its declared fields, and its mesh (a primitive's or a file's)."""
    obj = ObjectSpec.parse(a, extra=("mesh",))
    if "mesh" not in a.value:
        a.at("mesh", None).fail("required field is missing")
    obj.mesh = _mesh(a.at("mesh", a.value["mesh"]))
    return obj


def _mesh(a: At) -> MeshSpec:
    d = a.value
    if not isinstance(d, dict):
        a.fail(f"must be an object, got {kind(d)} ({show(d)})")
    if "file" in d:
        f = a.fields(("file",), "a mesh file")
        file_at = f.req("file")
        problem = path_text_problem(file_at.string())
        if problem:
            file_at.fail(problem)
        return MeshSpec.from_file(file_at.value)
    if "primitive" not in d:
        a.fail('needs "primitive" (one of ' + ", ".join(PRIMITIVES) + ') or "file"')
    prim_at = a.at("primitive", d["primitive"])
    prim = prim_at.string()
    if prim not in PRIMITIVES:
        prim_at.fail(f"unknown primitive {quote(prim)} (expected one of {', '.join(PRIMITIVES)}, "
                     f'or a "file" instead)')
    table = PRIMITIVES[prim]
    f = a.fields(("primitive", *table), f"a {prim}")
    params = {key: f.get(key, p.check, p.default) for key, p in table.items()}
    problem = mesh_params_problem(prim, params)
    if problem is not None:
        a.at(problem[0], None).fail(problem[1])
    return MeshSpec(primitive=prim, params=params)


def _passes(a: At) -> ChainSettings:
    """Built-in passes by their declared settings; any other name is a plugin pass, kept as
    the file gives it (checked against the plugin's declaration when it is instantiated)."""
    if not isinstance(a.value, dict):
        a.fail(f"must be an object, got {kind(a.value)} ({show(a.value)})")
    out = ChainSettings()
    declared = ChainSettings.declared()
    for key, value in a.value.items():
        at = a.at(key, value)
        if key in declared:
            setattr(out, key, declared[key].parse(at))
            continue
        if not key.strip():
            at.fail("a plugin pass needs a non-empty name")
        if not isinstance(value, dict):
            at.fail(f"plugin pass settings must be an object, got {kind(value)} "
                    f"({show(value)})")
        enabled = at.at("enabled", value["enabled"]).boolean() if "enabled" in value else True
        out.plugins[key] = {"enabled": enabled,
                            **{k: plain(v) for k, v in value.items() if k != "enabled"}}
    return out


# --- writing --------------------------------------------------------------------------------

def camera_json(c: CameraSpec) -> dict:
    return c.to_json()


def light_json(li: LightSpec) -> dict:
    return li.to_json()


def project_to_json(project: Project) -> dict:
    """The project as a JSON-ready dict: every field explicit (defaults filled in), stable
    order. ``casts_shadow`` is written only when set (None = the default rule)."""
    objects = []
    for o in project.objects:
        d = o.to_json()
        objects.append({"name": d.pop("name"), "mesh": o.mesh.to_dict(), **d})
    return {
        **({"$schema": project.schema} if project.schema is not None else {}),
        "format": FORMAT,
        "version": VERSION,
        **project.to_json(),
        "lights": [li.to_json() for li in project.lights],
        "objects": objects,
        "passes": project.passes.to_json(),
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


def check_project(project: Project, *, limits: Limits = DEFAULT_LIMITS,
                  allow_outside_meshes: bool = True, file: str | None = None) -> Project:
    """Validate an in-memory project exactly as a file would be: :class:`ProjectError` naming
    ``file`` (default: its path, or ``<memory>``), the JSON path and the reason; returns it as
    the loader would (plain types). Its meshes may lie outside its folder by default."""
    name = file or (str(project.path) if getattr(project, "path", None) else "<memory>")
    try:
        check_parts(project)
        data = document(project_to_json(project))
    except InputError as e:
        raise ProjectError.of(e, name) from None
    checked = parse_project(data, name, project.base_dir, limits=limits,
                            allow_outside_meshes=allow_outside_meshes)
    checked.path = project.path
    return checked


def save_project(project: Project, path) -> None:
    """Write ``project`` to ``path`` atomically (:func:`editor.files.atomic_write`); on any
    failure the old file is untouched and no temporary file is left.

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
                for what, file in (("mesh", o.mesh.file), ("texture", o.material.texture)):
                    if file is not None and not Path(file).is_absolute():
                        rebased[id(o), what] = Path(os.path.relpath(old_dir / file, new_dir)
                                                    ).as_posix()
    data = project_to_json(project)
    for o, d in zip(project.objects, data["objects"]):
        if (id(o), "mesh") in rebased:
            d["mesh"] = {"file": rebased[id(o), "mesh"]}
        if (id(o), "texture") in rebased:
            d["material"]["texture"] = rebased[id(o), "texture"]
    write_text(path, format_project_json(data))  # serialised first: a failure touches no file
    for o in project.objects:
        if (id(o), "mesh") in rebased:
            o.mesh.file = rebased[id(o), "mesh"]
        if (id(o), "texture") in rebased:
            o.material.texture = rebased[id(o), "texture"]
    project.path = path
