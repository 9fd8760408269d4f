"""Importing a mesh file: the file is kept beside the project and the object is fitted to the
scene.

- **Where the file goes.** A file already inside the project's folder is named by its path
  relative to that folder. Any other file is copied into ``meshes/`` beside the project
  (``meshes/ant.ply``; ``ant-1.ply``... when another file has that name, the same file is
  reused) and named ``meshes/ant.ply``, so a project folder can be moved or sent as a whole.
  An untitled project keeps the absolute path until it is first saved; saving copies it then
  (:func:`localise_meshes`).
- **Fitting.** A mesh far larger or smaller than the scene's objects (a 32-unit scan in a
  scene of 1-unit objects) is scaled uniformly to the size of a typical object of the scene
  (the median largest extent of its ordinary objects; a quarter of the scene's extent when it
  has none; 1 unit in an empty scene), and placed standing on the floor (the top of the
  horizontal shadow receivers, else the bottom of the scene, else y = 0) at the free spot
  nearest the view's target (:mod:`.placement`). The status line says what was done.
"""
from __future__ import annotations

import filecmp
import os
import shutil
from pathlib import Path

import numpy as np

from .. import meshes
from ..build import build_frame
from ..files import atomic_write
from ..scene import MeshSpec, ObjectSpec, Project, TransformSpec
from ..state import AppState
from .edits import tidy, unique_name
from .objects import add_object
from .placement import floor_height, free_spot

__all__ = ["import_mesh", "localise_meshes", "fit_to_scene", "MESH_FOLDER", "FIT_BAND"]

#: Where imported meshes are copied, relative to the project's folder.
MESH_FOLDER = "meshes"
#: A mesh whose size is within this factor of the scene's typical object size is not scaled.
FIT_BAND = 3.0


def _inside(path: Path, folder: Path) -> str | None:
    """``path`` relative to ``folder`` (POSIX text) when it lies inside it, else None."""
    try:
        return path.resolve().relative_to(folder.resolve()).as_posix()
    except ValueError:
        return None


def _copy_into(folder: Path, src: Path) -> str:
    """Copy ``src`` into ``folder/meshes/`` (atomically; an identical file there is reused);
    returns its path relative to ``folder``."""
    dest_dir = folder / MESH_FOLDER
    dest_dir.mkdir(parents=True, exist_ok=True)
    stem, suffix = src.stem, src.suffix
    for i in range(10_000):
        dest = dest_dir / (f"{stem}{suffix}" if i == 0 else f"{stem}-{i}{suffix}")
        if not dest.exists():
            atomic_write(dest, lambda tmp: shutil.copyfile(src, tmp))
            break
        if dest.is_file() and filecmp.cmp(src, dest, shallow=False):
            break
    return dest.relative_to(folder).as_posix()


def localise_meshes(project: Project, folder: Path) -> dict[int, str]:
    """For each object whose mesh file lies outside ``folder`` (the folder a project is being
    saved to), copy the file into ``folder/meshes/``. Returns {object index: the mesh path
    relative to ``folder``}; the project itself is not changed."""
    out = {}
    for i, obj in enumerate(project.objects):
        if obj.mesh.file is None:
            continue
        src = Path(obj.mesh.file)
        src = src if src.is_absolute() else project.base_dir / src
        if _inside(src, folder) is None:
            out[i] = _copy_into(folder, src)
    return out


def _typical_size(project: Project) -> tuple[float, float]:
    """(size of a typical object, height of the floor) of ``project`` (see the docstring)."""
    items = build_frame(project, (16, 16)).items
    if not items:
        return 1.0, 0.0
    ordinary = [it for it in items if not (it.mirror or it.receiver)]
    size = (float(np.median([np.max(it.bounds[1] - it.bounds[0]) for it in ordinary]))
            if ordinary else 0.0)
    if not size > 0:
        lo = np.min([it.bounds[0] for it in items], axis=0)
        hi = np.max([it.bounds[1] for it in items], axis=0)
        size = float(np.max(hi - lo)) / 4.0 or 1.0
    floor = floor_height(items)
    return size, floor


def fit_to_scene(project: Project, mesh, near=None) -> tuple[TransformSpec, str]:
    """The transform that fits ``mesh`` (a :class:`passes.frame.Mesh`, local coordinates) to
    ``project``, standing on the floor at the free spot nearest ``near`` (default the
    camera's target; :mod:`.placement`), and a sentence saying what it did."""
    lo, hi = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    extent = float(np.max(hi - lo)) or 1.0
    size, floor = _typical_size(project)
    ratio = extent / size
    scale = 1.0
    what = f"{extent:.3g} units across"
    if ratio > FIT_BAND or ratio < 1.0 / FIT_BAND:
        scale = tidy(size / extent, size / extent, 3)
        what += f", scaled by {scale:g} to the size of the scene's objects"
    t = free_spot(project, scale * lo, scale * hi,
                  project.camera.target if near is None else near)
    return (TransformSpec(translation=t, scale=(scale, scale, scale)),
            f"{what}, standing on the floor (y = {tidy(floor, size, 6):g})")


def import_mesh(state: AppState, path, *, fit: bool = True) -> str:
    """Add an object whose mesh is the file at ``path`` (any format trimesh loads; a relative
    path is relative to the current directory, as typed in a terminal), fitted to the scene
    (``fit``); selects it and returns its name. See the module docstring for where the file
    goes. A file trimesh cannot load raises ValueError saying why; nothing is added then."""
    src = Path(os.path.expanduser(str(path))).absolute()
    try:
        mesh = meshes.build_mesh(MeshSpec.from_file(str(src)))
    except meshes.MeshLoadError as e:
        raise ValueError(e.reason) from None
    note = ""
    if state.project.path is None:
        file = str(src)
        note = f"; it will be copied into {MESH_FOLDER}/ beside the project when you save"
    else:
        folder = state.project.base_dir
        file = _inside(src, folder)
        if file is None:
            try:
                file = _copy_into(folder, src)
            except OSError as e:
                raise ValueError(f"cannot copy {src} into {folder / MESH_FOLDER} "
                                 f"({e.strerror or e})") from None
            note = f"; copied to {file}"
    transform, fitted = (fit_to_scene(state.project, mesh, state.view.camera.target) if fit
                         else (TransformSpec(), ""))
    name = unique_name(state.project, src.stem or "mesh")
    add_object(state, ObjectSpec(name=name, mesh=MeshSpec.from_file(file), transform=transform),
               f"import {src.name}")
    state.status = f"imported {src.name}: {fitted}{note}" if fit else f"imported {src.name}{note}"
    return name
