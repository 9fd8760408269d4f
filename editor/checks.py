"""The checks of a parsed project that need more than its fields, for :mod:`editor.project`
(SPEC "Limits and trust"): how many objects and lights, before anything walks the document
(:func:`check_counts`); the camera's projection must exist in float32
(:func:`check_projection`), and the meshes (:func:`check_meshes`).

The meshes are checked in this order, so that nothing is allocated for a project over budget: the triangles of the
primitives are counted from their parameters (the ``mesh_triangles`` and ``scene_triangles``
budgets) and every mesh path is confined to the project's folder
(:func:`editor.inputs.mesh_path`) before any mesh is built; then each mesh is built
(:func:`editor.meshes.build_mesh`: files read within the ``mesh_bytes`` budget, refused
without a triangle of non-zero area) and files are counted as they load; each object must
stay within :data:`~editor.scene.MAX_MAGNITUDE` of the origin, and a mirror or receiver must
be planar, with a plane its transform keeps (a scale of 1e-160 on one axis collapses it).
"""
from __future__ import annotations

import math

import numpy as np

from planefx.passes import math3d
from planefx.passes.frame import MAX_LIGHTS
from planefx.passes.limits import Limits
from planefx.passes.math3d import DegenerateError
from planefx.passes.validate import At, show

from . import meshes, meshplanes, textures
from .build import world_matrices
from .inputs import InputFileError, mesh_path
from .scene import MAX_MAGNITUDE, ObjectSpec, primitive_triangles

__all__ = ["check_counts", "check_meshes", "check_projection", "check_textures"]


def check_counts(root: At, limits: Limits) -> None:
    """The decoded document ``root`` has at most the ``objects`` budget of objects and
    :data:`~passes.frame.MAX_LIGHTS` lights (the lengths of its arrays, looked at before
    anything walks their items)."""
    data = root.value
    if not isinstance(data, dict):
        return
    objects, lights = data.get("objects"), data.get("lights")
    if isinstance(objects, list) and len(objects) > limits.objects:
        root.at("objects", None).fail(limits.over("objects", f"{len(objects)} objects"))
    if isinstance(lights, list) and len(lights) > MAX_LIGHTS:
        root.at("lights", None).fail(f"at most {MAX_LIGHTS} lights are supported, "
                                     f"got {len(lights)}")


def check_meshes(objects: list[ObjectSpec], ats: list[At], base_dir, limits: Limits,
                  allow_outside: bool) -> list[int]:
    """The budgets first (the primitives' triangles counted, the different meshes counted,
    mesh paths confined), then every mesh built and checked, files counted as they load.
    Returns each object's triangles."""
    total, distinct = 0, set()

    def count(a: At, n: int) -> None:
        nonlocal total
        total += n
        if total > limits.scene_triangles:
            a.fail(limits.over("scene_triangles", f"{total} triangles up to this object"))

    for obj, a in zip(objects, ats):
        mesh_at = a.at("mesh", a.value["mesh"])
        distinct.add(obj.mesh.file if obj.mesh.file is not None
                     else meshes.mesh_key(obj.mesh))
        if len(distinct) > limits.meshes:
            mesh_at.fail(limits.over("meshes", f"{len(distinct)} different meshes up to "
                                               f"this object"))
        if obj.mesh.file is None:
            n = primitive_triangles(obj.mesh.primitive, obj.mesh.params)
            if n > limits.mesh_triangles:
                mesh_at.fail(limits.over("mesh_triangles", f"{n} triangles"))
            count(a, n)
        else:
            try:
                mesh_path(obj.mesh.file, base_dir, allow_outside=allow_outside)
            except InputFileError as e:
                mesh_at.at("file", None).fail(e.reason)
    corners: dict[str, np.ndarray] = {}  # of each mesh's bounding box, by its key
    triangles, files, from_files = [], set(), 0
    for obj, a, m in zip(objects, ats, world_matrices(objects)):
        mesh_at = a.at("mesh", a.value["mesh"])
        try:
            built = meshes.build_mesh(obj.mesh, base_dir, limits=limits)
        except meshes.MeshLoadError as e:
            (mesh_at if obj.mesh.file is None else mesh_at.at("file", None)).fail(e.reason)
        if obj.mesh.file is not None:
            count(a, built.triangle_count)
            if not obj.mesh.file.lower().endswith((".glb", ".gltf")) and built.key not in files:
                files.add(built.key)  # each file is read once (its header counted first)
                from_files += built.triangle_count
                if from_files > limits.file_triangles:
                    mesh_at.at("file", None).fail(limits.over(
                        "file_triangles", f"{from_files} triangles of mesh files up to this "
                                          f"object"))
        triangles.append(built.triangle_count)
        if built.key not in corners:
            corners[built.key] = _box_corners(built)
        _check_object(obj, a, mesh_at, built, m, corners[built.key])
    check_textures(objects, ats, base_dir, limits, allow_outside)
    return triangles


def _box_corners(mesh) -> np.ndarray:
    """``(8, 3)``: the corners of the mesh's bounding box."""
    lo, hi = mesh.positions.min(axis=0), mesh.positions.max(axis=0)
    return np.array([[(hi if (i >> k) & 1 else lo)[k] for k in range(3)] for i in range(8)])


def check_textures(objects: list[ObjectSpec], ats: list[At], base_dir, limits: Limits,
                   allow_outside: bool) -> None:
    """Every texture confined to the project's folder, read and decoded within budget (each
    image once); all of them together within ``texture_pixels``."""
    total, seen = 0, set()
    for obj, a in zip(objects, ats):
        m = obj.material
        if m.texture is None:
            continue
        at = a.at("material", None).at("texture", m.texture)
        try:
            tex = textures.load_texture(m.texture, base_dir, wrap=m.wrap, filter=m.filter,
                                        limits=limits, allow_outside=allow_outside)
        except textures.TextureError as e:
            at.fail(e.reason)
        if tex.key not in seen:
            seen.add(tex.key)
            w, h = tex.size
            total += w * h
            if total > limits.texture_pixels:
                at.fail(limits.over("texture_pixels", f"{total} texels up to this object"))


def _check_object(obj: ObjectSpec, a: At, mesh_at: At, built, m: np.ndarray,
                  corners: np.ndarray) -> None:
    """What needs the built mesh: the object (its model matrix ``m``, the ``corners`` of its
    mesh's box) stays within MAX_MAGNITUDE of the origin; a mirror or receiver is planar."""
    with np.errstate(all="ignore"):
        reach = float(np.abs(corners @ m[:3, :3].T + m[:3, 3]).max())
    if not reach <= MAX_MAGNITUDE:
        a.at("transform", None).fail(f"puts the object {reach:.3g} scene units from the "
                                     f"origin (at most {MAX_MAGNITUDE:g})")
    if obj.planar:
        flag = "mirror" if obj.mirror else "shadow_receiver"
        try:
            dev, tol = meshplanes.plane_deviation(built)
        except DegenerateError:
            dev, tol = meshplanes.fit_deviation(built)
            if not dev <= tol:  # not flat at all (a closed mesh): say so
                a.at(flag, True).fail(
                    f"the mesh is not planar (a vertex lies {dev:.3g} from its best-fit "
                    f"plane; at most {tol:.3g}, 1e-6 of the bounding-box diagonal)")
            mesh_at.fail(f"has no plane normal (zero area-weighted normal), but a {flag} "
                         f"must be planar")
        if not dev <= tol:
            a.at(flag, True).fail(
                f"the mesh is not planar (a vertex lies {dev:.3g} from its plane; at most "
                f"{tol:.3g}, 1e-6 of the bounding-box diagonal)")
        try:  # the world plane, as editor.build makes it
            with np.errstate(all="ignore"):
                math3d.transform_plane(m, *meshplanes.mesh_plane(built))
        except (DegenerateError, np.linalg.LinAlgError):
            a.at("transform", None).at("scale", None).fail(
                f"the {flag.replace('_', ' ')}'s plane collapses under this transform (a "
                f"scale too close to 0 for float64: {show(list(obj.transform.scale))})")


def check_projection(a: At, fov_deg: float, near: float, far: float) -> None:
    """The projection matrix must exist in float32, as the GL renderer uploads it."""
    try:
        with np.errstate(all="ignore"):
            m = math3d.perspective(math.radians(fov_deg), 1.0, near, far)
            ok = bool(np.isfinite(m.astype(np.float32)).all())
    except (DegenerateError, OverflowError, ZeroDivisionError):
        ok = False
    if not ok:
        a.at("fov_y", fov_deg).fail(
            f"the projection of fov_y {show(fov_deg)}, near {show(near)} and far {show(far)} "
            f"is not finite in float32 (too narrow a field of view, or near and far too close)")
