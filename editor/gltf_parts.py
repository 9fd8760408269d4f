"""The parts of a glTF import besides meshes and materials: ``KHR_lights_punctual`` lights
(:func:`lights_of`), the camera (:func:`camera_of`) and the summary of what planefx drops
(:class:`Dropped`: each feature named once, with how often it occurs).
"""
from __future__ import annotations

import math

import numpy as np

from planefx.passes.validate import At, InputError

from .gltf import Document
from .project import parse_light
from .scene import CameraSpec, LightSpec

__all__ = ["Dropped", "lights_of", "camera_of", "READ_ATTRIBUTES", "READ_EXTENSIONS"]

#: vertex attributes read (the others are named in the summary)
READ_ATTRIBUTES = ("POSITION", "NORMAL", "TEXCOORD_0")
#: extensions read
READ_EXTENSIONS = ("KHR_lights_punctual",)
_LIGHTS = "KHR_lights_punctual"


class Dropped:
    """Features of a document planefx does not use, each counted under one name."""

    def __init__(self, doc: Document):
        self._counts: dict[str, int] = {}
        self._notes: list[str] = []
        j = doc.json
        for key, what in (("animations", "animations"), ("skins", "skins")):
            if j.get(key):
                self.add(what, len(j[key]))
        if len(j.get("scenes") or []) > 1:
            self.add("scenes other than the default one", len(j["scenes"]) - 1)
        for ext in j.get("extensionsUsed") or []:
            if ext not in READ_EXTENSIONS:
                self.add(f"extension {ext}")
        for s in j.get("samplers") or []:
            if s.get("minFilter") not in (None, 9728, 9729):
                self.add("mipmap filters (minFilter; textures are sampled without mipmaps)")
            if s.get("wrapS", 10497) != s.get("wrapT", 10497):
                self.add("different wrapS and wrapT (wrapS used for both)")
            if 33648 in (s.get("wrapS"), s.get("wrapT")):
                self.add("mirrored repeat (read as repeat)")
        if j.get("materials"):
            self.add("metallic-roughness shading (planefx shades diffuse; metallic and "
                     "roughness only find mirrors)")

    def add(self, what: str, n: int = 1) -> None:
        self._counts[what] = self._counts.get(what, 0) + n

    def note(self, text: str) -> None:
        """Something made up for the user to know (not a dropped feature)."""
        self._notes.append(text)

    def primitive(self, prim: dict) -> None:
        for name in prim.get("attributes", {}):
            if name not in READ_ATTRIBUTES:
                self.add(f"vertex attribute {name}")
        if prim.get("targets"):
            self.add("morph targets")

    def material(self, doc: Document, index, mat) -> None:
        for name in mat.unused:
            self.add(f"material {name}")
        if index is not None and not doc.json["materials"][index].get("doubleSided", False):
            self.add("doubleSided false (planefx shades both sides)")
        if mat.mode == "MASK":
            self.add("alphaMode MASK (alpha thresholded at alphaCutoff, drawn as transparent)")

    def lines(self) -> list[str]:
        """``note: ...`` lines, then ``dropped: WHAT (N)`` per feature, in the order met."""
        return [f"note: {text}" for text in self._notes] + [
            f"dropped: {what}" + (f" ({n})" if n > 1 else "") for what, n in self._counts.items()]


def lights_of(doc: Document, insts, drop: Dropped) -> list[LightSpec]:
    """The ``KHR_lights_punctual`` lights of the scene's nodes: point lights at the node's
    origin, directional lights towards the node's +Z (they shine along −Z); spot lights
    become point lights. Colour and intensity are kept as given (planefx's intensity has no
    unit: candela and lux are read as that factor); ``range`` is dropped."""
    table = ((doc.json.get("extensions") or {}).get(_LIGHTS) or {}).get("lights") or []
    out = []
    for node, world in insts:
        ref = ((doc.json["nodes"][node].get("extensions") or {}).get(_LIGHTS) or {})
        if "light" not in ref:
            continue
        a = doc.at("nodes", node, "extensions", _LIGHTS, "light")
        i = At(doc.file, a.path, ref["light"]).integer(0, max(len(table) - 1, 0))
        if not table:
            a.fail("names a light, but the file defines none")
        light = table[i]
        la = doc.at("extensions", _LIGHTS, "lights", i)
        kind = At(doc.file, la.path + ".type", light.get("type")).choice(
            ("point", "directional", "spot"))
        color = At(doc.file, la.path + ".color", light.get("color", [1, 1, 1])).vector(
            3, lambda e: e.number(ge=0, le=1))
        intensity = At(doc.file, la.path + ".intensity", light.get("intensity", 1.0)).number(
            ge=0, max_abs=1e15)
        if kind == "spot":
            drop.add("spot light cones (spot lights imported as point lights)")
        if "range" in light:
            drop.add("light range (planefx lights do not fall off)")
        if kind == "directional":
            z = world[:3, 2] / (np.linalg.norm(world[:3, 2]) or 1.0)
            position = (*(float(v) for v in z), 0.0)
        else:
            position = (*(float(v) for v in world[:3, 3]), 1.0)
        spec = LightSpec(name=str(light.get("name") or doc.json["nodes"][node].get(
            "name") or f"light{len(out)}"), position=position, color=color,
            intensity=intensity)
        out.append(_own_light(doc, node, spec, len(out)))
    return out


def _own_light(doc: Document, node: int, spec: LightSpec, index: int) -> LightSpec:
    """planefx's own light an export stored (exact position, area size), while the node
    still puts it where it was; else ``spec``."""
    mine = ((doc.json["nodes"][node].get("extras") or {}).get("planefx") or {}).get("light")
    if not isinstance(mine, dict):
        return spec
    try:
        own = parse_light(At(doc.file, f"$.nodes[{node}].extras.planefx.light", mine), index)
    except InputError:
        return spec
    here = np.array(spec.position[:3])
    there = np.array(own.position[:3])
    if own.directional:
        there = there / np.linalg.norm(there)
    if own.directional != spec.directional or not np.allclose(here, there, rtol=1e-6,
                                                              atol=1e-9):
        return spec
    return own


def camera_of(doc: Document, insts, bounds, drop: Dropped) -> CameraSpec:
    """The first perspective camera of the scene's nodes (eye at the node's origin, looking
    along its −Z, up its +Y; the target at the depth of the scene's centre); without one,
    a view of the whole scene (``bounds`` (lo, hi) or None)."""
    cameras = doc.json.get("cameras") or []
    centre, diag = ((np.zeros(3), 1.0) if bounds is None else
                    ((bounds[0] + bounds[1]) / 2, float(np.linalg.norm(bounds[1] - bounds[0]))
                     or 1.0))
    found = None
    for node, world in insts:
        n = doc.json["nodes"][node]
        if "camera" not in n:
            continue
        cam = cameras[n["camera"]]
        if cam.get("type") != "perspective" or not isinstance(cam.get("perspective"), dict):
            drop.add("orthographic cameras")
        elif found is None:
            found = (n, world, cam["perspective"], doc.at("cameras", n["camera"], "perspective"))
        else:
            drop.add("cameras after the first perspective one")
    if found is None:
        drop.note("no perspective camera: made a view of the whole scene")
        return CameraSpec(eye=tuple(float(v) for v in centre + diag * np.array([0.6, 0.45, 0.8])),
                          target=tuple(float(v) for v in centre), near=diag / 1000,
                          far=diag * 10)
    node, world, p, pa = found
    yfov = At(doc.file, pa.path + ".yfov", p.get("yfov")).number(gt=0, lt=math.pi)
    znear = At(doc.file, pa.path + ".znear", p.get("znear")).number(gt=0, max_abs=1e15)
    eye = world[:3, 3]
    fwd = -world[:3, 2] / (np.linalg.norm(world[:3, 2]) or 1.0)
    up = world[:3, 1] / (np.linalg.norm(world[:3, 1]) or 1.0)
    depth = float((centre - eye) @ fwd)
    target = eye + fwd * (depth if depth > znear else 1.0)
    reach = float(np.linalg.norm(centre - eye)) + diag
    far = float(p["zfar"]) if isinstance(p.get("zfar"), (int, float)) else max(4 * reach,
                                                                               znear * 10)
    aspect = p.get("aspectRatio")
    size = (1280, 720)
    if isinstance(aspect, (int, float)) and aspect > 0:
        size = (int(min(max(round(720 * aspect), 1), 16384)), 720)
    spec = CameraSpec(eye=tuple(float(v) for v in eye), target=tuple(float(v) for v in target),
                      up=tuple(float(v) for v in up), fov_y_deg=math.degrees(yfov), near=znear,
                      far=max(far, znear * 1.001), size=size)
    mine = ((node.get("extras") or {}).get("planefx") or {}).get("camera")
    if isinstance(mine, dict):  # planefx's own values, stored by an export, if still true
        try:
            if not np.allclose(np.array(mine["eye"][:3], float), eye, rtol=1e-6, atol=1e-9):
                raise ValueError("moved since")
            spec.target = tuple(float(v) for v in mine["target"][:3])
            spec.up = tuple(float(v) for v in mine["up"][:3])
            spec.eye = tuple(float(v) for v in mine["eye"][:3])
            spec.fov_y_deg = float(mine["fov_y"])
            spec.size = tuple(int(v) for v in mine["size"][:2])
        except (KeyError, TypeError, ValueError):
            pass
    return spec
