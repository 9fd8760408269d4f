"""Build projects/gallery.glb (a glTF 2.0 scene made here, as another tool would) and import it
into projects/gallery.json (``planefx import --mirrors-from-planes``): a textured floor that is a
mirror and a shadow receiver, a checkered box, a glass whose texture alpha makes it
transparent in stripes, a point and a directional light and a perspective camera.

    .venv/bin/python scripts/make_gallery.py
"""
from __future__ import annotations

import io
import math
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from planefx.editor.gltf_export import quaternion_of
from planefx.editor.gltf_write import GlbBuilder
from planefx.passes import math3d

PROJECTS = Path(__file__).resolve().parents[1] / "projects"


def png(rgba: np.ndarray) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(rgba, "RGBA").save(buf, format="PNG")
    return buf.getvalue()


def marble(n: int = 64) -> np.ndarray:
    """Soft veined tiles (sRGB RGBA8), smooth enough for linear filtering."""
    y, x = np.mgrid[0:n, 0:n] / n
    vein = 0.5 + 0.5 * np.sin(2 * math.pi * (3 * x + 2 * np.sin(2 * math.pi * y)))
    tile = ((np.floor(4 * x) + np.floor(4 * y)) % 2)
    rgb = np.stack([150 + 60 * vein - 30 * tile, 140 + 50 * vein - 30 * tile,
                    130 + 40 * vein], axis=-1)
    return np.concatenate([rgb, np.full((n, n, 1), 255)], axis=-1).astype(np.uint8)


def checker(n: int = 8) -> np.ndarray:
    """An n x n checkerboard, one texel per square (nearest filtering keeps it crisp)."""
    on = (np.add.outer(np.arange(n), np.arange(n)) % 2).astype(bool)
    rgb = np.where(on[..., None], [230, 200, 60], [40, 60, 150])
    return np.concatenate([rgb, np.full((n, n, 1), 255)], axis=-1).astype(np.uint8)


def stripes(n: int = 32) -> np.ndarray:
    """Pale blue glass, alpha in horizontal bands from 0.2 to 0.8."""
    v = np.arange(n)[:, None] / n
    alpha = 255 * (0.5 + 0.3 * np.sin(2 * math.pi * 3 * v))
    rgba = np.zeros((n, n, 4))
    rgba[..., 0], rgba[..., 1], rgba[..., 2] = 170, 210, 240
    rgba[..., 3] = np.broadcast_to(alpha, (n, n))
    return rgba.round().astype(np.uint8)


def box(ext):
    """A box's 12 triangles (CCW from outside), flat normals, each face UV [0, 1]^2."""
    h = np.asarray(ext, float) / 2
    p, n, uv = [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            u_axis, v_axis = [(1, 2), (2, 0), (0, 1)][axis]
            normal = np.zeros(3)
            normal[axis] = sign
            corners = []
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                c = np.zeros(3)
                c[axis] = sign * h[axis]
                c[u_axis] = a * h[u_axis]
                c[v_axis] = b * h[v_axis] * sign
                corners.append((c, ((a + 1) / 2, (1 - b) / 2)))
            for i in (0, 1, 2, 0, 2, 3):
                p.append(corners[i][0])
                uv.append(corners[i][1])
                n.append(normal)
    p, n, uv = np.array(p), np.array(n), np.array(uv)
    tri = p.reshape(-1, 3, 3)
    face = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = np.einsum("ij,ij->i", face, n[::3]) < 0  # make every face CCW from outside
    order = np.arange(len(p)).reshape(-1, 3)
    order[flip] = order[flip][:, ::-1]
    o = order.ravel()
    return p[o], n[o], uv[o]


def plane(size):
    """A square in y = 0 facing +Y, UV [0, 2]^2 (the texture repeats twice)."""
    s = size / 2
    p = np.array([[-s, 0, -s], [-s, 0, s], [s, 0, s], [-s, 0, -s], [s, 0, s], [s, 0, -s]])
    uv = (p[:, [0, 2]] + s) / size * 2
    return p, np.tile([0.0, 1.0, 0.0], (6, 1)), uv


def build() -> bytes:
    b = GlbBuilder(generator="planefx scripts/make_gallery.py")
    sampler = {"linear": b.add("samplers", {"magFilter": 9729, "minFilter": 9729}),
               "nearest": b.add("samplers", {"magFilter": 9728, "minFilter": 9728,
                                             "wrapS": 33071, "wrapT": 33071})}

    def texture(rgba, filt):
        img = b.add("images", {"bufferView": b.view(png(rgba)), "mimeType": "image/png"})
        return b.add("textures", {"source": img, "sampler": sampler[filt]})

    floor_mat = b.add("materials", {"name": "polished marble", "pbrMetallicRoughness": {
        "baseColorTexture": {"index": texture(marble(), "linear")}, "metallicFactor": 1.0,
        "roughnessFactor": 0.05}, "doubleSided": True})
    box_mat = b.add("materials", {"name": "checker", "pbrMetallicRoughness": {
        "baseColorTexture": {"index": texture(checker(), "nearest")}, "metallicFactor": 0.0},
        "doubleSided": True})
    glass_mat = b.add("materials", {"name": "striped glass", "alphaMode": "BLEND",
                                    "pbrMetallicRoughness": {
                                        "baseColorTexture": {"index": texture(stripes(),
                                                                              "linear")},
                                        "metallicFactor": 0.0}, "doubleSided": True})
    floor = b.mesh(*plane(6.0), material=floor_mat, name="floor")
    cube = b.mesh(*box((1.0, 1.0, 1.0)), material=box_mat, name="checkered box")
    glass = b.mesh(*box((0.6, 1.4, 0.6)), material=glass_mat, name="glass")
    spin = quaternion_of(math3d.rotation_y(math.radians(30))[:3, :3])
    nodes = [
        b.add("nodes", {"name": "floor", "mesh": floor}),
        b.add("nodes", {"name": "box", "mesh": cube, "translation": [-0.9, 0.5, 0.2],
                        "rotation": spin}),
        b.add("nodes", {"name": "glass", "mesh": glass, "translation": [0.8, 0.7, 0.6]}),
        b.add("nodes", {"name": "lamp", "translation": [2.5, 5.0, 3.0],
                        "extensions": {"KHR_lights_punctual": {"light": 0}}}),
        b.add("nodes", {"name": "sky", "rotation": quaternion_of(
            (math3d.rotation_y(math.radians(-40)) @ math3d.rotation_x(math.radians(-50)))[:3, :3]),
            "extensions": {"KHR_lights_punctual": {"light": 1}}}),
    ]
    view = math3d.look_at(np.array([4.5, 3.2, 5.5]), np.array([0.0, 0.5, 0.0]),
                          np.array([0.0, 1.0, 0.0]))
    world = np.linalg.inv(view)
    cam = b.add("cameras", {"type": "perspective", "perspective": {
        "yfov": math.radians(40), "aspectRatio": 16 / 9, "znear": 0.1, "zfar": 60.0}})
    nodes.append(b.add("nodes", {"name": "camera", "camera": cam,
                                 "translation": [4.5, 3.2, 5.5],
                                 "rotation": quaternion_of(world[:3, :3])}))
    b.add("scenes", {"nodes": nodes})
    b.doc["scene"] = 0
    b.doc["extensionsUsed"] = ["KHR_lights_punctual"]
    b.doc["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "point", "color": [1.0, 0.95, 0.9], "intensity": 1.0},
        {"type": "directional", "color": [0.6, 0.7, 0.9], "intensity": 0.5}]}}
    return b.glb()


def main() -> int:
    from planefx.cli import main as cli
    (PROJECTS / "gallery.glb").write_bytes(build())
    return cli(["import", str(PROJECTS / "gallery.glb"), "-o", str(PROJECTS / "gallery.json"),
                "--mirrors-from-planes"])


if __name__ == "__main__":
    sys.exit(main())
