"""The frame a :class:`planefx.Renderer` keeps of the last project it rendered, and the next
project's frame made from it when nothing but the camera changed: an orbit through the public
API costs what a frame costs (docs/python.md).

"Nothing but the camera" is by value: every other part of the project as it was
(:func:`planefx.fingerprint.watch`: the same pickle, then from the first frame of an orbit on
the very same objects where they can be watched so), whether the project is a new object or
the same one changed in place, and its mesh and texture files of the same times and sizes. The new camera is checked as a fresh render checks it
(:func:`planefx.camera_check.checked_camera`, the same errors).
"""
from __future__ import annotations

import dataclasses
import functools
import operator
from typing import Callable

from planefx.camera_check import checked_camera
from planefx.editor import meshes, textures
from planefx.editor.build import camera_of
from planefx.editor.project import Project
from planefx.fingerprint import watch


class Kept:
    """The last project's frame and what it was made of: ``seen`` (the watch of its parts
    but the camera), its mesh specs and texture files (``meshes``, ``images``, resolved
    against ``base``) and their keys (``files``: path, time and size), the camera's and the
    asked size and the limits (``sizes``), ``name`` (how errors name the project), the checked
    ``camera`` spec of ``frame``, and ``peels`` (the renderer's may_peel of it, None until
    asked: no property of the frame's items depends on its camera)."""

    __slots__ = ("seen", "meshes", "images", "base", "files", "sizes", "name", "frame",
                 "camera", "peels")


def frame_of(last: Kept | None, project: Project, size, limits, build: Callable,
             name_of: Callable[[Project], str]) -> tuple:
    """``(frame, kept)``: the frame of ``project`` at ``size`` (None: the camera's) and what
    to keep of it. From ``last`` (what was kept of the last project, or None) with the new
    camera when all but the camera is as it was; else ``build(project, size,
    limits=limits)`` gives ``(checked project, frame)``. ``name_of(project)`` names the
    project in errors. ``kept`` is None when the project has parts that do not pickle or a
    file that cannot be read (then the next project is built anew too)."""
    rest = _rest_of(type(project))(project)
    try:
        sizes = (tuple(project.camera.size), size, limits)
    except Exception:  # not a camera the check accepts: the build says why
        sizes = None
    if last is not None and last.seen.holds(rest) and last.sizes == sizes:
        if _file_keys(last.meshes, last.images, last.base) == last.files:
            c = checked_camera(project, last.name, last.camera)  # the rest checked before
            last.frame = last.frame.with_camera(camera_of(
                c, c.size if size is None else size, like=(last.camera, last.frame.camera)))
            last.camera, last.seen = c, last.seen.held(rest)
            return last.frame, last
    kept = object.__new__(Kept)
    kept.seen = watch(rest, None if last is None else last.seen)
    kept.sizes, kept.peels = sizes, None
    try:  # the files as they are before the build reads them
        objects = project.objects
        kept.meshes = [o.mesh for o in objects if o.mesh.file]
        kept.images = [o.material.texture for o in objects if o.material.texture is not None]
        kept.base = project.base_dir
        kept.files = _file_keys(kept.meshes, kept.images, kept.base)
    except Exception:  # not a model the check accepts: the build says why
        kept.files = None
    checked, kept.frame = build(project, size, limits=limits)
    if kept.seen is None or kept.files is None or sizes is None:
        return kept.frame, None
    kept.name, kept.camera = name_of(project), checked.camera
    return kept.frame, kept


def _file_keys(mesh_specs: list, images: list, base) -> list | None:
    """The mesh and texture files by path, time and size (as their caches know them), or
    None when one cannot be read."""
    try:
        return ([meshes.mesh_key(m, base) for m in mesh_specs]
                + [textures.file_key(t, base) for t in images])
    except Exception:
        return None


@functools.lru_cache(maxsize=8)
def _rest_of(kind: type) -> Callable[[Project], tuple]:
    """The fields of a project of type ``kind`` but its camera, in their order (a function
    of the project giving their values)."""
    return operator.attrgetter(*(f.name for f in dataclasses.fields(kind) if f.name != "camera"))
