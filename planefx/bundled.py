"""Where the bundled data folders are: ``projects/`` (sample projects) and ``plugins/``
(example plugin passes), in a source checkout and in an installed wheel alike."""
from __future__ import annotations

from pathlib import Path

import planefx


def bundled_dir(name: str) -> Path:
    """The folder ``name`` of the planefx package (``<repo>/name`` in a checkout,
    ``site-packages/planefx/name`` when installed); KeyError when it is not there."""
    for entry in planefx.__path__:
        folder = Path(entry) / name
        if folder.is_dir():
            return folder
    raise KeyError(f"planefx has no bundled folder {name!r}")


def projects_dir() -> Path:
    """The folder of the bundled sample projects (``planefx.projects_dir()``), wherever
    planefx is installed."""
    return bundled_dir("projects")


def bundled_project(name: str) -> Path:
    """The bundled project ``name`` (``"showcase"``, ``"mirror"``, ...; ``.json`` optional)
    as a path (``planefx.bundled_project``); KeyError naming the bundled ones otherwise."""
    if not isinstance(name, str):
        raise TypeError(f"name: must be a str, got {type(name).__name__}")
    path = projects_dir() / (name if name.endswith(".json") else f"{name}.json")
    if "/" in name or "\\" in name or not path.is_file():
        known = ", ".join(sorted(p.stem for p in projects_dir().glob("*.json")))
        raise KeyError(f"no bundled project {name[:80]!r} (bundled: {known})")
    return path


def showcase() -> Path:
    """The bundled showcase project, which ``planefx edit`` opens by default."""
    return bundled_project("showcase")
