"""glTF import and export on real files: the gallery against the reference with every pass,
export then import rendering byte-identical, what the import keeps and drops, and the CLI."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from gltfdocs import glb_with, triangle_soup, write  # noqa: E402
from pixels import compare  # noqa: E402

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.gltf_export import export_glb
from planefx.editor.gltf_import import decompose, import_gltf
from planefx.editor.gltf_write import GlbBuilder
from planefx.editor.project import ProjectError, load_project
from planefx.passes import math3d

ROOT = Path(__file__).resolve().parents[2]
GALLERY = ROOT / "projects" / "gallery.json"


def imported(tmp_path, data: bytes, **kw):
    src = write(tmp_path / "scene.glb", data)
    out = import_gltf(src, tmp_path / "p.json", **kw)
    out.write()
    return out, load_project(tmp_path / "p.json")


def test_the_gallery_matches_the_reference_with_every_pass(make_renderer):
    project = load_project(GALLERY)
    assert any(o.mirror and o.material.texture for o in project.objects)
    frame = build_frame(project, size=(192, 108))
    assert any(it.transparent and it.alpha == 1.0 for it in frame.items)  # texture alpha
    img, _ = make_renderer().render(frame)
    c = compare(img, reference.render(frame))
    assert c.compared > 0.5 * 192 * 108, str(c)
    assert c.mismatch_fraction == 0, str(c)


@pytest.mark.parametrize("name", ["gallery", "showcase", "transparency", "soft"])
def test_export_then_import_renders_byte_identical(make_renderer, tmp_path, name):
    project = load_project(ROOT / "projects" / f"{name}.json")
    data, summary = export_glb(project)
    assert summary
    _, again = imported(tmp_path, data)
    renderer = make_renderer()
    a, _ = renderer.render(build_frame(project, size=(160, 90)))
    b, _ = renderer.render(build_frame(again, size=(160, 90)))
    assert np.array_equal(a, b)
    assert [o.name for o in again.objects] == [o.name for o in project.objects]
    assert again.camera == project.camera and again.lights == project.lights


def test_node_hierarchy_flattened_to_world_transforms(tmp_path):
    q = [0.0, math.sin(math.radians(15)), 0.0, math.cos(math.radians(15))]  # 30° about y
    nodes = [{"name": "parent", "translation": [1, 0, 0], "rotation": q, "scale": [2, 2, 2],
              "children": [1]},
             {"name": "child", "mesh": 0, "translation": [0, 1, 0]},
             {"name": "sheared", "mesh": 0, "matrix": [1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0,
                                                       0, 0, 0, 1]},
             {"name": "flipped", "mesh": 0, "scale": [-1, 1, 1]}]
    out, project = imported(tmp_path, glb_with(nodes))
    child = project.object("child")
    assert child.transform.translation == pytest.approx((1, 2, 0))
    assert child.transform.rotation_deg == pytest.approx((0, 30, 0))
    assert child.transform.scale == pytest.approx((2, 2, 2))
    assert project.object("sheared").transform.scale == (1, 1, 1)  # baked into its mesh
    frame = build_frame(project, size=(32, 32))
    flipped = next(it for it in frame.items if it.name == "flipped")
    tri = flipped.world_positions[:3]
    assert np.cross(tri[1] - tri[0], tri[2] - tri[0])[2] > 0  # still faces +z
    assert len([f for f in out.files if f.startswith("meshes/")]) == 3  # one shared, 2 baked


def test_decompose_round_trips_model_matrices():
    m = math3d.model_matrix((1, -2, 3), np.radians([10, -70, 120]), (0.5, 2, 3))
    t, r, s = decompose(m)
    assert np.allclose(math3d.model_matrix(t, np.radians(r), s), m, atol=1e-12)
    assert decompose(math3d.scaling((-1, 1, 1))) is None


def test_materials_lights_and_camera(tmp_path):
    b = GlbBuilder()
    for mode, alpha in (("BLEND", 0.4), ("OPAQUE", 0.4), ("MASK", 0.3)):
        b.add("materials", {"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, alpha]},
                            "alphaMode": mode, "emissiveFactor": [1, 0, 0]})
    for i in range(3):
        b.mesh(*triangle_soup(), material=i)
        b.add("nodes", {"name": f"m{i}", "mesh": i})
    b.add("nodes", {"name": "spot", "translation": [0, 3, 0],
                    "extensions": {"KHR_lights_punctual": {"light": 0}}})
    b.add("nodes", {"name": "sun", "rotation": [-0.7071068, 0, 0, 0.7071068],
                    "extensions": {"KHR_lights_punctual": {"light": 1}}})
    b.add("cameras", {"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1,
                                                                "znear": 0.1, "zfar": 9}})
    b.add("cameras", {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.05,
                                                              "aspectRatio": 2.0}})
    b.add("nodes", {"camera": 0})
    b.add("nodes", {"camera": 1, "translation": [0, 0, 5]})
    b.add("scenes", {"nodes": list(range(7))})
    b.doc["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "spot", "intensity": 2.0, "range": 5, "spot": {}},
        {"type": "directional", "color": [1, 0.5, 0.25]}]}}
    b.doc["animations"] = [{"channels": [], "samplers": []}]
    out, project = imported(tmp_path, b.glb())
    alphas = [o.material.alpha for o in project.objects]
    assert alphas == [0.4, 1.0, 0.0]  # MASK: 0.3 is below the cutoff 0.5
    spot, sun = project.lights
    assert spot.position == pytest.approx((0, 3, 0, 1)) and spot.intensity == 2.0
    assert sun.position == pytest.approx((0, 1, 0, 0), abs=1e-6)  # node +Z turned up
    cam = project.camera
    assert cam.eye == pytest.approx((0, 0, 5)) and cam.fov_y_deg == pytest.approx(
        math.degrees(0.8)) and cam.size == (1440, 720)
    text = "\n".join(out.summary)
    for words in ("animations", "spot lights imported as point lights", "light range",
                  "orthographic cameras", "material emissiveFactor", "alphaMode MASK"):
        assert words in text, words
    assert len(set(out.summary)) == len(out.summary)  # each named once


def test_mask_and_opaque_textures_get_the_alpha_they_ask_for(tmp_path):
    from planefx.editor.textures import load_texture
    from PIL import Image
    import io
    rgba = np.zeros((2, 2, 4), np.uint8)
    rgba[..., 3] = [[40, 200], [200, 40]]
    buf = io.BytesIO()
    Image.fromarray(rgba, "RGBA").save(buf, format="PNG")
    b = GlbBuilder()
    img = b.add("images", {"bufferView": b.view(buf.getvalue()), "mimeType": "image/png"})
    tex = b.add("textures", {"source": img})
    for mode in ("MASK", "OPAQUE"):
        m = b.add("materials", {"alphaMode": mode, "alphaCutoff": 0.5,
                                "pbrMetallicRoughness": {"baseColorTexture": {"index": tex}}})
        b.add("nodes", {"name": mode, "mesh": b.mesh(*triangle_soup(), material=m)})
    b.add("scenes", {"nodes": [0, 1]})
    _, project = imported(tmp_path, b.glb())
    mask, opaque = (load_texture(project.object(n).material.texture, tmp_path).rgba[..., 3]
                    for n in ("MASK", "OPAQUE"))
    assert mask.tolist() == [[0, 255], [255, 0]] and (opaque == 255).all()


def test_a_mesh_file_glb_goes_through_the_structural_check(tmp_path):
    write(tmp_path / "many.glb", glb_with([{"mesh": 0}] * 20_000, mesh_triangles=100))
    write(tmp_path / "uv.glb", glb_with([{"mesh": 0}], mesh_triangles=2))
    doc = {"format": "planefx-project", "version": 1,
           "camera": {"eye": [3, 2, 4], "target": [0, 0, 0]},
           "objects": [{"name": "a", "mesh": {"file": "many.glb"}}]}
    write(tmp_path / "p.json", doc)
    with pytest.raises(ProjectError) as e:
        load_project(tmp_path / "p.json")
    assert "$.objects[0].mesh.file" in str(e.value) and "20000 nodes in the scene" in str(e.value)
    doc["objects"][0]["mesh"]["file"] = "uv.glb"
    write(tmp_path / "p.json", doc)
    frame = build_frame(load_project(tmp_path / "p.json"), size=(8, 8))
    assert np.allclose(frame.items[0].mesh.uvs, triangle_soup(2)[2])


def planefx(*args, cwd):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "planefx", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, env=env, timeout=300)


def test_cli_import_prints_the_summary_and_refuses_hostile_files(tmp_path):
    write(tmp_path / "s.glb", glb_with([{"mesh": 0, "name": "tri"}]))
    r = planefx("import", "s.glb", "-o", "p.json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "1 objects" in r.stdout and "note: no perspective camera" in r.stdout
    assert json.loads((tmp_path / "p.json").read_text())["objects"][0]["name"] == "tri"
    write(tmp_path / "bad.glb", glb_with([{"mesh": 0, "children": [0]}]))
    r = planefx("import", "bad.glb", "-o", "q.json", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert r.stderr.startswith("bad.glb: $.nodes[0].children[0]: node 0 is its own child")
    assert not (tmp_path / "q.json").exists()
    r = planefx("export", "p.json", "-o", "back.glb", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "back.glb").read_bytes()[:4] == b"glTF"


def test_obj_vt_becomes_the_mesh_uvs(tmp_path):
    from planefx.editor import meshes
    (tmp_path / "q.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
                                    "vt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")
    mesh = meshes.build_mesh({"file": "q.obj"}, tmp_path)
    # v flipped: OBJ's v = 0 is the image's bottom row, planefx's v = 0 its top
    assert np.allclose(mesh.uvs, 1.0 * (mesh.positions[:, :2] * [1, -1] + [0, 1]))


def test_a_scene_trimesh_wrote_imports_and_matches_the_reference(make_renderer, tmp_path):
    """Another library's glTF (indexed meshes, no normals, a PBR material, a texture with
    its own UVs, node matrices), imported and rendered with every pass."""
    import trimesh
    from PIL import Image
    from trimesh.visual.material import PBRMaterial
    tf = trimesh.transformations
    s = trimesh.Scene()
    s.add_geometry(trimesh.creation.box(extents=(6, 0.1, 6)), node_name="floor",
                   transform=tf.translation_matrix((0, -0.05, 0)))
    ball = trimesh.creation.icosphere(subdivisions=3, radius=0.6)
    ball.visual = trimesh.visual.TextureVisuals(
        material=PBRMaterial(baseColorFactor=[200, 80, 40, 255]))
    s.add_geometry(ball, node_name="ball", transform=tf.translation_matrix((1, 0.6, 0)))
    crate = trimesh.creation.box(extents=(1, 1, 1))
    img = Image.fromarray((np.indices((8, 8)).sum(0) % 2 * 200 + 30).astype(np.uint8))
    crate.visual = trimesh.visual.TextureVisuals(
        uv=np.random.default_rng(0).random((len(crate.vertices), 2)), image=img.convert("RGB"))
    s.add_geometry(crate, node_name="crate", transform=tf.rotation_matrix(0.5, (0, 1, 0))
                   @ tf.translation_matrix((-1, 0.5, 0)))
    out, project = imported(tmp_path, s.export(file_type="glb"))
    assert project.object("crate").material.texture and len(project.lights) == 1
    assert project.object("crate").transform.rotation_deg[1] == pytest.approx(
        math.degrees(0.5))
    assert any("no lights" in line for line in out.summary)
    frame = build_frame(project, size=(160, 90))
    img, _ = make_renderer().render(frame)
    c = compare(img, reference.render(frame))
    assert c.compared > 0.3 * 160 * 90 and c.mismatch_fraction == 0, str(c)


def test_the_editor_sets_a_texture_only_when_the_image_is_usable(tmp_path):
    from PIL import Image
    from planefx.editor import actions
    from planefx.editor.state import AppState
    Image.new("RGBA", (4, 4), (255, 0, 0, 255)).save(tmp_path / "red.png")
    project = load_project(ROOT / "projects" / "opaque.json")
    project.path = tmp_path / "p.json"
    state = AppState(project=project)
    name = project.objects[0].name
    with pytest.raises(ValueError, match="nope.png"):
        actions.set_material(state, name, "texture", "nope.png")
    assert actions.set_material(state, name, "texture", "red.png")
    item = build_frame(state.project, size=(8, 8)).items[0]
    assert item.texture is not None and item.texture.size == (4, 4)


def test_names_stay_unique_and_empty_primitives_are_dropped(tmp_path):
    b = GlbBuilder()
    b.mesh(*triangle_soup())
    flat = np.zeros((3, 3))
    b.mesh(flat, np.tile([0.0, 0.0, 1.0], (3, 1)))  # one triangle of no area
    b.add("nodes", {"name": "lamp", "mesh": 0,
                    "extensions": {"KHR_lights_punctual": {"light": 0}}})
    b.add("nodes", {"name": "lamp", "mesh": 0})
    b.add("nodes", {"name": "dust", "mesh": 1})
    b.add("scenes", {"nodes": [0, 1, 2]})
    b.doc["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "point"}]}}
    out, project = imported(tmp_path, b.glb())
    names = [o.name for o in project.objects] + [li.name for li in project.lights]
    assert names == ["lamp", "lamp#2", "lamp#3"]
    assert any("non-zero area" in line for line in out.summary)
