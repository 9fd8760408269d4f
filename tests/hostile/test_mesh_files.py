"""Hostile mesh paths and mesh files (issue 13): refused with one line that says what is
wrong without repeating another file's content or telling which outside files exist."""
from __future__ import annotations

import io
import os
import struct
import time
import zipfile

import numpy as np
import pytest
import trimesh

from hostile_cases import (listing, minimal, refused, rendered, run_cli, with_mesh,
                           write_project)

TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def render(p, *more):
    return run_cli("render", p, "-o", p.parent / "o.png", *more)


def test_nul_byte_and_lone_surrogate_in_a_mesh_path(tmp_path):
    refused(render(with_mesh(tmp_path, "a\0b.obj")), "$.objects[0].mesh.file",
            "contains a NUL character")
    text = (tmp_path / "p.json").read_text().replace("a\\u0000b", "\\ud800")
    (tmp_path / "p.json").write_text(text)
    refused(render(tmp_path / "p.json"), "$.objects[0].mesh.file", "lone surrogate")


def test_a_symlink_loop(tmp_path):
    os.symlink(tmp_path / "loop.obj", tmp_path / "loop.obj")
    refused(render(with_mesh(tmp_path, "loop.obj")), "$.objects[0].mesh.file",
            "Too many levels of symbolic links")


@pytest.mark.parametrize("name, text", [
    ("degenerate", "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n"),
    ("zero_indices", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 0 0\n"),
    ("tiny", "v 0 0 0\nv 1e-300 0 0\nv 0 1e-300 0\nf 1 2 3\n"),
    ("no_faces", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
])
def test_meshes_without_area_are_refused(tmp_path, name, text):
    (tmp_path / "m.obj").write_text(text)
    line = refused(render(with_mesh(tmp_path, "m.obj")), "$.objects[0].mesh.file")
    assert "no triangle" in line or "no triangles" in line, line


def test_huge_coordinates_are_refused_without_warnings(tmp_path):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nf 1 2 3\n")
    refused(render(with_mesh(tmp_path, "m.obj")), "'m.obj' has a vertex coordinate of 1e+300")


@pytest.mark.parametrize("mesh", [{"primitive": "sphere", "radius": 1e-300},
                                  {"primitive": "torus", "minor_radius": 1e-46}])
def test_primitives_too_small_to_have_area(tmp_path, mesh):
    p = write_project(tmp_path, minimal(objects=[{"name": "m", "mesh": mesh}]))
    refused(render(p), "$.objects[0].mesh:", "no triangle of non-zero area")


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_non_finite_vertices_in_obj(tmp_path, bad):
    (tmp_path / "m.obj").write_text(TRI + f"v {bad} 0 0\nf 1 2 4\n")
    refused(render(with_mesh(tmp_path, "m.obj")), "non-finite vertex coordinates")


def test_non_finite_vertices_in_binary_stl(tmp_path):
    tris = [((0, 0, 1), (0, 0, 0), (1, 0, 0), (0, 1, 0)),
            ((0, 0, 1), (0, 0, 0), (float("nan"), 0, 0), (0, 1, 0))]
    data = b"\0" * 80 + struct.pack("<I", len(tris))
    for t in tris:
        data += struct.pack("<12fH", *(c for v in t for c in v), 0)
    (tmp_path / "m.stl").write_bytes(data)
    refused(render(with_mesh(tmp_path, "m.stl")), "non-finite vertex coordinates")


def test_a_zip_bomb_is_not_unpacked(tmp_path):
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("big.obj", TRI * 200_000)
    (tmp_path / "m.zip").write_bytes(buf.getvalue())
    refused(render(with_mesh(tmp_path, "m.zip")), "'zip' is not a mesh format planefx reads")


def test_the_mesh_bytes_budget_is_checked_before_reading(tmp_path):
    (tmp_path / "m.obj").write_text(TRI * 2000)
    refused(render(with_mesh(tmp_path, "m.obj"), "--limit", "mesh_bytes=10000"),
            "over the mesh_bytes budget of 10000 (raise it with --limit mesh_bytes=N)")


@pytest.mark.parametrize("kind", ["fifo", "device", "directory"])
def test_mesh_paths_that_are_not_regular_files(tmp_path, kind):
    target = tmp_path / "m.obj"
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "device":
        os.symlink("/dev/zero", target)
    else:
        target.mkdir()
    t0 = time.monotonic()
    o = render(with_mesh(tmp_path, "m.obj"), "--allow-outside-meshes")
    refused(o, "$.objects[0].mesh.file", "not a regular file")
    assert time.monotonic() - t0 < 10


def test_a_symlinked_file_is_never_echoed(tmp_path):
    secret = tmp_path / "outside" / "secret.txt"
    secret.parent.mkdir()
    secret.write_text("SECRET-4242 1 2\nSECRET-4242 3 4\n")
    proj = tmp_path / "proj"
    proj.mkdir()
    for name in ("m.xyz", "m.obj", "m.ply", "m.stl"):
        (proj / name).unlink(missing_ok=True)
        os.symlink(secret, proj / name)
        for extra in ([], ["--allow-outside-meshes"]):
            line = refused(render(with_mesh(proj, name), *extra))
            assert "SECRET" not in line, line


def test_a_mesh_with_too_many_triangles(tmp_path):
    trimesh.creation.icosphere(subdivisions=4).export(tmp_path / "m.ply")
    refused(render(with_mesh(tmp_path, "m.ply"), "--limit", "mesh_triangles=5000"),
            "has 5120 faces (at least one triangle each), over the mesh_triangles budget of 5000")


# --- mesh paths stay inside the project's folder ----------------------------------------------

@pytest.fixture
def outside(tmp_path):
    """(project folder, a real mesh file outside it)."""
    mesh = tmp_path / "elsewhere" / "real.obj"
    mesh.parent.mkdir()
    mesh.write_text(TRI)
    proj = tmp_path / "a" / "b"
    proj.mkdir(parents=True)
    return proj, mesh


def test_absolute_parent_and_symlinked_paths_outside_are_refused(outside):
    proj, mesh = outside
    os.symlink(mesh, proj / "link.obj")
    os.symlink(mesh.parent, proj / "linkdir")
    for file in (str(mesh), "../../elsewhere/real.obj", "link.obj", "linkdir/real.obj"):
        refused(render(with_mesh(proj, file)), "$.objects[0].mesh.file",
                "is outside the project's folder",
                "allow it with --allow-outside-meshes")
        rendered(render(with_mesh(proj, file), "--allow-outside-meshes"), proj / "o.png")
        (proj / "o.png").unlink()


def test_the_refusal_does_not_tell_which_outside_files_exist(outside):
    proj, mesh = outside
    there = refused(render(with_mesh(proj, str(mesh))))
    missing = refused(render(with_mesh(proj, str(mesh.with_name("nothing.obj")))))
    assert there.replace("real.obj", "X") == missing.replace("nothing.obj", "X")
    os.symlink(mesh, proj / "a.obj")
    os.symlink(mesh.with_name("nothing.obj"), proj / "b.obj")
    assert (refused(render(with_mesh(proj, "a.obj"))) ==
            refused(render(with_mesh(proj, "b.obj"))))


def test_meshes_inside_the_folder_and_symlinks_within_it_render(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tri.obj").write_text(TRI)
    os.symlink(tmp_path / "meshes" / "tri.obj", tmp_path / "alias.obj")
    for file in ("meshes/tri.obj", "alias.obj", str(tmp_path / "meshes" / "tri.obj"),
                 "meshes/../meshes/tri.obj"):
        rendered(render(with_mesh(tmp_path, file)), tmp_path / "o.png")


def test_obj_material_libraries_are_not_read(tmp_path):
    """The mesh is given to trimesh as bytes: an OBJ cannot make it open other files."""
    secret = tmp_path / "secret.mtl"
    secret.write_text("newmtl m\nKd 1 0 0\n")
    proj = tmp_path / "p"
    proj.mkdir()
    (proj / "m.obj").write_text(f"mtllib {secret}\nusemtl m\n" + TRI)
    o = render(with_mesh(proj, "m.obj"))
    rendered(o, proj / "o.png")
    assert listing(proj) == ["m.obj", "o.png", "p.json"]
    img = np.asarray(__import__("PIL.Image").Image.open(proj / "o.png"))
    assert img.shape == (24, 32, 3)
