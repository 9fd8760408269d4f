"""A texture image rewritten on disk between two renders in one process (a script, a notebook
or the editor that renders again after the image was edited) is drawn as it now is: the
loader caches textures by path, modification time and size, and what is built from them
follows (as a rewritten mesh file does)."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
from PIL import Image

import planefx
from planefx import reference
from planefx.api import load_frame
from pixels import compare

ROOT = Path(__file__).resolve().parents[1]
SIZE = (64, 36)
RED = (230, 20, 20)


def test_a_texture_rewritten_between_renders_is_drawn_anew(gl_ctx, tmp_path):
    for part in ("textures", "meshes"):
        shutil.copytree(ROOT / "projects" / part, tmp_path / part)
    shutil.copy(ROOT / "projects" / "gallery.json", tmp_path / "gallery.json")
    path = tmp_path / "gallery.json"
    with planefx.Renderer(ctx=gl_ctx) as r:
        before = r.render(path, size=SIZE)[0].copy()
    stamp = path.stat().st_mtime_ns
    for k, png in enumerate(sorted((tmp_path / "textures").glob("*.png"))):
        Image.fromarray(np.full((8, 8, 3), RED, dtype=np.uint8)).save(png)
        os.utime(png, ns=(stamp + 10**9 * (k + 1),) * 2)  # a new time and size each
    _, frame = load_frame(path, SIZE)
    for it in frame.items:  # every texture is the new image
        assert it.texture is not None and (it.texture.rgba[..., :3] == RED).all(), it.name
    with planefx.Renderer(ctx=gl_ctx) as r:
        after = r.render(path, size=SIZE)[0]
    assert not np.array_equal(before, after)  # the red shows
    assert compare(after, reference.render(frame)).mismatch_fraction == 0.0


def test_a_texture_rewritten_between_renders_of_one_project_object_is_drawn_anew(gl_ctx,
                                                                                 tmp_path):
    """The renderer keeps the last project's frame when only its camera changed: a texture
    file's new time and size count as a change (as a mesh file's do)."""
    for part in ("textures", "meshes"):
        shutil.copytree(ROOT / "projects" / part, tmp_path / part)
    shutil.copy(ROOT / "projects" / "gallery.json", tmp_path / "gallery.json")
    project = planefx.load_project(tmp_path / "gallery.json")
    with planefx.Renderer(ctx=gl_ctx) as r:
        before = r.render(project, size=SIZE)[0].copy()
        stamp = (tmp_path / "gallery.json").stat().st_mtime_ns
        for k, png in enumerate(sorted((tmp_path / "textures").glob("*.png"))):
            Image.fromarray(np.full((8, 8, 3), RED, dtype=np.uint8)).save(png)
            os.utime(png, ns=(stamp + 10**9 * (k + 1),) * 2)
        after = r.render(project, size=SIZE)[0].copy()
    with planefx.Renderer(ctx=gl_ctx) as fresh:
        want = fresh.render(project, size=SIZE)[0]
    assert not np.array_equal(before, after) and np.array_equal(after, want)
    _, frame = load_frame(project, SIZE)
    assert compare(after, reference.render(frame)).mismatch_fraction == 0.0
