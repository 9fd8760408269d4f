"""glTF 2.0 in and out of planefx projects, for the command line and for Python
(docs/gltf.md): :func:`import_scene` writes a project (with ``meshes/`` and ``textures/``
beside it), :func:`export_scene` a ``.glb``. Both check every output before writing
(:func:`editor.files.check_outputs`: regular files or new paths only) and write atomically.
"""
from __future__ import annotations

from pathlib import Path

from planefx.editor.files import atomic_write, check_outputs
from planefx.editor.gltf_export import export_glb
from planefx.editor.gltf_import import import_gltf
from planefx.api import input_files
from planefx.editor.project import ProjectError, load_project
from planefx.passes.limits import DEFAULT_LIMITS, Limits
from planefx.passes.validate import InputError

__all__ = ["import_scene", "export_scene"]


def import_scene(scene, out, *, limits: Limits = DEFAULT_LIMITS,
                 mirrors_from_planes: bool = False) -> list[str]:
    """Import the glTF file ``scene`` into the project file ``out``; the summary's lines
    (every feature dropped, named once). Raises :class:`ProjectError` for a bad scene and
    :class:`editor.files.OutputPathError` for an output that may not be written."""
    scene = Path(scene)
    out = check_outputs({"-o": out}, inputs=[scene])["-o"]
    try:
        imported = import_gltf(scene, out, limits=limits, mirrors_from_planes=mirrors_from_planes)
    except InputError as e:
        raise ProjectError(e.file or str(scene), e.json_path, e.reason) from None
    for rel in imported.files:  # meshes/ and textures/ beside the project
        (out.parent / rel).parent.mkdir(exist_ok=True)
    check_outputs({rel: out.parent / rel for rel in imported.files}, inputs=[scene])
    imported.write()
    return list(imported.summary)


def export_scene(project, out, *, limits: Limits = DEFAULT_LIMITS,
                 allow_outside_meshes: bool = False) -> tuple[int, list[str]]:
    """Export the project file ``project`` as the binary glTF ``out``; ``(bytes written,
    the summary's lines)``. Raises as :func:`import_scene` does."""
    project = Path(project)
    loaded = load_project(project, limits=limits, allow_outside_meshes=allow_outside_meshes)
    out = check_outputs({"-o": out}, inputs=[project, *input_files(loaded)])["-o"]
    data, summary = export_glb(loaded, limits=limits)
    atomic_write(out, lambda tmp: tmp.write_bytes(data))
    return len(data), list(summary)
