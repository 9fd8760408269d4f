"""Object edits: add, rename, duplicate, delete; transform, material, flags and mesh
parameters. Each is one undo step (a drag of one field inside a gesture: one step). Importing
a mesh file is :mod:`.imports`."""
from __future__ import annotations

import copy
from dataclasses import replace

from .. import meshes, meshplanes, textures
from ..scene import (PRIMITIVES, MaterialSpec, MeshSpec, ObjectSpec, TransformSpec,
                     mesh_params_problem)
from ..state import AppState, Selection
from .edits import (checked, declared, light_named, name_of, object_named, record, set_attr,
                    unique_name)
from .edits import flag as boolean
from .placement import free_spot

FLAGS = ("mirror", "shadow_receiver", "casts_shadow")


def rename(state: AppState, old: str, new: str) -> bool:
    """Rename the object or light ``old``; names are unique across objects and lights."""
    new = name_of(new)
    if new == old:
        return False
    if new in {o.name for o in state.project.objects} | {li.name for li in state.project.lights}:
        raise ValueError(f"the name {new!r} is already taken")
    target = next((o for o in state.project.objects if o.name == old), None) or light_named(state, old)
    record(state, f"rename {old} to {new}")
    target.name = new
    sel = state.selection
    if old in (sel.name, *sel.others):
        state.selection = replace(sel, name=new if sel.name == old else sel.name,
                                  others=tuple(new if n == old else n for n in sel.others))
    state.changed()
    return True


def set_material(state: AppState, name: str, key: str, value) -> bool:
    """Material field ``key`` (any declared in :class:`~editor.scene.MaterialSpec`: ``color``,
    ``alpha`` in [0, 1], on a mirror the weight of its own colour), checked as the loader
    checks it."""
    obj = object_named(state, name)
    value = declared(MaterialSpec, key, value)
    if key == "texture":  # the image must be there and usable, as the loader says
        try:
            textures.load_texture(value, state.project.base_dir, limits=state.limits,
                                  allow_outside=state.view.allow_outside_meshes)
        except textures.TextureError as e:
            raise ValueError(e.reason) from None
    return set_attr(state, obj.material, key, value, f"{key} of {name}", (key, name))


def set_color(state: AppState, name: str, color) -> bool:
    return set_material(state, name, "color", color)


def set_alpha(state: AppState, name: str, alpha) -> bool:
    return set_material(state, name, "alpha", alpha)


#: the undo label of each transform field's edit
_TRANSFORM_LABELS = {"translation": ("move", "translation"), "rotation_deg": ("rotate", "rotation"),
                     "scale": ("scale", "scale")}


def set_transform(state: AppState, name: str, key: str, value) -> bool:
    """Transform field ``key``: ``translation``, ``rotation_deg`` (degrees about world X, then
    Y, then Z) or ``scale`` (each > 0), checked as the loader checks it."""
    obj = object_named(state, name)
    verb, merge = _TRANSFORM_LABELS.get(key, (key, key))
    return set_attr(state, obj.transform, key, declared(TransformSpec, key, value),
                    f"{verb} {name}", (merge, name))


def set_translation(state: AppState, name: str, xyz) -> bool:
    return set_transform(state, name, "translation", xyz)


def set_rotation(state: AppState, name: str, deg_xyz) -> bool:
    return set_transform(state, name, "rotation_deg", deg_xyz)


def set_scale(state: AppState, name: str, xyz) -> bool:
    return set_transform(state, name, "scale", xyz)


def set_flag(state: AppState, name: str, flag: str, value) -> bool:
    """``mirror``, ``shadow_receiver`` or ``casts_shadow``; mirrors and receivers must have a
    planar mesh."""
    obj = object_named(state, name)
    if flag not in FLAGS:
        raise ValueError(f"unknown flag {flag!r}; expected one of {', '.join(FLAGS)}")
    value = boolean(value, flag)
    if flag != "casts_shadow" and value and not obj.planar:
        mesh = meshes.build_mesh(obj.mesh, state.project.base_dir)
        if not meshplanes.is_planar(mesh):
            what = "a mirror" if flag == "mirror" else "a shadow receiver"
            raise ValueError(f"{name!r} cannot be {what}: its mesh is not planar")
    if flag == "casts_shadow" and value == obj.casts_shadow_effective:
        return False
    return set_attr(state, obj, flag, value,
                    f"{name}: {flag.replace('_', ' ')} {'on' if value else 'off'}")


def set_mesh_param(state: AppState, name: str, key: str, value) -> bool:
    """A primitive's parameter (``radius``, ``size``, ``sections``...), checked as the loader
    checks it."""
    obj = object_named(state, name)
    table = PRIMITIVES.get(obj.mesh.primitive or "")
    if table is None or key not in table:
        raise ValueError(f"{name!r} has no mesh parameter {key!r}")
    v = checked(value, key, table[key].check)
    params = dict(obj.mesh.params, **{key: v})
    problem = mesh_params_problem(obj.mesh.primitive, params)
    if problem is not None:
        raise ValueError(f"{problem[0]} {problem[1]}")
    if params[key] == obj.mesh.params.get(key):
        return False
    record(state, f"{key} of {name}", ("mesh", name, key))
    obj.mesh = MeshSpec(primitive=obj.mesh.primitive, params=params)
    state.changed()
    return True


def add_primitive(state: AppState, primitive: str) -> str:
    """Add a primitive with default parameters standing on the floor at the free spot
    nearest the view's target (:mod:`.placement`); selects and returns its name."""
    if primitive not in PRIMITIVES:
        raise ValueError(f"unknown primitive {primitive!r}; expected one of "
                         f"{', '.join(PRIMITIVES)}")
    name = unique_name(state.project, primitive)
    mesh = MeshSpec.of(primitive)
    pos = meshes.build_mesh(mesh).positions
    spot = free_spot(state.project, pos.min(axis=0), pos.max(axis=0), state.view.camera.target)
    obj = ObjectSpec(name=name, mesh=mesh, transform=TransformSpec(translation=spot))
    return add_object(state, obj, f"add {name}")


def add_object(state: AppState, obj: ObjectSpec, label: str) -> str:
    """Add ``obj`` as an undoable edit named ``label``; selects it and returns its name."""
    record(state, label)
    state.project.objects.append(obj)
    state.selection = Selection("object", obj.name)
    state.changed()
    return obj.name


def delete(state: AppState, kind: str, name: str) -> None:
    """Delete an object or a light."""
    if kind == "object":
        obj = object_named(state, name)
        record(state, f"delete {name}")
        state.project.objects.remove(obj)
    elif kind == "light":
        li = light_named(state, name)
        record(state, f"delete {name}")
        state.project.lights.remove(li)
    else:
        raise ValueError(f"cannot delete the {kind}; select an object or a light")
    if state.selection.holds(kind, name):
        rest = [n for n in state.selection.objects if n != name]
        state.selection = Selection("object", rest[0], tuple(rest[1:])) if rest else Selection()
    state.changed()


def duplicate(state: AppState, kind: str, name: str) -> str:
    """Copy an object (moved by half a unit along +X so it shows) or a light; selects the
    copy and returns its name."""
    new = unique_name(state.project, name)
    if kind == "object":
        copy_ = copy.deepcopy(object_named(state, name))
        copy_.name = new
        t = copy_.transform.translation
        copy_.transform.translation = (t[0] + 0.5, t[1], t[2])
        return add_object(state, copy_, f"duplicate {name}")
    if kind == "light":
        li = copy.deepcopy(light_named(state, name))
        li.name = new
        record(state, f"duplicate {name}")
        state.project.lights.append(li)
        state.selection = Selection("light", new)
        state.changed()
        return new
    raise ValueError(f"cannot duplicate the {kind}; select an object or a light")


def delete_selected(state: AppState) -> bool:
    """Delete every selected object (one undo step), or the selected light; False when
    nothing deletable is selected."""
    s = state.selection
    if s.kind == "light":
        delete(state, "light", s.name)
        return True
    names = [n for n in s.objects if any(o.name == n for o in state.project.objects)]
    if not names:
        return False
    record(state, f"delete {names[0]}" if len(names) == 1 else f"delete {len(names)} objects")
    state.project.objects = [o for o in state.project.objects if o.name not in names]
    state.selection = Selection()
    state.changed()
    return True


def duplicate_selected(state: AppState) -> str | None:
    """Copy every selected object (one undo step, each moved by half a unit along +X) and
    select the copies (the active one's copy active), or copy the selected light. Returns
    the active copy's name (None: nothing to copy)."""
    s = state.selection
    if s.kind == "light":
        return duplicate(state, s.kind, s.name)
    if s.kind != "object":
        return None
    names = s.objects
    record(state, f"duplicate {names[0]}" if len(names) == 1
           else f"duplicate {len(names)} objects")
    copies = []
    for name in names:
        obj = copy.deepcopy(object_named(state, name))
        obj.name = unique_name(state.project, name)
        t = obj.transform.translation
        obj.transform.translation = (t[0] + 0.5, t[1], t[2])
        state.project.objects.append(obj)
        copies.append(obj.name)
    state.selection = Selection("object", copies[0], tuple(copies[1:]))
    state.changed()
    return copies[0]
