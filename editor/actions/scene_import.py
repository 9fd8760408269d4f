"""File > Import Scene…: a glTF 2.0 scene becomes a project beside it (``SCENE.json``, or
``SCENE-1.json``… when that exists; its meshes and textures in ``meshes/`` and
``textures/``), which is then opened (asking first about unsaved changes) and the import's
summary shown (:func:`editor.gltf_import.import_gltf`, the same as ``planefx import``)."""
from __future__ import annotations

from pathlib import Path

from planefx.passes.validate import InputError

from ..gltf_import import import_gltf
from ..state import AppState
from .files import guarded

__all__ = ["import_scene"]


def _free_name(scene: Path) -> Path:
    for i in range(10_000):
        path = scene.with_name(f"{scene.stem}{'' if i == 0 else f'-{i}'}.json")
        if not path.exists():
            return path
    raise ValueError(f"{scene}: no free project name beside it")


def import_scene(state: AppState, scene) -> Path:
    """Import ``scene`` into a new project beside it and open that (see the module); the
    project's path. ValueError (one line) for a file refused."""
    scene = Path(scene)
    if not scene.is_file():
        raise ValueError(f"{scene}: no such file")
    target = _free_name(scene)
    try:
        imported = import_gltf(scene, target, limits=state.limits)
        for rel in imported.files:
            (target.parent / rel).parent.mkdir(exist_ok=True)
        imported.write()
    except (InputError, OSError) as e:
        raise ValueError(str(e)) from None
    guarded(state, "open", target)
    state.tell(f"Imported {scene.name} as {target.name}:\n" + "\n".join(imported.summary))
    return target
