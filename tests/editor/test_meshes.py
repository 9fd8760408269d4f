"""Primitive geometry, per-corner normals and winding (SPEC "Primitives", "Normals"), the
content cache, planes and planarity."""
from __future__ import annotations

import os
import time

import numpy as np
import pytest
import trimesh

from planefx.editor.meshes import MeshLoadError, build_mesh
from planefx.editor.meshplanes import fit_deviation, is_planar, mesh_plane, plane_deviation
from planefx.editor.scene import MeshSpec
from planefx.passes.math3d import DegenerateError


def face_normals(mesh):
    tri = mesh.positions.reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def check_common(mesh):
    p, n = mesh.positions, mesh.normals
    assert p.shape == n.shape and p.shape[1] == 3 and len(p) % 3 == 0 and len(p) > 0
    assert p.dtype == np.float64 and n.dtype == np.float64
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    # winding: every triangle CCW seen from the side its normals point to (outside)
    fn = face_normals(mesh)
    mean_n = n.reshape(-1, 3, 3).mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", fn, mean_n) > 0)


def outward_for_closed(mesh):
    """Closed mesh: the divergence theorem gives a positive volume iff faces point outwards."""
    tri = mesh.positions.reshape(-1, 3, 3)
    return np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0


def test_plane_geometry():
    m = build_mesh(MeshSpec.of("plane", size=(4.0, 2.0)))
    check_common(m)
    assert m.triangle_count == 2
    p = m.positions
    assert np.all(p[:, 1] == 0.0)
    assert set(np.round(p[:, 0], 12)) == {-2.0, 2.0} and set(np.round(p[:, 2], 12)) == {-1.0, 1.0}
    assert np.array_equal(m.normals, np.tile([0.0, 1.0, 0.0], (6, 1)))
    # CCW seen from +Y: face normals are +Y
    assert np.allclose(face_normals(m), [0, 1, 0])
    # covers the rectangle: total area sx*sz
    tri = p.reshape(-1, 3, 3)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    assert area.sum() == pytest.approx(8.0)


def test_box_flat_normals():
    m = build_mesh(MeshSpec.of("box", extents=(1.0, 2.0, 3.0)))
    check_common(m)
    assert m.triangle_count == 12
    assert np.allclose(m.positions.min(axis=0), [-0.5, -1, -1.5])
    assert np.allclose(m.positions.max(axis=0), [0.5, 1, 1.5])
    assert np.allclose(np.repeat(face_normals(m), 3, axis=0), m.normals)
    # normals are the six axis directions
    assert {tuple(np.round(n).astype(int)) for n in m.normals} == {
        (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)}
    assert outward_for_closed(m) == pytest.approx(6.0)


@pytest.mark.parametrize("subdivisions", [0, 2, 3])
def test_sphere(subdivisions):
    m = build_mesh(MeshSpec.of("sphere", radius=2.0, subdivisions=subdivisions))
    check_common(m)
    ref = trimesh.creation.icosphere(subdivisions=subdivisions, radius=2.0)
    assert m.triangle_count == len(ref.faces)
    assert np.allclose(np.linalg.norm(m.positions, axis=1), 2.0)
    assert np.allclose(m.normals, m.positions / 2.0)
    assert outward_for_closed(m) > 0


def test_cylinder():
    m = build_mesh(MeshSpec.of("cylinder", radius=0.5, height=2.0, sections=12))
    check_common(m)
    p, n = m.positions, m.normals
    # axis +Y, centred
    assert np.allclose(p.min(axis=0)[1], -1.0) and np.allclose(p.max(axis=0)[1], 1.0)
    assert np.allclose(np.hypot(p[:, 0], p[:, 2]).max(), 0.5)
    fn = face_normals(m)
    cap = np.abs(fn[:, 1]) > 0.5
    assert cap.sum() == 2 * 12 and (~cap).sum() == 2 * 12
    # caps: face normal +Y on top, -Y at the bottom
    cap_c = np.repeat(cap, 3)
    assert np.allclose(n[cap_c], np.repeat(fn[cap], 3, axis=0))
    top = np.repeat(cap & (fn[:, 1] > 0), 3)
    assert np.allclose(p[top][:, 1], 1.0) and np.allclose(n[top], [0, 1, 0])
    # side: normalize(x, 0, z)
    side = ~cap_c
    radial = p[side] * [1, 0, 1]
    assert np.allclose(n[side], radial / np.linalg.norm(radial, axis=1, keepdims=True))
    assert np.all(n[side][:, 1] == 0.0)
    assert outward_for_closed(m) == pytest.approx(
        trimesh.creation.cylinder(radius=0.5, height=2.0, sections=12).volume)


def test_torus():
    R, r = 1.0, 0.25
    m = build_mesh(MeshSpec.of("torus", major_radius=R, minor_radius=r, major_sections=24,
                               minor_sections=8))
    check_common(m)
    p, n = m.positions, m.normals
    assert m.triangle_count == 2 * 24 * 8
    # ring in local XZ: y within the tube, axis along Y
    assert np.allclose(np.abs(p[:, 1]).max(), r)
    assert np.allclose(np.hypot(p[:, 0], p[:, 2]).max(), R + r)
    c = p * [1, 0, 1]
    c = R * c / np.linalg.norm(c, axis=1, keepdims=True)
    assert np.allclose(np.linalg.norm(p - c, axis=1), r)
    assert np.allclose(n, (p - c) / r)
    assert outward_for_closed(m) > 0


def test_primitive_defaults_fit_unit_cube():
    for prim in ("plane", "box", "sphere", "cylinder", "torus"):
        m = build_mesh(MeshSpec(prim))
        check_common(m)
        assert np.all(np.abs(m.positions) <= 0.5 + 1e-12), prim


def test_dict_spec_equals_model_spec():
    a = build_mesh({"primitive": "cylinder", "radius": 0.5, "height": 1})
    b = build_mesh(MeshSpec.of("cylinder"))
    assert a is b  # defaults filled in, ints and floats alike: one cache entry


def test_cache_returns_same_object_and_arrays_read_only():
    a = build_mesh(MeshSpec.of("sphere", radius=1.0))
    b = build_mesh(MeshSpec.of("sphere", radius=1.0))
    c = build_mesh(MeshSpec.of("sphere", radius=1.5))
    assert a is b and a is not c and a.key != c.key
    with pytest.raises(ValueError):
        a.positions[0, 0] = 3.0


def test_file_mesh_relative_normals_and_cache(tmp_path):
    d = tmp_path / "meshes"
    d.mkdir()
    box = trimesh.creation.box(extents=(1, 1, 1))
    box.export(d / "box.obj")
    spec = MeshSpec.from_file("meshes/box.obj")
    m = build_mesh(spec, tmp_path)
    check_common(m)
    loaded = trimesh.load(d / "box.obj", force="mesh")
    vn = loaded.vertex_normals[loaded.faces.reshape(-1)]
    assert np.allclose(m.normals, vn / np.linalg.norm(vn, axis=1, keepdims=True))
    assert build_mesh(spec, tmp_path) is m
    # a changed file is rebuilt (key has mtime and size)
    trimesh.creation.box(extents=(2, 2, 2)).export(d / "box.obj")
    os.utime(d / "box.obj", ns=(time.time_ns() + 10**9, time.time_ns() + 10**9))
    m2 = build_mesh(spec, tmp_path)
    assert m2 is not m and np.allclose(np.abs(m2.positions).max(), 1.0)


def test_file_mesh_errors(tmp_path):
    with pytest.raises(MeshLoadError, match=r"cannot read 'x.obj' \(No such file or directory\)"):
        build_mesh(MeshSpec.from_file("x.obj"), tmp_path)
    (tmp_path / "bad.ply").write_bytes(b"ply\nformat nonsense\n")
    with pytest.raises(MeshLoadError, match="trimesh cannot load 'bad.ply'"):
        build_mesh(MeshSpec.from_file("bad.ply"), tmp_path)


def test_unknown_primitive():
    with pytest.raises(ValueError, match="unknown primitive 'cone'"):
        build_mesh({"primitive": "cone"})


def test_mesh_plane_of_plane_primitive():
    n, d = mesh_plane(build_mesh(MeshSpec.of("plane", size=(3.0, 5.0))))
    assert np.array_equal(n, [0.0, 1.0, 0.0]) and d == 0.0


def test_mesh_plane_area_weighted(tmp_path):
    # a quad in the plane x = 2 facing -X, written as a file
    (tmp_path / "q.obj").write_text(
        "v 2 0 0\nv 2 1 0\nv 2 1 1\nv 2 0 1\nf 1 2 3\nf 1 3 4\n")
    m = build_mesh(MeshSpec.from_file("q.obj"), tmp_path)
    n, d = mesh_plane(m)
    assert np.allclose(n, [1, 0, 0]) or np.allclose(n, [-1, 0, 0])
    tri = m.positions.reshape(-1, 3, 3)
    expect = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]).sum(axis=0)
    assert np.allclose(n, expect / np.linalg.norm(expect))
    assert np.allclose(m.positions @ n + d, 0.0)
    assert is_planar(m)


def test_planarity_tolerance(tmp_path):
    base = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 3 2\nf 1 4 3\n"
    diag = np.sqrt(2.0)
    # a lift well inside the tolerance (1e-6 of the diagonal) is planar; well outside is not
    (tmp_path / "in.obj").write_text(base.replace("v 1 0 1", f"v 1 {0.2e-6 * diag:.12f} 1"))
    (tmp_path / "out.obj").write_text(base.replace("v 1 0 1", f"v 1 {20e-6 * diag:.12f} 1"))
    assert is_planar(build_mesh(MeshSpec.from_file("in.obj"), tmp_path))
    out = build_mesh(MeshSpec.from_file("out.obj"), tmp_path)
    dev, tol = plane_deviation(out)
    assert dev > tol and not is_planar(out)
    assert is_planar(build_mesh(MeshSpec.of("plane")))
    assert not is_planar(build_mesh(MeshSpec.of("box")))
    assert not is_planar(build_mesh(MeshSpec.of("sphere")))


def test_closed_mesh_has_no_plane_normal():
    box = build_mesh(MeshSpec.of("box"))
    with pytest.raises(DegenerateError):
        mesh_plane(box)
    dev, tol = fit_deviation(box)
    assert dev > tol
