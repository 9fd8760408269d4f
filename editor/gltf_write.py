"""Writing glTF 2.0 binaries (``.glb``): one BIN chunk, float32 vertex data.

:class:`GlbBuilder` collects the JSON and the binary data of a document; :func:`mesh_glb`
is the one-mesh file the import writes into ``meshes/`` (a triangle soup: ``POSITION``,
``NORMAL``, ``TEXCOORD_0``, no indices, one node), which the project loader reads back
exactly (:func:`editor.gltf_scene.mesh_file_soup`: float32 values, no vertex merging).
"""
from __future__ import annotations

import numpy as np

from .gltf_container import glb_bytes

__all__ = ["GlbBuilder", "mesh_glb"]

_FLOAT, _ARRAY_BUFFER = 5126, 34962


class GlbBuilder:
    """A glTF document being built: ``doc`` (the JSON) and the BIN chunk's pieces."""

    def __init__(self, generator: str = "planefx"):
        self.doc: dict = {"asset": {"version": "2.0", "generator": generator},
                          "buffers": [], "bufferViews": [], "accessors": []}
        self._chunks: list[bytes] = []
        self._size = 0

    def view(self, data: bytes, target: int | None = None) -> int:
        """A bufferView of ``data`` (aligned to 4 bytes); its index."""
        pad = -self._size % 4
        if pad:
            self._chunks.append(b"\0" * pad)
            self._size += pad
        v = {"buffer": 0, "byteOffset": self._size, "byteLength": len(data)}
        if target is not None:
            v["target"] = target
        self._chunks.append(data)
        self._size += len(data)
        self.doc["bufferViews"].append(v)
        return len(self.doc["bufferViews"]) - 1

    def floats(self, array: np.ndarray, *, bounds: bool = False) -> int:
        """A float32 VEC2/VEC3 accessor of ``array`` (N, 2|3); ``bounds`` writes min and max
        (glTF requires them for POSITION)."""
        a = np.ascontiguousarray(array, dtype="<f4")
        acc = {"bufferView": self.view(a.tobytes(), _ARRAY_BUFFER), "componentType": _FLOAT,
               "count": len(a), "type": f"VEC{a.shape[1]}"}
        if bounds:
            acc["min"] = [float(x) for x in a.min(axis=0)]
            acc["max"] = [float(x) for x in a.max(axis=0)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def mesh(self, positions, normals, uvs=None, material: int | None = None,
             name: str = "") -> int:
        """A mesh of one non-indexed triangle primitive; its index."""
        attrs = {"POSITION": self.floats(positions, bounds=True),
                 "NORMAL": self.floats(normals)}
        if uvs is not None:
            attrs["TEXCOORD_0"] = self.floats(uvs)
        prim = {"attributes": attrs, "mode": 4}
        if material is not None:
            prim["material"] = material
        mesh = {"primitives": [prim], **({"name": name} if name else {})}
        self.doc.setdefault("meshes", []).append(mesh)
        return len(self.doc["meshes"]) - 1

    def add(self, table: str, entry: dict) -> int:
        """Append ``entry`` to the document's ``table`` (nodes, materials, ...); its index."""
        self.doc.setdefault(table, []).append(entry)
        return len(self.doc[table]) - 1

    def glb(self) -> bytes:
        """The GLB bytes (empty tables left out)."""
        binary = b"".join(self._chunks)
        doc = {k: v for k, v in self.doc.items() if v != []}
        if binary:
            doc["buffers"] = [{"byteLength": len(binary)}]
        return glb_bytes(doc, binary)


def mesh_glb(positions, normals, uvs=None) -> bytes:
    """The one-mesh GLB of a soup (see the module)."""
    b = GlbBuilder()
    b.add("nodes", {"mesh": b.mesh(positions, normals, uvs)})
    b.add("scenes", {"nodes": [0]})
    b.doc["scene"] = 0
    return b.glb()
