"""Hostile glTF: refused with one line naming the JSON path, before anything is allocated."""
from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "editor"))
from gltfdocs import glb_with, gltf_json, write  # noqa: E402

from planefx.editor.gltf import GltfError, open_gltf
from planefx.editor.gltf_scene import instances
from planefx.passes.limits import DEFAULT_LIMITS, Limits


def refused(path, limits=DEFAULT_LIMITS) -> str:
    with pytest.raises(GltfError) as e:
        open_gltf(path, limits=limits)
    line = str(e.value)
    assert "\n" not in line and line.startswith(str(path))
    return line


def test_an_accessor_larger_than_its_buffer_view(tmp_path):
    doc = gltf_json()
    doc["accessors"][0]["count"] = 10 ** 12
    line = refused(write(tmp_path / "a.gltf", doc))
    assert "$.accessors[0].count" in line and "bufferView 0 has 36" in line


def test_a_buffer_view_outside_its_buffer(tmp_path):
    doc = gltf_json()
    doc["bufferViews"][0]["byteOffset"] = 1 << 40
    assert "$.bufferViews[0]" in refused(write(tmp_path / "a.gltf", doc))


def test_a_buffer_claiming_a_gigabyte(tmp_path):
    doc = gltf_json()
    doc["buffers"][0]["byteLength"] = 1 << 30
    assert "mesh_bytes budget" in refused(write(tmp_path / "a.gltf", doc))


def test_a_data_uri_over_budget_is_not_decoded(tmp_path):
    doc = gltf_json()
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + "A" * 40_000
    # the file holding it is over the budget: refused from its size, before it is read
    assert "mesh_bytes budget" in refused(write(tmp_path / "a.gltf", doc),
                                          Limits(mesh_bytes=20_000))
    doc["images"] = [{"uri": "data:image/png;base64," + "A" * 40_000}]
    opened = open_gltf(write(tmp_path / "b.gltf", doc), limits=Limits(texture_bytes=20_000))
    with pytest.raises(GltfError, match=r"\$\.images\[0\]\.uri: .*texture_bytes budget"):
        opened.image_bytes(0)


@pytest.mark.parametrize("uri", ["../secret.bin", "%2E%2E/secret.bin", "/etc/passwd",
                                 "file:///etc/passwd", "sub/../../secret.bin"])
def test_uris_outside_the_folder(tmp_path, uri):
    (tmp_path / "secret.bin").write_bytes(b"\0" * 64)
    (tmp_path / "in").mkdir()
    doc = gltf_json()
    doc["buffers"][0]["uri"] = uri
    assert "$.buffers[0].uri" in refused(write(tmp_path / "in" / "a.gltf", doc))


@pytest.mark.parametrize("nodes, words", [
    ([{"children": [0]}], "its own child"),
    ([{"children": [1]}, {"children": [0]}], "cycle"),
    ([{"children": [2]}, {"children": [2]}, {"mesh": 0}], "two parents"),
    ([{"children": [7]}], "nodes[0].children[0]"),
])
def test_node_graphs_that_are_not_trees(tmp_path, nodes, words):
    doc = gltf_json(nodes=nodes, scenes=[{"nodes": [0]}])
    assert words in refused(write(tmp_path / "a.gltf", doc))


def test_one_mesh_instanced_by_20000_nodes_is_counted(tmp_path):
    data = glb_with([{"mesh": 0}] * 20_000, mesh_triangles=100)
    assert len(data) < 1_100_000
    path = write(tmp_path / "many.glb", data)
    line = refused(path, Limits(objects=20_000))
    assert "scene_triangles budget" in line and "2000000 triangles" in line
    # each node is transformed on its own: the nodes walked count as objects
    assert refused(path).endswith("$.nodes: 20000 nodes in the scene, over the objects budget "
                                  "of 2000 (raise it with limits=planefx.Limits(objects=N))")


def test_3000_nested_nodes_open_fast(tmp_path):
    nodes = [{"children": [i + 1], "translation": [0.001, 0, 0]} for i in range(2999)]
    nodes.append({"mesh": 0})
    path = write(tmp_path / "deep.glb", glb_with(nodes))
    assert path.stat().st_size < 150_000
    start = time.perf_counter()
    doc = open_gltf(path, limits=Limits(objects=3000))
    (node, world), = [x for x in instances(doc) if x[0] == 2999]
    assert time.perf_counter() - start < 5.0  # seconds; no recursion, no quadratic walk
    assert world[0, 3] == pytest.approx(2.999)


def test_a_glb_whose_header_lies(tmp_path):
    data = bytearray(glb_with([{"mesh": 0}]))
    data[8:12] = (len(data) + 100).to_bytes(4, "little")
    assert "header says" in refused(write(tmp_path / "a.glb", bytes(data)))
