"""Light edits: add, move (a point light's position, a directional light's direction),
point or directional, colour, intensity, size (soft shadows)."""
from __future__ import annotations

from ..scene import LightSpec
from ..state import AppState, Selection
from .edits import declared, light_named, record, say, set_attr, unique_name, vec
from .edits import flag as boolean


def add_light(state: AppState, directional: bool = False) -> str:
    """Add a white light (a point light above the view's target, or a directional one from
    above); selects and returns its name."""
    name = unique_name(state.project, "light")
    t = state.view.camera.target
    pos = (0.3, 1.0, 0.4, 0.0) if directional else (t[0] + 2.0, t[1] + 4.0, t[2] + 2.0, 1.0)
    record(state, f"add {name}")
    state.project.lights.append(LightSpec(name=name, position=pos))
    state.selection = Selection("light", name)
    state.changed()
    return name


def set_light_position(state: AppState, name: str, xyz) -> bool:
    """A point light's position, or a directional light's direction towards the light."""
    li = light_named(state, name)
    v = vec(xyz, 3, "light position")
    if li.directional and not any(v):
        raise ValueError("a directional light needs a non-zero direction")
    return set_attr(state, li, "position", (*v, li.position[3]), f"move {name}",
                ("light position", name))


def set_light_directional(state: AppState, name: str, directional) -> bool:
    """Switch between a point light (w = 1) and a directional one (w = 0, xyz the direction
    towards the light; a zero xyz becomes straight up)."""
    li = light_named(state, name)
    directional = boolean(directional, "directional")
    xyz = li.position[:3]
    if directional and not any(xyz):
        xyz = (0.0, 1.0, 0.0)
    changed = set_attr(state, li, "position", (*xyz, 0.0 if directional else 1.0),
                       f"{'directional' if directional else 'point'} {name}")
    if changed:  # in the same undo step: the size of the other kind of light goes
        li.radius, li.angle_deg = (0.0, li.angle_deg) if directional else (li.radius, 0.0)
    return changed


#: how a light field is named in its refusal and its undo step's merge key
_LABELS = {"color": "light color"}


def set_light(state: AppState, name: str, key: str, value) -> bool:
    """Light field ``key`` (``color``, ``intensity``, ``radius``, ``angle_deg``, ``samples``,
    any declared in :class:`~editor.scene.LightSpec` but the name and position, which have
    edits of their own), checked as the project file checks it; a radius on a directional
    light or an angle on a point light is a ValueError (SPEC "Soft shadows")."""
    li = light_named(state, name)
    if key in ("name", "position"):
        raise ValueError(f"set a light's {key} with its own edit")
    if key == "radius" and li.directional:
        raise ValueError("a directional light has an angle_deg, not a radius")
    if key == "angle_deg" and not li.directional:
        raise ValueError("a point light has a radius, not an angle_deg")
    what = _LABELS.get(key, key)
    new = declared(LightSpec, key, value, what)
    words = key.removesuffix("_deg").replace("_", " ")
    if not set_attr(state, li, key, new, f"{words} of {name}", (what, name)):
        return False
    state.status = f"{name}: {words} {say(new)}"  # the undo step's name has no value
    return True


def set_light_color(state: AppState, name: str, color) -> bool:
    return set_light(state, name, "color", color)


def set_light_intensity(state: AppState, name: str, intensity) -> bool:
    return set_light(state, name, "intensity", intensity)


def set_light_size(state: AppState, name: str, *, radius=None, angle_deg=None,
                   samples=None) -> bool:
    """An area light's size (SPEC "Soft shadows"): a point light's ``radius`` (scene units),
    a directional light's ``angle_deg`` (its angular radius), the ``samples`` k its shadows
    are cast from; 0 makes it a hard light again (:func:`set_light` for each one given)."""
    changed = False
    for attr, value in (("radius", radius), ("angle_deg", angle_deg), ("samples", samples)):
        if value is not None:
            changed |= set_light(state, name, attr, value)
    return changed

