"""glTF documents for the tests, built in memory (real files written where a test needs)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from planefx.editor.gltf_write import GlbBuilder, mesh_glb


def triangle_soup(n: int = 1):
    """``n`` triangles side by side in the z = 0 plane, facing +z, with UVs."""
    base = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    p = np.concatenate([base + [2.0 * i, 0, 0] for i in range(n)])
    normals = np.tile([0.0, 0.0, 1.0], (len(p), 1))
    uvs = p[:, :2] / max(p[:, 0].max(), 1.0)
    return p, normals, uvs


def glb_with(nodes: list[dict], mesh_triangles: int = 1, **extra) -> bytes:
    """A GLB of one mesh (``mesh_triangles`` triangles) and the given ``nodes`` (scene: the
    parentless ones); ``extra`` top-level JSON merged in."""
    b = GlbBuilder()
    b.mesh(*triangle_soup(mesh_triangles))
    for n in nodes:
        b.add("nodes", n)
    kids = {k for n in nodes for k in n.get("children", [])}
    b.add("scenes", {"nodes": [i for i in range(len(nodes)) if i not in kids]})
    b.doc["scene"] = 0
    b.doc.update(extra)
    return b.glb()


def write(path: Path, data) -> Path:
    """Write bytes, or a JSON document as text; returns ``path``."""
    path.write_bytes(data if isinstance(data, bytes) else json.dumps(data).encode())
    return path


def gltf_json(**top) -> dict:
    """A minimal .gltf document (one triangle in a data: URI) with ``top`` merged in."""
    import base64
    p = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], "<f4")
    doc = {"asset": {"version": "2.0"},
           "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,"
                        + base64.b64encode(p.tobytes()).decode()}],
           "bufferViews": [{"buffer": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    doc.update(top)
    return doc


__all__ = ["triangle_soup", "glb_with", "write", "gltf_json", "mesh_glb"]
