"""Budgets (SPEC "Limits and trust"): going over one is exit 2 with a line naming the budget
and how to raise it, checked before the memory is allocated; raised, the input renders."""
from __future__ import annotations

import resource
import time

import pytest

from planefx.api import BudgetError, check_image, strict_problems  # noqa: F401
from planefx.passes.limits import DEFAULT_LIMITS, LIMIT_HELP, Limits

from hostile_cases import ROOT, minimal, refused, rendered, run_cli, write_project


def render(p, *more):
    return run_cli("render", p, "-o", p.parent / "o.png", *more)


def peak_kib() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def test_every_budget_is_documented():
    from dataclasses import fields
    assert [f.name for f in fields(Limits) if f.name != "raise_with"] == list(LIMIT_HELP)
    text = (ROOT / "docs" / "limits.md").read_text()
    for name in LIMIT_HELP:
        assert f"`{name}`" in text and f"{getattr(DEFAULT_LIMITS, name)}" in text.replace(
            ",", ""), name


def test_sixteen_big_tori_are_refused_before_any_is_built(tmp_path):
    tori = [{"name": f"t{i}", "mesh": {"primitive": "torus", "major_radius": 1 + i * 0.01,
                                       "major_sections": 1024, "minor_sections": 1024}}
            for i in range(16)]
    p = write_project(tmp_path, minimal(objects=tori))
    before, t0 = peak_kib(), time.monotonic()
    refused(render(p), "$.objects[0].mesh", "2097152 triangles, over the mesh_triangles "
                                            "budget of 350000 (raise it with --limit "
                                            "mesh_triangles=N)")
    assert time.monotonic() - t0 < 5 and peak_kib() - before < 100_000


def test_ten_thousand_distinct_spheres_are_refused_before_any_is_built(tmp_path):
    spheres = [{"name": f"s{i}", "mesh": {"primitive": "sphere", "radius": 0.1 + i * 1e-5}}
               for i in range(10_000)]
    p = write_project(tmp_path, minimal(objects=spheres))
    before, t0 = peak_kib(), time.monotonic()
    refused(render(p, "--limit", "objects=10000", "--limit", "meshes=10000"),
            "$.objects[273]", "over the scene_triangles budget of 350000")
    refused(render(p, "--limit", "objects=10000"), "$.objects[200].mesh: 201 different "
            "meshes up to this object, over the meshes budget of 200")
    assert time.monotonic() - t0 < 10 and peak_kib() - before < 200_000


def test_the_triangle_budgets_can_be_raised(tmp_path):
    p = write_project(tmp_path, minimal(objects=[
        {"name": f"s{i}", "mesh": {"primitive": "sphere", "subdivisions": 3}} for i in range(3)]))
    refused(render(p, "--limit", "mesh_triangles=1000"), "mesh_triangles")
    refused(render(p, "--limit", "scene_triangles=3000"), "$.objects[2]", "scene_triangles")
    rendered(render(p, "--limit", "mesh_triangles=1280", "--limit", "scene_triangles=3840"),
             tmp_path / "o.png")


def test_a_mesh_with_zero_triangles_is_refused(tmp_path):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\n")
    p = write_project(tmp_path, minimal(objects=[{"name": "m", "mesh": {"file": "m.obj"}}]))
    refused(render(p), "$.objects[0].mesh.file", "no triangles")


@pytest.mark.parametrize("samples, expect", [
    (3, "--samples: must be 0 or a power of two (1, 2, 4, ...), got 3"),
    (64, "--samples: must be 0 or a power of two up to 4 (GL_MAX_SAMPLES"),
    (-1, "--samples: must be 0 or a power of two"),
])
def test_sample_counts_the_driver_cannot_do(tmp_path, samples, expect):
    refused(render(write_project(tmp_path, minimal()), "--samples", samples), expect)


def test_the_pixel_budget_refuses_a_documented_valid_16384_square(tmp_path):
    p = ROOT / "projects" / "transparency.json"
    before = peak_kib()
    refused(run_cli("render", p, "-o", tmp_path / "o.png", "--size", "16384x16384"),
            "--size 16384x16384: 16384x16384 x 1 sample(s) = 268435456 pixels, over the "
            "pixels budget of 8388608 (raise it with --limit pixels=N)")
    assert peak_kib() - before < 100_000
    doc = minimal()
    doc["camera"]["size"] = [8192, 8192]
    line = refused(render(write_project(tmp_path, doc)), "$.camera.size", "pixels budget")
    assert line.startswith(str(tmp_path / "p.json"))
    doc["camera"]["size"] = [64, 64]
    refused(render(write_project(tmp_path, doc), "--samples", "4", "--limit", "pixels=10000"),
            "64x64 x 4 sample(s) = 16384 pixels")


def test_repeat_has_a_budget(tmp_path):
    p = write_project(tmp_path, minimal())
    refused(render(p, "--repeat", "100000"), "--repeat: 100000 frames, over the repeat "
                                             "budget of 1000 (raise it with --limit repeat=N)")
    rendered(render(p, "--repeat", "3", "--limit", "repeat=3"), tmp_path / "o.png")


def test_check_image_is_the_api_s_budget_check():
    check_image((1280, 720), 4)
    with pytest.raises(BudgetError, match="pixels budget"):
        check_image((8192, 8192), 0)
    with pytest.raises(ValueError, match="power of two"):
        check_image((8, 8), 6)
