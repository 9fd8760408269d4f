"""The budgets on what one frame draws (docs/limits.md, "What one frame draws"): different
meshes, views (mirrors in mirrors), draws and drawn triangles (shadows: receivers x casters x
light samples; depth peeling: transparent objects x layers), counted from the project before
anything is built or drawn. Over one: exit 2, one line naming the budget and how to raise it;
at it: rendered. Small budgets through ``--limit`` keep the projects small."""
from __future__ import annotations

from pathlib import Path

import pytest

from planefx.editor.project import load_project
from planefx.editor.workload import frame_work
from planefx.passes.limits import Limits

from hostile_cases import minimal, refused, rendered, run_cli, write_project

HUGE = Limits(meshes=10 ** 9, views=10 ** 9, draws=10 ** 12, drawn_triangles=10 ** 15,
              transparent=10 ** 9)


def render(p, *more):
    return run_cli("render", p, "-o", p.parent / "o.png", "--size", "32x24", *more)


def box(name, y=0.6, **extra):
    return {"name": name, "mesh": {"primitive": "box", "extents": [0.2, 0.2, 0.2]},
            "transform": {"translation": [0, y, 0]}, **extra}


def floor(**extra):
    return {"name": "floor", "mesh": {"primitive": "plane", "size": [4, 4]},
            "shadow_receiver": True, **extra}


def mirror(name, x):
    """A mirror wall at ``x`` facing the origin."""
    return {"name": name, "mesh": {"primitive": "plane", "size": [3, 3]}, "mirror": True,
            "transform": {"translation": [x, 1, 0], "rotation_deg": [0, 0, 90 if x > 0 else -90]}}


def work(tmp_path, doc):
    p = write_project(tmp_path, doc, "w.json")
    project = load_project(p, limits=HUGE)
    from planefx.editor import meshes
    return frame_work(project, [meshes.build_mesh(o.mesh, p.parent).triangle_count
                                for o in project.objects])


def test_different_meshes_are_counted_before_any_is_built(tmp_path):
    spheres = [{"name": f"s{i}", "mesh": {"primitive": "sphere", "radius": 0.1 + 0.01 * i}}
               for i in range(6)] + [{"name": "again", "mesh": {"primitive": "sphere",
                                                                  "radius": 0.1}}]
    p = write_project(tmp_path, minimal(objects=spheres))
    refused(render(p, "--limit", "meshes=5"),
            f"{p}: $.objects[5].mesh: 6 different meshes up to this object, over the meshes "
            f"budget of 5 (raise it with --limit meshes=N)")
    rendered(render(p, "--limit", "meshes=6"), tmp_path / "o.png")


def test_mirrors_in_mirrors_are_bounded_by_the_views_budget(tmp_path):
    doc = minimal(objects=[mirror("left", -1.5), mirror("right", 1.5), box("b")],
                  passes={"reflection": {"bounces": 3}})
    assert work(tmp_path, doc).views == 1 + 2 + 2 + 2
    p = write_project(tmp_path, doc)
    refused(render(p, "--limit", "views=6"),
            "$.passes.reflection.bounces: 2 mirrors reflecting each other up to 3 bounce(s) "
            "make up to 7 views, over the views budget of 6 (raise it with --limit views=N)")
    rendered(render(p, "--limit", "views=7"), tmp_path / "o.png")
    doc["passes"]["reflection"]["enabled"] = False
    assert work(tmp_path, doc).views == 1


def test_views_grow_as_mirrors_times_mirrors_less_one():
    from planefx.editor.workload import _views
    for m in range(6):
        for b in range(1, 5):
            assert _views(m, b) == 1 + sum(m * (m - 1) ** (k - 1) for k in range(1, b + 1))


def test_shadows_count_receivers_casters_and_area_light_samples(tmp_path):
    lights = [{"position": [1, 4, 1, 1]}, {"position": [-1, 4, 1, 1], "radius": 0.3,
                                            "samples": 8}]
    doc = minimal(lights=lights, objects=[floor(), box("a"), box("b", 1.0)])
    w = work(tmp_path, doc)
    # 3 objects; per receiver: 2 casters x (1 + 8) samples, and the receiver marked and
    # cleared per light
    assert (w.shadow_draws, w.view_draws) == (18, 3 + 18 + 2 * 2)
    assert w.view_triangles == 2 + 24 + 18 * 12 + 2 * 2 * 2
    p = write_project(tmp_path, doc)
    refused(render(p, "--limit", "draws=24"),
            "$.objects: one frame draws 25 objects, 18 of them shadows, over the draws budget "
            "of 24 (raise it with --limit draws=N)")
    rendered(render(p, "--limit", "draws=25"), tmp_path / "o.png")
    refused(render(p, "--limit", "drawn_triangles=249"),
            "$.objects: one frame draws 250 triangles, over the drawn_triangles budget of 249")
    rendered(render(p, "--limit", "drawn_triangles=250"), tmp_path / "o.png")
    doc["passes"] = {"shadow": {"enabled": False}}
    assert work(tmp_path, doc).shadow_draws == 0


def test_a_receiver_that_casts_is_not_its_own_caster(tmp_path):
    tiles = [{"name": f"t{i}", "mesh": {"primitive": "plane", "size": [0.3, 0.3]},
              "transform": {"translation": [i * 0.4, 0.1 * i, 0]}, "shadow_receiver": True,
              "casts_shadow": True} for i in range(5)]
    assert work(tmp_path, minimal(objects=tiles)).shadow_draws == 5 * 4


def test_views_multiply_every_draw(tmp_path):
    doc = minimal(objects=[mirror("left", -1.5), mirror("right", 1.5), floor(), box("b")],
                  passes={"reflection": {"bounces": 2}})
    w = work(tmp_path, doc)
    assert w.views == 5 and w.draws == 5 * w.view_draws and w.view_draws == 4 + 1 + 2
    p = write_project(tmp_path, doc)
    refused(render(p, "--limit", f"draws={w.draws - 1}"),
            f"one frame draws {w.draws} objects (5 views x 7), 1 of them shadows")
    rendered(render(p, "--limit", f"draws={w.draws}"), tmp_path / "o.png")


@pytest.mark.parametrize("sort, times", [("sorted", 2), ("unsorted", 2), ("depth_peel", 16)])
def test_transparent_objects_count_their_layers(tmp_path, sort, times):
    glass = [box(f"g{i}", material={"alpha": 0.5}) for i in range(3)]
    doc = minimal(objects=glass, passes={"transparent": {"sort": sort, "peel_layers": 16}})
    assert work(tmp_path, doc).view_draws == 3 * times
    p = write_project(tmp_path, doc)
    refused(render(p, "--limit", f"draws={3 * times - 1}"), "over the draws budget")
    rendered(render(p, "--limit", f"draws={3 * times}"), tmp_path / "o.png")
    refused(render(p, "--limit", "transparent=2"),
            "$.objects: 3 transparent objects (alpha below 1 or a texture), over the "
            "transparent budget of 2 (raise it with --limit transparent=N)")
    rendered(render(p, "--limit", "transparent=3"), tmp_path / "o.png")



@pytest.mark.parametrize("model, glass, times", [("seed", 3, 2), ("physical", 3, 16),
                                                 ("physical", 1, 2)])
def test_auto_counts_the_layers_where_it_may_peel(tmp_path, model, glass, times):
    """``auto`` is ``sorted`` in the seed model; in the physical model, with two transparent
    objects or more, it may peel, so the budget counts ``peel_layers`` draws each."""
    doc = minimal(objects=[box(f"g{i}", material={"alpha": 0.5}) for i in range(glass)],
                  light_model=model, passes={"transparent": {"sort": "auto", "peel_layers": 16}})
    assert work(tmp_path, doc).view_draws == glass * times
    p = write_project(tmp_path, doc)
    refused(render(p, "--limit", f"draws={glass * times - 1}"), "over the draws budget")
    rendered(render(p, "--limit", f"draws={glass * times}"), tmp_path / "o.png")


def test_the_defaults_bound_the_heaviest_shapes(tmp_path):
    """Shapes that took seconds to minutes (docs/limits.md's table) are refused by the
    defaults, from the counts alone (no mesh of theirs is needed for that)."""
    n = 400
    receivers = [{"name": f"r{i}", "mesh": {"primitive": "plane", "size": [0.1, 0.1]},
                  "transform": {"translation": [i % 20 * 0.12, 0, i // 20 * 0.12]},
                  "shadow_receiver": True, "casts_shadow": True} for i in range(n)]
    p = write_project(tmp_path, minimal(objects=receivers))
    refused(render(p), f"$.objects: one frame draws {n + n * (n - 1) + 2 * n} objects, "
                       f"{n * (n - 1)} of them shadows, over the draws budget of")
    walls = [mirror(f"m{i}", (-1) ** i * (1.5 + i)) for i in range(4)]
    p = write_project(tmp_path, minimal(objects=walls, passes={"reflection": {"bounces": 4}}))
    refused(render(p), "4 mirrors reflecting each other up to 4 bounce(s) make up to "
                       f"{1 + 4 + 12 + 36 + 108} views, over the views budget of")


def test_a_glb_s_nodes_count_as_objects_and_its_json_within_the_raised_budget(tmp_path):
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "editor"))
    from gltfdocs import glb_with
    (tmp_path / "m.glb").write_bytes(glb_with([{"mesh": 0, "translation": [i * 0.01, 0, 0]}
                                               for i in range(30)]))
    p = write_project(tmp_path, minimal(objects=[{"name": "m", "mesh": {"file": "m.glb"}}]))
    refused(render(p, "--limit", "objects=29"), "'m.glb': $.nodes: 30 nodes in the scene, over "
                                                "the objects budget of 29 (raise it with "
                                                "--limit objects=N)")
    line = refused(render(p, "--limit", "json_items=100"), "'m.glb'")
    assert "over the json_items budget of 100 (raise it with --limit json_items=N)" in line
    rendered(render(p, "--limit", "objects=30"), tmp_path / "o.png")


def test_mesh_files_share_the_file_triangles_budget(tmp_path):
    quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n"
    (tmp_path / "a.obj").write_text(quad)
    (tmp_path / "b.obj").write_text(quad.replace("v 0 0 0", "v 0 0 1"))
    p = write_project(tmp_path, minimal(objects=[
        {"name": "a", "mesh": {"file": "a.obj"}}, {"name": "b", "mesh": {"file": "b.obj"}},
        {"name": "a2", "mesh": {"file": "a.obj"}}]))  # a file used twice is read once
    refused(render(p, "--limit", "file_triangles=1"),
            "$.objects[0].mesh.file: 'a.obj' has 2 faces (at least one triangle each), over the "
            "file_triangles budget of 1 (raise it with --limit file_triangles=N)")
    refused(render(p, "--limit", "file_triangles=3"),
            "$.objects[1].mesh.file: 4 triangles of mesh files up to this object, over the "
            "file_triangles budget of 3")
    rendered(render(p, "--limit", "file_triangles=4"), tmp_path / "o.png")


def test_a_depth_peeled_image_counts_its_pixels_twice(tmp_path):
    """Depth peeling keeps three float images and two depth images of the image's size: its
    width x height counts twice against ``pixels`` (4096x2048 peeled was 0.7 GB)."""
    glass = [box(f"g{i}", y=0.6 + 0.1 * i, material={"alpha": 0.5}) for i in range(2)]
    doc = minimal(objects=glass, passes={"transparent": {"sort": "depth_peel"}})
    p = write_project(tmp_path, doc)
    refused(render(p, "--limit", "pixels=1535"),
            "planefx: --size 32x24: 32x24 depth-peeled counts twice = 1536 pixels, over the "
            "pixels budget of 1535 (raise it with --limit pixels=N)")
    rendered(render(p, "--limit", "pixels=1536"), tmp_path / "o.png")
    doc["passes"]["transparent"]["sort"] = "sorted"  # sorted keeps one float image at most
    rendered(render(write_project(tmp_path, doc), "--limit", "pixels=768"), tmp_path / "o.png")
    doc["passes"]["transparent"]["sort"] = "auto"  # auto peels in the physical model only
    rendered(render(write_project(tmp_path, doc), "--limit", "pixels=768"), tmp_path / "o.png")
    doc["light_model"] = "physical"
    refused(render(write_project(tmp_path, doc), "--limit", "pixels=768"),
            "depth-peeled counts twice = 1536 pixels")
