"""Budgets checked before anything is allocated for what a file says (issue 27 item 2): a
project's values and keys counted on its text before it is decoded (``json_items``), its
objects and lights counted before anything walks them, and a mesh file's header checked
against its body and the budgets before trimesh reads it."""
from __future__ import annotations

import json
import struct
import subprocess
import sys
import time

import numpy as np
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from planefx.passes.validate import json_items

from hostile_cases import ROOT, minimal, refused, rendered, run_cli, with_mesh, write_project


def render(p, *more):
    return run_cli("render", p, "-o", p.parent / "o.png", *more)


def _walk_count(v) -> int:
    """Values and keys of decoded JSON, an empty container counting one (json_items's rule)."""
    if isinstance(v, dict):
        return 1 + sum(1 + _walk_count(x) for x in v.values()) + (not v)
    if isinstance(v, list):
        return 1 + sum(_walk_count(x) for x in v) + (not v)
    return 1


_text = st.text(alphabet=st.sampled_from('ab,:[]{}"\\ \n\u00e9'), max_size=6)
_json = st.recursive(st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False,
                     allow_infinity=False) | _text,
                     lambda kids: st.lists(kids, max_size=4)
                     | st.dictionaries(_text, kids, max_size=4), max_leaves=30)


@settings(max_examples=300, deadline=None)
@given(_json, st.booleans())
def test_json_items_counts_values_and_keys_exactly(doc, indent):
    text = json.dumps(doc, indent=1 if indent else None, ensure_ascii=not indent)
    assert json_items(text) == _walk_count(doc)


def test_json_items_with_and_without_escapes():
    for doc in [{"a": "x,:[{", "": "", "b": ["", ",", {"": ""}, [], {}]}, [["", ""], ":"],
                {"k\"": "v\\,", "e": "\u00e9,"}, "", 0, [[[[]]]]]:
        text = json.dumps(doc)
        assert json_items(text) == _walk_count(doc), text


def _peak_loading(path, *limits) -> tuple[str, float, float]:
    """(the refusal, seconds, peak MB of the whole process) of loading ``path`` in a fresh
    interpreter through the Python API (its VmHWM: ru_maxrss would count the pytest process it was started from)."""
    code = ("import sys, time\n"
            "from planefx.editor.project import ProjectError, load_project\n"
            "from planefx.passes.limits import DEFAULT_LIMITS\n"
            "limits = DEFAULT_LIMITS.with_overrides(sys.argv[2:])\n"
            "t = time.perf_counter()\n"
            "try:\n    load_project(sys.argv[1], limits=limits)\n    line = 'loaded'\n"
            "except ProjectError as e:\n    line = str(e)\n"
            "dt = time.perf_counter() - t\n"
            "print(line); print(dt)\n"
            "hwm = [w for w in open('/proc/self/status') if w.startswith('VmHWM')][0]\n"
            "print(int(hwm.split()[1]) / 1024)\n")
    out = subprocess.run([sys.executable, "-c", code, str(path), *limits], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    line, dt, mb = out.stdout.splitlines()
    return line, float(dt), float(mb)


def test_five_million_empty_objects_under_an_unknown_key(tmp_path):
    p = tmp_path / "p.json"
    text = json.dumps(minimal())[:-1] + ', "junk": [' + ",".join(["{}"] * 5_000_000) + "]}"
    p.write_text(text)
    assert p.stat().st_size < 16 << 20  # within project_bytes
    line, dt, mb = _peak_loading(p)
    assert line == (f"{p}: 10000043 JSON values and keys, over the json_items budget of "
                    f"250000 (raise it with limits=planefx.Limits(json_items=N))")
    assert dt < 2 and mb < 200, (dt, mb)
    refused(render(p), "over the json_items budget", "--limit json_items=N")


def test_330000_plane_objects(tmp_path):
    planes = [{"name": f"p{i}", "mesh": {"primitive": "plane"}} for i in range(330_000)]
    p = write_project(tmp_path, json.dumps(minimal(objects=planes), separators=(",", ":")))
    assert p.stat().st_size < 16 << 20
    line, dt, mb = _peak_loading(p)
    assert "2310" in line and "over the json_items budget of 250000" in line, line
    assert dt < 2 and mb < 200, (dt, mb)
    line, dt, mb = _peak_loading(p, "json_items=10000000")  # then the objects budget
    assert line == (f"{p}: $.objects: 330000 objects, over the objects budget of 2000 "
                    f"(raise it with limits=planefx.Limits(objects=N))")
    assert dt < 4 and mb < 400, (dt, mb)


def test_a_project_at_the_objects_budget_renders_in_a_fresh_process(tmp_path):
    """2000 planes (every budget met): the whole ``planefx render`` command, interpreter start
    included, renders them; the bound is generous (docs/limits.md has the real figure)."""
    planes = [{"name": f"p{i}", "mesh": {"primitive": "plane", "size": [0.1, 0.1]},
               "transform": {"translation": [i % 70 * 0.12 - 4, 0, i // 70 * 0.12 - 4]}}
              for i in range(2000)]
    p = write_project(tmp_path, minimal(objects=planes))
    t0 = time.monotonic()
    out = subprocess.run([sys.executable, "-m", "planefx", "render", str(p), "-o",
                          str(tmp_path / "o.png"), "--size", "320x180"], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    dt = time.monotonic() - t0
    assert out.returncode == 0 and out.stderr == "", out.stderr
    assert (tmp_path / "o.png").is_file()
    assert dt < 10, dt


def test_the_objects_budget_can_be_raised(tmp_path):
    objects = [{"name": f"b{i}", "mesh": {"primitive": "box"}} for i in range(3)]
    p = write_project(tmp_path, minimal(objects=objects))
    refused(render(p, "--limit", "objects=2"), "$.objects: 3 objects, over the objects "
                                               "budget of 2 (raise it with --limit objects=N)")
    rendered(render(p, "--limit", "objects=3"), tmp_path / "o.png")
    refused(render(p, "--limit", "json_items=20"), "over the json_items budget of 20")


def test_many_lights_are_refused_before_they_are_walked(tmp_path):
    p = write_project(tmp_path, minimal(lights=[{}] * 200_000))
    t0 = time.monotonic()
    refused(render(p, "--limit", "json_items=1000000"), "$.lights: at most 16 lights are "
                                                        "supported, got 200000")
    assert time.monotonic() - t0 < 5


# --- mesh files -----------------------------------------------------------------------------

PLY_TRI = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
           "property float z\nelement face {faces}\nproperty list uchar int vertex_indices\n"
           "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")


def test_an_ascii_ply_that_promises_two_billion_faces_and_holds_one(tmp_path):
    (tmp_path / "m.ply").write_text(PLY_TRI.format(faces=2_000_000_000))
    refused(render(with_mesh(tmp_path, "m.ply")), "$.objects[0].mesh.file: 'm.ply' is "
            "truncated: its header promises 3 vertex, 2000000000 face (a line each), at most "
            "5 lines follow it")
    (tmp_path / "m.ply").write_text(PLY_TRI.format(faces=1))
    rendered(render(with_mesh(tmp_path, "m.ply")), tmp_path / "o.png")


def _binary_ply(n_vertices: int, n_faces: int, faces: np.ndarray, vertices: np.ndarray) -> bytes:
    head = (f"ply\nformat binary_little_endian 1.0\nelement vertex {n_vertices}\n"
            f"property float x\nproperty float y\nproperty float z\nelement face {n_faces}\n"
            f"property list uchar int vertex_indices\nend_header\n").encode()
    body = vertices.astype("<f4").tobytes() + b"".join(
        struct.pack("<B3i", 3, *f) for f in faces)
    return head + body


def test_a_binary_ply_is_measured_against_its_header(tmp_path):
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    f = np.array([[0, 1, 2]])
    (tmp_path / "m.ply").write_bytes(_binary_ply(3, 1, f, v))
    rendered(render(with_mesh(tmp_path, "m.ply")), tmp_path / "o.png")
    (tmp_path / "m.ply").write_bytes(_binary_ply(2_000_000_000, 1, f, v))
    refused(render(with_mesh(tmp_path, "m.ply")), "'m.ply' is truncated: its header promises "
            "2000000000 vertex, 1 face (at least 24000000001 bytes), 49 bytes follow it")
    big = trimesh.creation.icosphere(subdivisions=2)  # 320 faces, exported whole
    (tmp_path / "m.ply").write_bytes(big.export(file_type="ply", encoding="binary"))
    refused(render(with_mesh(tmp_path, "m.ply"), "--limit", "mesh_triangles=100"),
            "'m.ply' has 320 faces (at least one triangle each), over the mesh_triangles "
            "budget of 100")
    rendered(render(with_mesh(tmp_path, "m.ply")), tmp_path / "o.png")


def test_obj_off_and_stl_counts(tmp_path):
    quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n"
    (tmp_path / "m.obj").write_text(quad)
    refused(render(with_mesh(tmp_path, "m.obj"), "--limit", "mesh_triangles=1"),
            "'m.obj' has 2 faces (at least one triangle each), over the mesh_triangles budget")
    (tmp_path / "m.off").write_text("OFF\n3 2000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    refused(render(with_mesh(tmp_path, "m.off")), "'m.off' is truncated: its header "
            "promises 3 vertices and 2000000000 faces")
    (tmp_path / "m.stl").write_bytes(b"\0" * 80 + struct.pack("<I", 4_000_000_000))
    refused(render(with_mesh(tmp_path, "m.stl")), "'m.stl' has 4000000000 triangles, over "
            "the mesh_triangles budget of 350000")
    (tmp_path / "m.stl").write_bytes(trimesh.creation.box().export(file_type="stl"))
    rendered(render(with_mesh(tmp_path, "m.stl")), tmp_path / "o.png")
