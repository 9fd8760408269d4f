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

import copy
import json
import os
from pathlib import Path

import numpy as np

from planefx.passes.builtin import ChainSettings
from planefx.passes.frame import MAX_LIGHTS
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import At, InputError, kind, num_str, plain, quote, scan, show

from .files import write_text
from .inputs import path_text_problem, read_json_file
from .checks import check_meshes, check_projection
from .scene import (FORMAT, MAX_MAGNITUDE, PRIMITIVES, VERSION, CameraSpec, LightSpec,
                    MaterialSpec, MeshSpec, ObjectSpec, Project, TransformSpec,
                    default_light_name, mesh_params_problem)

__all__ = ["ProjectError", "load_project", "parse_project", "project_to_json", "save_project",
           "check_project", "format_project_json", "parse_camera", "camera_json", "parse_light",
           "light_json", "check_scale", "check_intensity"]

_MAX_SIZE_PX = 16384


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
    scan(root, limits)
    top = root.fields(("$schema", "format", "version", "camera", "background", "ambient",
                       "lights", "objects", "passes"))
    fmt = top.req("format")
    if fmt.value != FORMAT:
        fmt.fail(f"must be {FORMAT!r}, got {show(fmt.value)}")
    ver = top.req("version")
    if isinstance(ver.value, bool) or not isinstance(ver.value, (int, float)):
        ver.fail(f"must be the number {VERSION}, got {kind(ver.value)} ({show(ver.value)})")
    if ver.value != VERSION:
        ver.fail(f"unsupported version {show(ver.value)} (this planefx reads version {VERSION})")

    lights = top.get("lights", At.array, [])
    if len(lights) > MAX_LIGHTS:
        root.at("lights", lights).fail(f"at most {MAX_LIGHTS} lights are supported, got {len(lights)}")
    project = Project(
        camera=parse_camera(top.req("camera")),
        background=top.get("background", At.color, (0.0, 0.0, 0.0)),
        ambient=top.get("ambient", At.unit, 0.2),
        lights=[parse_light(a, i) for i, a in enumerate(lights)],
        objects=[],
        passes=top.get("passes", _passes, ChainSettings()),
        path=Path(base_dir) / Path(file).name,
        schema=top.get("$schema", At.string, None),
    )
    seen: dict[str, str] = {}
    ats = top.req("objects").array()
    for a in ats:
        obj = _object(a)
        if obj.name in seen:
            a.at("name", None).fail(f"duplicate name {quote(obj.name)} (also {seen[obj.name]})")
        seen[obj.name] = a.path
        project.objects.append(obj)
    check_meshes(project.objects, ats, base_dir, limits, allow_outside)
    return project


# The checks of single fields that the editor's edits share with the loader.

def check_scale(a: At) -> tuple:
    """A transform's scale: three numbers, each > 0 (and at most MAX_MAGNITUDE)."""
    return a.vector(3, lambda e: e.number(gt=0, max_abs=MAX_MAGNITUDE))


def check_intensity(a: At) -> float:
    """A light's intensity: a number >= 0 (and at most MAX_MAGNITUDE)."""
    return a.number(ge=0, max_abs=MAX_MAGNITUDE)


#: the loader's checks of an area light's size (SPEC "Soft shadows"): a point light's radius
#: >= 0 (scene units), a directional light's angle_deg in [0, 10], the samples k in [1, 64]
LIGHT_SIZE_CHECKS = {"radius": lambda a: a.number(ge=0, max_abs=MAX_MAGNITUDE),
                     "angle_deg": lambda a: a.number(ge=0, le=10),
                     "samples": lambda a: a.integer(1, 64)}


def _coord(a: At) -> float:
    """A coordinate: a number of magnitude at most MAX_MAGNITUDE."""
    return a.number(max_abs=MAX_MAGNITUDE)


def _point(a: At) -> tuple:
    return a.vector(3, _coord)


def parse_camera(a: At) -> CameraSpec:
    f = a.fields(("eye", "target", "up", "fov_y", "near", "far", "size"), "camera")
    eye = _point(f.req("eye"))
    target_at = f.req("target")
    target = _point(target_at)
    up = f.get("up", _point, (0.0, 1.0, 0.0))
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
    near = f.get("near", lambda x: x.number(gt=0, max_abs=MAX_MAGNITUDE), 0.1)
    far = f.get("far", _coord, 100.0)
    if not far > near:
        a.at("far", far).fail(f"must be > camera.near ({num_str(near)}), got {show(far)}")
    check_projection(a, fov, near, far)
    size = f.get("size", lambda x: x.vector(2, lambda e: e.integer(1, _MAX_SIZE_PX)),
                 (1280, 720))
    return CameraSpec(eye=eye, target=target, up=up, fov_y_deg=fov, near=near, far=far,
                      size=size)


def parse_light(a: At, index: int) -> LightSpec:
    f = a.fields(("name", "position", "color", "intensity", "radius", "angle_deg", "samples"),
                 "a light")
    pos_at = f.req("position")
    pos = pos_at.vector(4, _coord)
    if pos[3] not in (0.0, 1.0):
        pos_at.at(3, pos[3]).fail(f"w must be 0 (directional) or 1 (point), got {show(pos[3])}")
    if pos[3] == 0.0 and not any(pos[:3]):
        pos_at.fail("a directional light (w = 0) needs a non-zero direction xyz")
    wrong = "radius" if pos[3] == 0.0 else "angle_deg"
    if f.has(wrong):
        a.at(wrong, None).fail(
            "a directional light (w = 0) has an angle_deg, not a radius" if wrong == "radius"
            else "a point light (w = 1) has a radius, not an angle_deg")
    return LightSpec(
        name=f.get("name", At.string, default_light_name(index)),
        position=pos,
        color=f.get("color", At.color, (1.0, 1.0, 1.0)),
        intensity=f.get("intensity", check_intensity, 1.0),
        radius=f.get("radius", LIGHT_SIZE_CHECKS["radius"], 0.0),
        angle_deg=f.get("angle_deg", LIGHT_SIZE_CHECKS["angle_deg"], 0.0),
        samples=f.get("samples", LIGHT_SIZE_CHECKS["samples"], LightSpec.samples),
    )


def _object(a: At) -> ObjectSpec:
    f = a.fields(("name", "mesh", "transform", "material", "mirror", "shadow_receiver",
                  "casts_shadow"), "an object")
    name = f.req("name").string()
    return ObjectSpec(
        name=name,
        mesh=_mesh(f.req("mesh")),
        transform=f.get("transform", _transform, TransformSpec()),
        material=f.get("material", _material, MaterialSpec()),
        mirror=f.get("mirror", At.boolean, False),
        shadow_receiver=f.get("shadow_receiver", At.boolean, False),
        casts_shadow=f.get("casts_shadow", At.boolean, None),
    )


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


def _transform(a: At) -> TransformSpec:
    f = a.fields(("translation", "rotation_deg", "scale"), "transform")
    return TransformSpec(
        translation=f.get("translation", _point, (0.0, 0.0, 0.0)),
        rotation_deg=f.get("rotation_deg", lambda x: x.vector(3), (0.0, 0.0, 0.0)),
        scale=f.get("scale", check_scale, (1.0, 1.0, 1.0)),
    )


def _material(a: At) -> MaterialSpec:
    f = a.fields(("color", "alpha"), "material")
    return MaterialSpec(color=f.get("color", At.color, (0.8, 0.8, 0.8)),
                        alpha=f.get("alpha", At.unit, 1.0))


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

def _l(v) -> list:
    return [x for x in v]


def camera_json(c: CameraSpec) -> dict:
    return {"eye": _l(c.eye), "target": _l(c.target), "up": _l(c.up), "fov_y": c.fov_y_deg,
            "near": c.near, "far": c.far, "size": _l(c.size)}


def light_json(li: LightSpec) -> dict:
    d = {"name": li.name, "position": _l(li.position), "color": _l(li.color),
         "intensity": li.intensity}
    if li.area:  # the area-light keys only where they matter (SPEC "Soft shadows")
        d["angle_deg" if li.directional else "radius"] = (li.angle_deg if li.directional
                                                          else li.radius)
        d["samples"] = li.samples
    return d


def project_to_json(project: Project) -> dict:
    """The project as a JSON-ready dict: every field explicit (defaults filled in), stable
    order. ``casts_shadow`` is written only when set (None = the default rule)."""
    p = project.passes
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
    passes = {name: getattr(p, name).to_json() for name in ChainSettings.declared()}
    for name, settings in p.plugins.items():
        passes[name] = {"enabled": settings.get("enabled", True),
                        **{k: copy.deepcopy(v) for k, v in settings.items() if k != "enabled"}}
    return {
        **({"$schema": project.schema} if project.schema is not None else {}),
        "format": FORMAT,
        "version": VERSION,
        "camera": camera_json(project.camera),
        "background": _l(project.background),
        "ambient": project.ambient,
        "lights": [light_json(li) for li in project.lights],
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


def check_project(project: Project, *, limits: Limits = DEFAULT_LIMITS,
                  allow_outside_meshes: bool = True) -> None:
    """Validate an in-memory project exactly as a file would be; raises :class:`ProjectError`.
    The project is the user's own, so its meshes may lie outside its folder by default."""
    name = project.path.name if project.path else "<unsaved project>"
    parse_project(json.loads(format_project_json(project_to_json(project))), name,
                  project.base_dir, limits=limits, allow_outside_meshes=allow_outside_meshes)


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
                if o.mesh.file is not None and not Path(o.mesh.file).is_absolute():
                    rebased[id(o)] = Path(os.path.relpath(old_dir / o.mesh.file, new_dir)
                                          ).as_posix()
    data = project_to_json(project)
    for o, d in zip(project.objects, data["objects"]):
        if id(o) in rebased:
            d["mesh"] = {"file": rebased[id(o)]}
    write_text(path, format_project_json(data))  # serialised first: a failure touches no file
    for o in project.objects:
        if id(o) in rebased:
            o.mesh.file = rebased[id(o)]
    project.path = path
