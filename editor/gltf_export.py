"""planefx project → glTF 2.0 binary (``planefx export``).

One node per object (translation, rotation quaternion, scale), one glTF mesh per (mesh,
material) sharing the mesh's accessors (non-indexed float32 ``POSITION``, ``NORMAL``,
``TEXCOORD_0``: the mesh's UVs or the default mapping, so other tools show textures as planefx
does), one material per distinct material (``baseColorFactor`` = colour and alpha,
``alphaMode`` BLEND when alpha < 1 or the texture has alpha, else OPAQUE; ``doubleSided``, as
planefx shades both sides; mirrors metallic 1, roughness 0, others metallic 0, roughness 1),
textures embedded with their sampler (wrap, the filter for both mag and min: no mipmaps),
``KHR_lights_punctual`` point and directional lights, and the camera.

What glTF has no word for is kept in ``extras.planefx`` (other tools ignore it, planefx's
import reads it back): each object's exact ``transform`` (degrees) and its mirror, receiver
and shadow flags, a light's exact position and area size, the camera's target, and the
scene's background, ambient and pass settings. So export then import renders the same image.
"""
from __future__ import annotations

import math

import numpy as np

from planefx.passes import math3d
from planefx.passes.limits import DEFAULT_LIMITS, Limits

from . import meshes
from .gltf_write import GlbBuilder
from .inputs import mesh_path, read_bounded
from .project import camera_json, light_json, project_to_json
from .scene import Project
from .textures import load_texture

__all__ = ["export_glb", "quaternion_of"]

_WRAP = {"repeat": 10497, "clamp": 33071}
_FILTER = {"linear": 9729, "nearest": 9728}
_LIGHTS = "KHR_lights_punctual"


def quaternion_of(r: np.ndarray) -> list[float]:
    """The unit quaternion (x, y, z, w) of the rotation matrix ``r`` (3, 3)."""
    t = np.trace(r)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 1e-300))
        q = [0.0] * 4
        q[i] = s / 4
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
        q[3] = (r[k, j] - r[j, k]) / s
    q = np.array(q)
    return [float(x) for x in q / np.linalg.norm(q)]


def _frame(z, up_hint=(0.0, 1.0, 0.0)) -> np.ndarray:
    """A rotation whose +Z is ``z`` (and +Y as near ``up_hint`` as it can be)."""
    z = np.asarray(z, dtype=np.float64) / np.linalg.norm(z)
    hint = np.asarray(up_hint, dtype=np.float64)
    if abs(z @ hint) > 0.999:
        hint = np.array([1.0, 0.0, 0.0])
    x = np.cross(hint, z)
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def export_glb(project: Project, *, limits: Limits = DEFAULT_LIMITS) -> tuple[bytes, list[str]]:
    """``(GLB bytes, summary lines)`` of ``project`` (see the module)."""
    b = GlbBuilder()
    base = project.base_dir
    views: dict[str, dict] = {}   # mesh key -> attributes
    gmeshes: dict[tuple, int] = {}
    materials: dict[tuple, int] = {}
    images: dict[str, int] = {}
    roots = []
    for obj in project.objects:
        mesh = meshes.build_mesh(obj.mesh, base, limits=limits)
        attrs = views.get(mesh.key)
        if attrs is None:
            attrs = views[mesh.key] = {
                "POSITION": b.floats(mesh.positions, bounds=True),
                "NORMAL": b.floats(mesh.normals), "TEXCOORD_0": b.floats(mesh.texcoords)}
        mat = _material(b, project, obj, base, limits, materials, images)
        key = (mesh.key, mat)
        if key not in gmeshes:
            gmeshes[key] = b.add("meshes", {"primitives": [
                {"attributes": dict(attrs), "mode": 4, "material": mat}]})
        t = obj.transform
        m = math3d.model_matrix(t.translation, [math.radians(a) for a in t.rotation_deg],
                                (1.0, 1.0, 1.0))
        flags = {"mirror": obj.mirror, "shadow_receiver": obj.shadow_receiver}
        if obj.casts_shadow is not None:
            flags["casts_shadow"] = obj.casts_shadow
        roots.append(b.add("nodes", {
            "name": obj.name, "mesh": gmeshes[key],
            "translation": list(t.translation), "rotation": quaternion_of(m[:3, :3]),
            "scale": list(t.scale),
            "extras": {"planefx": {"transform": {"translation": list(t.translation),
                                                 "rotation_deg": list(t.rotation_deg),
                                                 "scale": list(t.scale)}, **flags}}}))
    lights = []
    for li in project.lights:
        kind = "directional" if li.directional else "point"
        light = {"type": kind, "name": li.name, "color": list(li.color),
                 "intensity": li.intensity}
        lights.append(light)
        node = {"name": li.name, "extensions": {_LIGHTS: {"light": len(lights) - 1}},
                "extras": {"planefx": {"light": light_json(li)}}}
        if kind == "point":
            node["translation"] = list(li.position[:3])
        else:
            node["rotation"] = quaternion_of(_frame(li.position[:3]))
        roots.append(b.add("nodes", node))
    if lights:
        b.doc["extensions"] = {_LIGHTS: {"lights": lights}}
        b.doc["extensionsUsed"] = [_LIGHTS]
    roots.append(_camera(b, project))
    b.add("scenes", {"nodes": roots})
    b.doc["scene"] = 0
    whole = project_to_json(project)
    b.doc["extras"] = {"planefx": {"background": whole["background"],
                                   "ambient": whole["ambient"], "passes": whole["passes"]}}
    summary = [f"{len(project.objects)} objects, {len(lights)} lights, the camera, "
               f"{len(images)} textures, {len(views)} meshes"]
    if any(o.mirror or o.shadow_receiver for o in project.objects):
        summary.append("mirrors and shadow receivers are kept in extras.planefx (glTF has "
                       "no word for them; mirrors are written metallic 1, roughness 0)")
    if any(li.area for li in project.lights):
        summary.append("area-light sizes are kept in extras.planefx (KHR_lights_punctual "
                       "lights are points)")
    summary.append("background, ambient and pass settings are kept in extras.planefx")
    return b.glb(), summary


def _material(b: GlbBuilder, project, obj, base, limits, materials: dict,
              images: dict) -> int:
    m = obj.material
    tex = None
    if m.texture is not None:
        tex = load_texture(m.texture, base, wrap=m.wrap, filter=m.filter, limits=limits)
    blend = m.alpha < 1.0 or (tex is not None and tex.has_alpha)
    key = (tuple(m.color), m.alpha, m.texture, m.wrap, m.filter, obj.mirror)
    if key in materials:
        return materials[key]
    pbr = {"baseColorFactor": [*m.color, m.alpha], "metallicFactor": 1.0 if obj.mirror else 0.0,
           "roughnessFactor": 0.0 if obj.mirror else 1.0}
    if tex is not None:
        if m.texture not in images:
            data = read_bounded(mesh_path(m.texture, base, allow_outside=True),
                                "texture_bytes", limits)
            mime = "image/jpeg" if data[:3] == b"\xff\xd8\xff" else "image/png"
            images[m.texture] = b.add("images", {"bufferView": b.view(data), "mimeType": mime})
        sampler = b.add("samplers", {"wrapS": _WRAP[m.wrap], "wrapT": _WRAP[m.wrap],
                                     "magFilter": _FILTER[m.filter],
                                     "minFilter": _FILTER[m.filter]})
        pbr["baseColorTexture"] = {"index": b.add("textures", {"source": images[m.texture],
                                                               "sampler": sampler})}
    materials[key] = b.add("materials", {
        "name": f"{obj.name} material", "pbrMetallicRoughness": pbr,
        "alphaMode": "BLEND" if blend else "OPAQUE", "doubleSided": True})
    return materials[key]


def _camera(b: GlbBuilder, project: Project) -> int:
    c = project.camera
    view = math3d.look_at(c.eye, c.target, c.up)
    world = np.linalg.inv(view)
    w, h = c.size
    cam = b.add("cameras", {"type": "perspective", "perspective": {
        "yfov": math.radians(c.fov_y_deg), "aspectRatio": w / h, "znear": c.near,
        "zfar": c.far}})
    return b.add("nodes", {"name": "camera", "camera": cam, "translation": list(c.eye),
                           "rotation": quaternion_of(world[:3, :3]),
                           "extras": {"planefx": {"camera": camera_json(c)}}})
