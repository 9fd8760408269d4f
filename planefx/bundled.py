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
    return bundled_dir("projects")


def showcase() -> Path:
    """The bundled showcase project, which ``planefx edit`` opens by default."""
    return projects_dir() / "showcase.json"
