"""Hostile project files (issue 13): refused with one line, exit 2, nothing written, before
anything large is read or allocated."""
from __future__ import annotations

import json
import os
import resource
import threading
import time

import pytest

from hostile_cases import (MAX_LINE, listing, minimal, refused, rendered, run_cli,
                           write_project)


def render(p, tmp_path, *more):
    return run_cli("render", p, "-o", tmp_path / "o.png", *more)


def test_an_integer_literal_over_4300_digits(tmp_path):
    text = json.dumps(minimal()).replace('"radius": 0.8', '"radius": ' + "7" * 5000)
    p = write_project(tmp_path, text)
    refused(render(p, tmp_path), "$.objects[0].mesh.radius",
            "an integer literal of 5000 digits is out of range")
    assert listing(tmp_path) == ["p.json"]


@pytest.mark.parametrize("depth", [600, 990, 5000])
def test_settings_nested_deep(tmp_path, depth):
    text = json.dumps(minimal(passes={"fog": "NESTED"}))
    p = write_project(tmp_path, text.replace('"NESTED"', '{"a": ' * depth + "{}" + "}" * depth))
    line = refused(render(p, tmp_path), str(p))
    assert ("json_depth budget of 32 (raise it with --limit json_depth=N)" in line
            or "nested too deeply to decode" in line), line
    assert listing(tmp_path) == ["p.json"]


def test_the_depth_budget_can_be_raised(tmp_path):
    nested = inner = {}
    for _ in range(40):
        inner["a"] = {}
        inner = inner["a"]
    p = write_project(tmp_path, minimal(passes={"nosuchplugin": nested}))
    refused(render(p, tmp_path), "json_depth")
    o = render(p, tmp_path, "--limit", "json_depth=60")
    rendered(o, tmp_path / "o.png")
    assert "plugin pass 'nosuchplugin' is not installed" in o.stderr


def test_an_unknown_primitive_name_is_not_echoed_whole(tmp_path):
    p = write_project(tmp_path, minimal(objects=[
        {"name": "m", "mesh": {"primitive": "x" * 10_000_000}}]))
    line = refused(render(p, tmp_path), "$.objects[0].mesh.primitive", "unknown primitive",
                   "(10000000 characters)")
    assert len(line) < MAX_LINE


def test_long_keys_and_names_are_elided(tmp_path):
    p = write_project(tmp_path, minimal(camera={"eye": [3, 2, 4], "target": [0, 0, 0],
                                                "k" * 100_000: 1}))
    assert len(refused(render(p, tmp_path), "unknown field")) < MAX_LINE
    dup = {"name": "n" * 50_000, "mesh": {"primitive": "box"}}
    p = write_project(tmp_path, minimal(objects=[dup, dup]))
    assert len(refused(render(p, tmp_path), "duplicate name")) < MAX_LINE


def test_fov_y_5e_324_is_refused_not_a_renderer_failure(tmp_path):
    p = write_project(tmp_path, minimal(camera={"eye": [3, 2, 4], "target": [0, 0, 0],
                                                "fov_y": 5e-324}))
    refused(render(p, tmp_path), "$.camera.fov_y", "not finite in float32")


@pytest.mark.parametrize("where, value, path", [
    ("eye", [3e300, 2, 4], "$.camera.eye[0]"),
    ("translation", [1e300, 0, 0], "$.objects[0].transform.translation[0]"),
    ("scale", [1e300, 1, 1], "$.objects[0].transform.scale[0]"),
    ("light", [1e300, 0, 0, 1], "$.lights[0].position[0]"),
])
def test_magnitudes_beyond_float32_shading_are_refused_without_warnings(tmp_path, where,
                                                                        value, path):
    doc = minimal()
    if where == "eye":
        doc["camera"]["eye"] = value
    elif where == "light":
        doc["lights"][0]["position"] = value
    else:
        doc["objects"][0]["transform"] = {where: value}
    o = render(write_project(tmp_path, doc), tmp_path)
    refused(o, path, "must be at most 1e+15 in magnitude")  # one line: no numpy warning


def test_an_object_scaled_far_away_is_refused(tmp_path):
    p = write_project(tmp_path, minimal(objects=[
        {"name": "m", "mesh": {"primitive": "box", "extents": [1e9, 1, 1]},
         "transform": {"scale": [1e9, 1, 1]}}]))
    refused(render(p, tmp_path), "$.objects[0].transform", "scene units from the origin")


def test_dev_zero_is_refused_before_reading(tmp_path):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    refused(render("/dev/zero", tmp_path), "/dev/zero: cannot read (it is a device, not a "
                                           "regular file)")
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 50_000  # KiB


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "p.json"
    os.mkfifo(fifo)
    t0 = time.monotonic()
    refused(render(fifo, tmp_path), "named pipe (FIFO), not a regular file")
    assert time.monotonic() - t0 < 10


def test_a_directory_is_refused(tmp_path):
    refused(render(tmp_path, tmp_path), "it is a directory, not a regular file")


def test_the_project_bytes_budget(tmp_path):
    doc = minimal()
    doc["$schema"] = "x" * 2000
    p = write_project(tmp_path, doc)
    refused(render(p, tmp_path, "--limit", "project_bytes=1000"), str(p),
            "over the project_bytes budget of 1000 (raise it with --limit project_bytes=N)")
    rendered(render(p, tmp_path), tmp_path / "o.png")


def test_a_project_that_grows_while_read_is_cut_at_the_budget(tmp_path):
    """A writer appending to the file cannot make the reader take more than the budget."""
    p = write_project(tmp_path, json.dumps(minimal()))
    stop = threading.Event()

    def grow():
        with open(p, "a") as fh:
            while not stop.is_set():
                fh.write(" " * 65536)
                fh.flush()

    t = threading.Thread(target=grow)
    t.start()
    try:
        time.sleep(0.05)
        o = render(p, tmp_path, "--limit", "project_bytes=200000")
    finally:
        stop.set()
        t.join()
    assert o.crash is None and o.code in (0, 2)  # rendered, or refused for its size
    if o.code == 2:
        refused(o, "project_bytes")


def test_invalid_limit_options(tmp_path):
    p = write_project(tmp_path, minimal())
    refused(render(p, tmp_path, "--limit", "triangles=5"), "--limit: expected NAME=N")
    refused(render(p, tmp_path, "--limit", "pixels=-3"), "must be a positive integer")
    refused(render(p, tmp_path, "--limit", "json_depth=100000"), "at most 400")


@pytest.mark.parametrize("flag", ["mirror", "shadow_receiver"])
@pytest.mark.parametrize("scale", [[1, 1e-160, 1], [1, 1e-300, 1], [1, 5e-324, 1],
                                   [1, 1, 5e-324], [5e-324, 1, 1]])
@pytest.mark.parametrize("command", ["render", "reference"])
def test_a_plane_collapsing_under_its_scale_is_refused_with_its_path(tmp_path, flag, scale,
                                                                    command):
    """(issue 27) was exit 1, "DegenerateError: plane collapses under the transform"."""
    doc = minimal(objects=[{"name": "m", "mesh": {"primitive": "plane"}, flag: True,
                            "transform": {"scale": scale}},
                           {"name": "ball", "mesh": {"primitive": "sphere", "radius": 0.8}}])
    p = write_project(tmp_path, doc)
    refused(run_cli(command, p, "-o", tmp_path / "o.png"), f"{p}: $.objects[0].transform.scale:",
            f"the {flag.replace('_', ' ')}'s plane collapses under this transform")
    assert listing(tmp_path) == ["p.json"]
