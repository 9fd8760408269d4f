"""The inspector: the selection's properties (object, light, camera, or the scene).

:func:`build` makes the widgets for the current selection under :data:`tags.INSPECTOR`
(call it again when the selection changes); :func:`sync` writes the state's values into them.
Every callback is one line calling an action. Colours: DPG hands callbacks floats in [0, 1]
and takes values in 0..255 (:func:`to_dpg_color`).
"""
from __future__ import annotations

import dearpygui.dearpygui as dpg

from .. import actions
from ..scene import PRIMITIVES
from ..state import AppState
from . import tags

_W = -1  # fill the panel's width


def to_dpg_color(rgb) -> list[float]:
    return [float(c) * 255.0 for c in rgb] + [255.0]


def rgb(app_data) -> tuple[float, float, float]:
    """The RGB of a colour widget's callback value (floats in [0, 1], alpha dropped)."""
    return tuple(float(c) for c in app_data[:3])


def build(state: AppState) -> None:
    """(Re)build the inspector for ``state.selection``."""
    dpg.delete_item(tags.INSPECTOR, children_only=True)
    sel = state.selection
    with dpg.group(parent=tags.INSPECTOR):
        if sel.kind == "object" and state.selected_object is not None:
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


def _name_field(state: AppState, kind: str, name: str) -> None:
    """The inspector's heading and its rename field (Enter renames)."""
    _header(f"{kind}: {name}")
    dpg.add_input_text(label="name", tag=tags.INSP_NAME, default_value=name, on_enter=True,
                       width=_W - 60,
                       callback=lambda s, a, u: actions.rename(state, u, a), user_data=name)


def _object(state: AppState, obj) -> None:
    n = obj.name
    _name_field(state, "Object", n)
    _header("Transform")
    dpg.add_drag_floatx(label="translate", tag=tags.INSP_TRANSLATION, size=3, speed=0.02,
                        width=_W - 60, format="%.3f",
                        callback=lambda s, a, u: actions.set_translation(state, u, a[:3]),
                        user_data=n)
    dpg.add_drag_floatx(label="rotate°", tag=tags.INSP_ROTATION, size=3, speed=0.5,
                        width=_W - 60, format="%.2f",
                        callback=lambda s, a, u: actions.set_rotation(state, u, a[:3]),
                        user_data=n)
    dpg.add_drag_floatx(label="scale", tag=tags.INSP_SCALE, size=3, speed=0.01,
                        min_value=0.001, max_value=1e4, width=_W - 60, format="%.3f",
                        callback=lambda s, a, u: actions.set_scale(state, u, a[:3]), user_data=n)
    _header("Mesh")
    if obj.mesh.file is not None:
        dpg.add_text(f"file: {obj.mesh.file}", wrap=250)
    else:
        dpg.add_text(f"primitive: {obj.mesh.primitive}")
        for key, p in PRIMITIVES[obj.mesh.primitive].items():
            tag = tags.INSP_MESH_PARAM + key
            cb = (lambda s, a, u: actions.set_mesh_param(state, n, u, a))
            if p.kind == "length":
                dpg.add_drag_float(label=key, tag=tag, speed=0.01, min_value=0.001,
                                   max_value=1e4, width=_W - 90, callback=cb, user_data=key)
            elif p.kind == "count":
                dpg.add_input_int(label=key, tag=tag, min_value=p.lo, max_value=p.hi,
                                  min_clamped=True, max_clamped=True, on_enter=True,
                                  width=_W - 90, callback=cb, user_data=key)
            else:
                size = 2 if p.kind == "lengths2" else 3
                dpg.add_drag_floatx(label=key, tag=tag, size=size, speed=0.01,
                                    min_value=0.001, max_value=1e4, width=_W - 90,
                                    callback=lambda s, a, u: actions.set_mesh_param(
                                        state, n, u[0], a[:u[1]]), user_data=(key, size))
    _header("Material")
    dpg.add_color_edit(label="color", tag=tags.INSP_COLOR, no_alpha=True, width=_W - 60,
                       callback=lambda s, a, u: actions.set_color(state, u, rgb(a)), user_data=n)
    dpg.add_slider_float(label="alpha", tag=tags.INSP_ALPHA, min_value=0.0, max_value=1.0,
                         width=_W - 60, format="%.3f",
                         callback=lambda s, a, u: actions.set_alpha(state, u, a), user_data=n)
    _header("Effects")
    dpg.add_checkbox(label="mirror", tag=tags.INSP_MIRROR, user_data=n,
                     callback=lambda s, a, u: actions.set_flag(state, u, "mirror", a))
    dpg.add_checkbox(label="shadow receiver", tag=tags.INSP_RECEIVER, user_data=n,
                     callback=lambda s, a, u: actions.set_flag(state, u, "shadow_receiver", a))
    dpg.add_checkbox(label="casts shadow", tag=tags.INSP_CASTS, user_data=n,
                     callback=lambda s, a, u: actions.set_flag(state, u, "casts_shadow", a))
    if obj.mirror:
        _header("Mirror plane (point P, normal V)")
        dpg.add_input_floatx(label="P", tag=tags.INSP_MIRROR_P, size=3, on_enter=True,
                             width=_W - 30, format="%.4f", user_data=n,
                             callback=lambda s, a, u: actions.set_mirror_plane(state, u,
                                                                               point=a[:3]))
        dpg.add_input_floatx(label="V", tag=tags.INSP_MIRROR_V, size=3, on_enter=True,
                             width=_W - 30, format="%.4f", user_data=n,
                             callback=lambda s, a, u: actions.set_mirror_plane(state, u,
                                                                               normal=a[:3]))
    if obj.shadow_receiver:
        _header("Receiver plane (N·x + d = 0)")
        dpg.add_input_floatx(label="N", tag=tags.INSP_RECEIVER_N, size=3, on_enter=True,
                             width=_W - 30, format="%.4f", user_data=n,
                             callback=lambda s, a, u: actions.set_receiver_plane(state, u,
                                                                                 normal=a[:3]))
        dpg.add_input_float(label="d", tag=tags.INSP_RECEIVER_D, on_enter=True, step=0,
                            width=_W - 30, format="%.4f", user_data=n,
                            callback=lambda s, a, u: actions.set_receiver_plane(state, u, d=a))


def _light(state: AppState, li) -> None:
    n = li.name
    _name_field(state, "Light", n)
    dpg.add_radio_button(("point", "directional"), tag=tags.INSP_LIGHT_DIRECTIONAL,
                         horizontal=True, user_data=n,
                         callback=lambda s, a, u: actions.set_light_directional(
                             state, u, a == "directional"))
    dpg.add_drag_floatx(label="position", tag=tags.INSP_LIGHT_POSITION, size=3, speed=0.05,
                        width=_W - 70, format="%.3f", user_data=n,
                        callback=lambda s, a, u: actions.set_light_position(state, u, a[:3]))
    dpg.add_text("(directional: the direction towards the light)", color=(150, 150, 150))
    dpg.add_color_edit(label="color", tag=tags.INSP_LIGHT_COLOR, no_alpha=True, width=_W - 70,
                       user_data=n,
                       callback=lambda s, a, u: actions.set_light_color(state, u, rgb(a)))
    dpg.add_drag_float(label="intensity", tag=tags.INSP_LIGHT_INTENSITY, speed=0.01,
                       min_value=0.0, max_value=100.0, width=_W - 70, user_data=n,
                       callback=lambda s, a, u: actions.set_light_intensity(state, u, a))
    # soft shadows: a radius (point) or an angle (directional; sync shows the one that applies)
    dpg.add_drag_float(label="radius", tag=tags.INSP_LIGHT_RADIUS, speed=0.01, min_value=0.0,
                       max_value=1e4, clamped=True, width=_W - 70, format="%.3f", user_data=n,
                       callback=lambda s, a, u: actions.set_light_size(state, u, radius=a))
    dpg.add_drag_float(label="angle°", tag=tags.INSP_LIGHT_ANGLE, speed=0.02, min_value=0.0,
                       max_value=10.0, clamped=True, width=_W - 70, format="%.2f", user_data=n,
                       callback=lambda s, a, u: actions.set_light_size(state, u, angle_deg=a))
    dpg.add_input_int(label="samples", tag=tags.INSP_LIGHT_SAMPLES, min_value=1, max_value=64,
                      min_clamped=True, max_clamped=True, on_enter=True, width=_W - 70,
                      user_data=n,
                      callback=lambda s, a, u: actions.set_light_size(state, u, samples=a))


def _camera(state: AppState) -> None:
    _header("Camera")
    dpg.add_drag_floatx(label="eye", tag=tags.INSP_CAM_EYE, size=3, speed=0.05, width=_W - 50,
                        callback=lambda s, a: actions.set_camera(state, eye=a[:3]))
    dpg.add_drag_floatx(label="target", tag=tags.INSP_CAM_TARGET, size=3, speed=0.05,
                        width=_W - 50,
                        callback=lambda s, a: actions.set_camera(state, target=a[:3]))
    dpg.add_slider_float(label="fov y°", tag=tags.INSP_CAM_FOV, min_value=5.0, max_value=150.0,
                         width=_W - 50,
                         callback=lambda s, a: actions.set_camera(state, fov_y_deg=a))
    dpg.add_input_float(label="near", tag=tags.INSP_CAM_NEAR, on_enter=True, step=0,
                        width=_W - 50, callback=lambda s, a: actions.set_camera(state, near=a))
    dpg.add_input_float(label="far", tag=tags.INSP_CAM_FAR, on_enter=True, step=0,
                        width=_W - 50, callback=lambda s, a: actions.set_camera(state, far=a))
    dpg.add_text("Orbit: left drag. Pan: right/middle drag.\nZoom: wheel. Frame all: F.",
                 color=(150, 150, 150))
    _scene(state)


def _scene(state: AppState) -> None:
    _header("Scene")
    dpg.add_color_edit(label="background", tag=tags.INSP_BACKGROUND, no_alpha=True,
                       width=_W - 80, callback=lambda s, a: actions.set_background(state, rgb(a)))
    dpg.add_slider_float(label="ambient", tag=tags.INSP_AMBIENT, min_value=0.0, max_value=1.0,
                         width=_W - 80, callback=lambda s, a: actions.set_ambient(state, a))


def _put(tag: str, value) -> None:
    if dpg.does_item_exist(tag):
        dpg.set_value(tag, value)


def sync(state: AppState) -> None:
    """Write the state's values into whatever inspector widgets exist."""
    p = state.project
    _put(tags.INSP_BACKGROUND, to_dpg_color(p.background))
    _put(tags.INSP_AMBIENT, p.ambient)
    c = p.camera
    _put(tags.INSP_CAM_EYE, list(c.eye))
    _put(tags.INSP_CAM_TARGET, list(c.target))
    _put(tags.INSP_CAM_FOV, c.fov_y_deg)
    _put(tags.INSP_CAM_NEAR, c.near)
    _put(tags.INSP_CAM_FAR, c.far)
    obj = state.selected_object
    if obj is not None:
        _put(tags.INSP_NAME, obj.name)
        _put(tags.INSP_TRANSLATION, list(obj.transform.translation))
        _put(tags.INSP_ROTATION, list(obj.transform.rotation_deg))
        _put(tags.INSP_SCALE, list(obj.transform.scale))
        for key, value in obj.mesh.params.items():
            _put(tags.INSP_MESH_PARAM + key, list(value) if isinstance(value, tuple) else value)
        _put(tags.INSP_COLOR, to_dpg_color(obj.material.color))
        _put(tags.INSP_ALPHA, obj.material.alpha)
        _put(tags.INSP_MIRROR, obj.mirror)
        _put(tags.INSP_RECEIVER, obj.shadow_receiver)
        _put(tags.INSP_CASTS, obj.casts_shadow_effective)
        if obj.mirror:
            pt, v = actions.mirror_plane(state, obj.name)
            _put(tags.INSP_MIRROR_P, [float(x) for x in pt])
            _put(tags.INSP_MIRROR_V, [float(x) for x in v])
        if obj.shadow_receiver:
            nrm, d = actions.receiver_plane(state, obj.name)
            _put(tags.INSP_RECEIVER_N, [float(x) for x in nrm])
            _put(tags.INSP_RECEIVER_D, float(d))
    li = state.selected_light
    if li is not None:
        _put(tags.INSP_NAME, li.name)
        _put(tags.INSP_LIGHT_DIRECTIONAL, "directional" if li.directional else "point")
        _put(tags.INSP_LIGHT_POSITION, list(li.position[:3]))
        _put(tags.INSP_LIGHT_COLOR, to_dpg_color(li.color))
        _put(tags.INSP_LIGHT_INTENSITY, li.intensity)
        _put(tags.INSP_LIGHT_RADIUS, li.radius)
        _put(tags.INSP_LIGHT_ANGLE, li.angle_deg)
        _put(tags.INSP_LIGHT_SAMPLES, li.samples)
        for tag, shown in ((tags.INSP_LIGHT_RADIUS, not li.directional),
                           (tags.INSP_LIGHT_ANGLE, li.directional)):
            if dpg.does_item_exist(tag):
                dpg.configure_item(tag, show=shown)
