"""The inspector: the selection's properties (object, light, camera, or the scene).

:func:`build` makes the widgets for the current selection under :data:`tags.INSPECTOR`
(call it again when the selection changes); :func:`sync` writes the state's values into them.
Every field comes from :data:`editor.ui.fields.INSPECTOR` (its widget, tooltip, range and
when its value is applied: live while dragging, on Enter or on leaving the field while
typing); the model's declared fields (:mod:`editor.declared`) are built and synced by one
loop per section, each committing through the section's one edit (``set_material(name, key,
value)``...).
"""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..scene import (PRIMITIVES, CameraSpec, LightSpec, MaterialSpec, ObjectSpec, Project,
                     TransformSpec)
from ..state import AppState
from . import fields, tags
from .fields import to_dpg_color

_W = -1  # fill the panel's width
_HINT_WRAP = 0  # hints wrap at the panel's edge (never clipped)


def build(state: AppState) -> None:
    """(Re)build the inspector for ``state.selection``."""
    dpg.delete_item(tags.INSPECTOR, children_only=True)
    fields.forget("insp:", state)
    sel = state.selection
    with dpg.group(parent=tags.INSPECTOR):
        if sel.kind == "object" and state.selected_object is not None:
            if sel.others:
                dpg.add_text(f"{len(sel.objects)} objects selected; showing {sel.name}",
                             color=(150, 150, 150))
            _object(state, state.selected_object)
        elif sel.kind == "light" and state.selected_light is not None:
            _light(state, state.selected_light)
        elif sel.kind == "camera":
            _camera(state)
        else:
            _scene(state)
    sync(state)


def _header(text: str) -> None:
    dpg.add_spacer(height=4)
    dpg.add_text(text, color=(150, 190, 255))


def _field(state: AppState, key: str, label: str, commit, width: int = _W - 60) -> None:
    fields.add(state, fields.INSPECTOR[key], tags.field(key), commit, label=label, width=width)


def _rows(state: AppState, model, prefix: str, commit, width: int = _W - 60) -> None:
    """A row for each declared field of ``model`` shown in the inspector; ``commit(attr,
    value)`` applies one."""
    for row in model.rows(prefix):
        _field(state, row["key"], row["label"], width=width,
               commit=lambda v, a=row["attr"]: commit(a, v))


def _name_field(state: AppState, kind: str, name: str) -> None:
    """The inspector's heading and its rename field (Enter renames)."""
    _header(f"{kind}: {name}")
    _field(state, "name", "name", lambda v: actions.rename(state, name, v))


def _object(state: AppState, obj) -> None:
    n = obj.name
    _name_field(state, "Object", n)
    _header("Transform")
    _rows(state, TransformSpec, "", lambda k, v: actions.set_transform(state, n, k, v))
    _header("Mesh")
    if obj.mesh.file is not None:
        dpg.add_text(f"file: {obj.mesh.file}", wrap=_HINT_WRAP)
    else:
        dpg.add_text(f"primitive: {obj.mesh.primitive}")
        for key in PRIMITIVES[obj.mesh.primitive]:
            row = fields.INSPECTOR[f"mesh.{key}"]
            _field(state, row["key"], row["label"], width=_W - 110,
                   commit=lambda v, k=key: actions.set_mesh_param(state, n, k, v))
    _header("Material")
    _rows(state, MaterialSpec, "", lambda k, v: actions.set_material(state, n, k, v))
    _header("Effects")
    for row in ObjectSpec.rows():
        if row["kind"] == "bool":
            _field(state, row["key"], row["label"],
                   lambda v, f=row["attr"]: actions.set_flag(state, n, f, v))
    if obj.mirror:
        _header("Mirror plane (point P, normal V)")
        _field(state, "mirror.point", "P", width=_W - 30,
               commit=lambda v: actions.set_mirror_plane(state, n, point=v))
        _field(state, "mirror.normal", "V", width=_W - 30,
               commit=lambda v: actions.set_mirror_plane(state, n, normal=v))
    if obj.shadow_receiver:
        _header("Receiver plane (N·x + d = 0)")
        _field(state, "receiver.normal", "N", width=_W - 30,
               commit=lambda v: actions.set_receiver_plane(state, n, normal=v))
        _field(state, "receiver.d", "d", width=_W - 30,
               commit=lambda v: actions.set_receiver_plane(state, n, d=v))


def _light(state: AppState, li) -> None:
    n = li.name
    _name_field(state, "Light", n)
    _field(state, "light.type", "type",
           lambda v: actions.set_light_directional(state, n, v == "directional"))
    _field(state, "light.position", "position", width=_W - 70,
           commit=lambda v: actions.set_light_position(state, n, v))
    dpg.add_text("(directional: the direction towards the light)", color=(150, 150, 150),
                 wrap=_HINT_WRAP)
    # soft shadows: a radius (point) or an angle (directional); sync shows the one that applies
    _rows(state, LightSpec, "light.", lambda k, v: actions.set_light(state, n, k, v),
          width=_W - 70)


def _camera(state: AppState) -> None:
    _header("Camera")
    _rows(state, CameraSpec, "camera.", lambda k, v: actions.set_camera(state, **{k: v}),
          width=_W - 50)
    dpg.add_text("The project's camera: what planefx render renders. Navigating moves the "
                 "view, not this camera; View > Camera (numpad 0) looks through it, Set Camera "
                 "to View (Ctrl+Alt+0) moves it to the view.", color=(150, 150, 150),
                 wrap=_HINT_WRAP)
    _scene(state)


def _scene(state: AppState) -> None:
    _header("Scene")
    _rows(state, Project, "", lambda k, v: actions.set_scene(state, k, v), width=_W - 80)


def _put(tag: str, value) -> None:
    """Show ``value`` in field ``tag``, unless the user is typing into or dragging it."""
    if dpg.does_item_exist(tag) and not dpg.is_item_active(tag):
        if isinstance(value, float):
            value += 0.0  # never show -0.000
        elif isinstance(value, list):
            value = [x + 0.0 if isinstance(x, float) else x for x in value]
        dpg.set_value(tag, value)


def _shown(v, scale: float = 1.0) -> list[float]:
    """Computed values as a person would write them (no -0.000, no 1e-16)."""
    return [actions.tidy(x, scale, 9) for x in v]


def _shown_value(row: dict, target):
    """What field ``row`` of ``target`` shows (a colour as Dear PyGui's 0..255, a vector as a
    list, the ``shown`` attribute when the row names one)."""
    value = getattr(target, row.get("shown", row["attr"]))
    if row["kind"] == "rgb":
        return to_dpg_color(value)
    return list(value) if isinstance(value, tuple) else value


def _sync_rows(model, prefix: str, target) -> None:
    for row in model.rows(prefix):
        _put(tags.field(row["key"]), _shown_value(row, target))


def sync(state: AppState) -> None:
    """Write the state's values into whatever inspector widgets exist."""
    p = state.project
    _sync_rows(Project, "", p)
    _sync_rows(CameraSpec, "camera.", p.camera)
    obj = state.selected_object
    if obj is not None:
        _sync_rows(ObjectSpec, "", obj)
        _sync_rows(TransformSpec, "", obj.transform)
        _sync_rows(MaterialSpec, "", obj.material)
        for key, value in obj.mesh.params.items():
            _put(tags.INSP_MESH_PARAM + key, list(value) if isinstance(value, tuple) else value)
        if obj.mirror:
            pt, v = actions.mirror_plane(state, obj.name)
            _put(tags.INSP_MIRROR_P, _shown(pt, max(1.0, *map(abs, pt))))
            _put(tags.INSP_MIRROR_V, _shown(v))
        if obj.shadow_receiver:
            nrm, d = actions.receiver_plane(state, obj.name)
            _put(tags.INSP_RECEIVER_N, _shown(nrm))
            _put(tags.INSP_RECEIVER_D, _shown([d], max(1.0, abs(d)))[0])
    li = state.selected_light
    if li is not None:
        _put(tags.INSP_NAME, li.name)
        _put(tags.INSP_LIGHT_DIRECTIONAL, "directional" if li.directional else "point")
        _put(tags.INSP_LIGHT_POSITION, list(li.position[:3]))
        _sync_rows(LightSpec, "light.", li)
        for tag, shown in ((tags.INSP_LIGHT_RADIUS, not li.directional),
                           (tags.INSP_LIGHT_ANGLE, li.directional)):
            if dpg.does_item_exist(tag):
                dpg.configure_item(tag, show=shown)
    fields.sync_errors(state)
