"""Turn a :class:`~editor.scene.Project` into the plain :class:`passes.frame.Frame` data that the
GL chain and the CPU reference render.

Degrees become radians here, once (``fov_y_deg``, ``rotation_deg``). Meshes come from the
content cache of :mod:`editor.meshes`, so rebuilding a frame after an edit is cheap. An
object that has not changed since the last frame or the one before keeps its very
:class:`~passes.frame.DrawItem` (by value: mesh, transform, material, flags), and with it
what the chain caches per item (world positions, bounds, its key), so a frame of an orbit
costs nothing per unchanged object. The
scene's triangles are counted from the primitives' parameters before any mesh is built, so an
edit that would go over the ``scene_triangles`` budget is refused before it costs memory.
"""
from __future__ import annotations

import copy
import itertools
import math
import threading

import numpy as np

from planefx.passes import frame as fr
from planefx.passes import math3d
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.memo import Memo

from . import meshes, meshplanes, textures
from .scene import CameraSpec, ObjectSpec, Project, primitive_triangles

__all__ = ["build_frame", "build_item", "world_from_local", "world_matrices", "camera_of"]


def world_from_local(obj: ObjectSpec) -> np.ndarray:
    """``(4, 4)`` model matrix T · Rz · Ry · Rx · S of ``obj`` (rotation converted to radians)."""
    return world_matrices([obj])[0]


def world_matrices(objects: list[ObjectSpec]) -> list[np.ndarray]:
    """:func:`world_from_local` of each object (a new array each), those of transforms not
    seen lately computed together (:func:`passes.math3d.model_matrices`) and kept by value:
    the loader's checks compute a project's, its frame's items find them."""
    keys = [(tuple(t.translation), tuple(t.rotation_deg), tuple(t.scale))
            for t in (o.transform for o in objects)]
    with _MATRIX_LOCK:
        new = list(dict.fromkeys(k for k in keys if k not in _MATRICES))
        if new:
            tr, rot, sc = zip(*new)
            rad = [[math.radians(a) for a in r] for r in rot]
            _MATRICES.update(zip(new, math3d.model_matrices(tr, rad, sc)))
        out = [_MATRICES[k].copy() for k in keys]
        extra = len(_MATRICES) - max(_MATRICES_KEPT, len(new))
        for old in list(itertools.islice(_MATRICES, max(0, extra))):
            del _MATRICES[old]
        return out


#: model matrices by transform (translation, rotation_deg, scale), the latest last: at
#: least this many, and every one of the latest batch
_MATRICES: dict[tuple, np.ndarray] = {}
_MATRICES_KEPT = 1 << 13
_MATRIX_LOCK = threading.Lock()


def build_item(obj: ObjectSpec, base_dir=".", *, limits: Limits = DEFAULT_LIMITS
               ) -> fr.DrawItem:
    """One :class:`passes.frame.DrawItem`; mirrors and receivers get their world plane.

    Raises :class:`passes.math3d.DegenerateError` for a mirror/receiver without a plane normal
    (the loader reports that as a project error first), :class:`editor.meshes.MeshLoadError`
    (:class:`editor.textures.TextureError` for a texture)
    for a mesh that cannot be built within ``limits``.
    """
    mesh = meshes.build_mesh(obj.mesh, base_dir, limits=limits)
    t, mat = obj.transform, obj.material
    key = (obj.name, mesh, _floats(t.translation), _floats(t.rotation_deg), _floats(t.scale),
           _floats(mat.color), float(mat.alpha), bool(obj.mirror), bool(obj.shadow_receiver),
           bool(obj.casts_shadow_effective), mat.texture, mat.wrap, mat.filter,
           None if mat.texture is None else textures.file_key(mat.texture, base_dir))
    with _LOCK:
        item = _ITEMS.get(key)
        if item is None:
            item = _ITEMS.put(key, _new_item(obj, mesh, base_dir, limits))
    return item


#: DrawItems of the frames built lately, by value (a generation per build_frame)
_ITEMS = Memo(limit=1 << 16, max_bytes=1 << 62)
_LOCK = threading.Lock()


def _floats(v) -> tuple[float, ...]:
    return tuple(float(x) for x in v)


def _new_item(obj: ObjectSpec, mesh: fr.Mesh, base_dir, limits: Limits) -> fr.DrawItem:
    m = world_from_local(obj)
    plane = None
    if obj.mirror or obj.shadow_receiver:
        n, d = meshplanes.mesh_plane(mesh)
        wn, wd = math3d.transform_plane(m, n, d)
        plane = fr.Plane(normal=wn, d=wd)
    return fr.DrawItem(
        name=obj.name, mesh=mesh, world_from_local=m,
        color=np.array(obj.material.color, dtype=np.float64),
        alpha=float(obj.material.alpha), mirror=bool(obj.mirror),
        receiver=bool(obj.shadow_receiver), casts_shadow=obj.casts_shadow_effective,
        plane=plane, texture=None if obj.material.texture is None else textures.load_texture(
            obj.material.texture, base_dir, wrap=obj.material.wrap,
            filter=obj.material.filter, limits=limits))


def camera_of(spec: CameraSpec, size_px, like: tuple | None = None) -> fr.Camera:
    """The :class:`passes.frame.Camera` of a camera spec at ``size_px`` (width, height).
    ``like``: ``(spec, camera)`` made before: when ``spec`` holds the very same ``up``, field of
    view, near and far (values no one can change in place) at the same size, the camera made
    keeps that one's numbers and its ``target`` array too if the target is the same object (a
    moving camera's frames: the arrays they share made read-only)."""
    if like is not None:
        last_spec, last = like
        if (spec.up is last_spec.up and spec.fov_y_deg is last_spec.fov_y_deg
                and spec.near is last_spec.near and spec.far is last_spec.far
                and tuple(size_px) == last.size_px):
            out = object.__new__(fr.Camera)  # dataclasses.replace(last, ...) without __init__
            d = out.__dict__
            d.update(last.__dict__)
            d["eye"] = np.array(spec.eye, dtype=np.float64)
            if spec.target is not last_spec.target:
                d["target"] = np.array(spec.target, dtype=np.float64)
            d["target"].setflags(write=False)
            d["up"].setflags(write=False)
            return out
    return fr.Camera(eye=np.array(spec.eye, dtype=np.float64),
                     target=np.array(spec.target, dtype=np.float64),
                     up=np.array(spec.up, dtype=np.float64),
                     fov_y_rad=math.radians(spec.fov_y_deg), near=float(spec.near),
                     far=float(spec.far), size_px=tuple(int(x) for x in size_px))


def build_frame(project: Project, size: tuple[int, int] | None = None, *,
                limits: Limits = DEFAULT_LIMITS) -> fr.Frame:
    """The :class:`passes.frame.Frame` of ``project``; ``size`` (width, height) in pixels
    overrides ``camera.size``. :class:`editor.meshes.MeshLoadError` when its meshes go over
    ``limits`` (the primitives' triangles counted before anything is built)."""
    total = sum(primitive_triangles(o.mesh.primitive, o.mesh.params)
                for o in project.objects if o.mesh.file is None)
    if total > limits.scene_triangles:
        raise meshes.MeshLoadError(limits.over("scene_triangles", f"{total} triangles"))
    c = project.camera
    if size is None:
        size = c.size
    size = tuple(int(x) for x in size)
    if len(size) != 2 or min(size) < 1:
        raise ValueError(f"size must be (width, height) with both >= 1, got {size!r}")
    camera = camera_of(c, size)
    lights = [fr.Light(position=np.array(li.position, dtype=np.float64),
                       color=np.array(li.color, dtype=np.float64),
                       intensity=float(li.intensity), name=li.name, radius=float(li.radius),
                       angle_rad=math.radians(li.angle_deg), samples=int(li.samples))
              for li in project.lights]
    base = project.base_dir
    with _LOCK:
        _ITEMS.next_frame()
    items = [build_item(o, base, limits=limits) for o in project.objects]
    return fr.Frame(camera=camera, items=items, lights=lights,
                    background=np.array(project.background, dtype=np.float64),
                    ambient=float(project.ambient), passes=copy.deepcopy(project.passes),
                    light_model=project.light_model)
