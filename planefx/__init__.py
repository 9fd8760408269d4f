"""planefx: a scene editor whose renderer chains pluggable effect passes.

The public API (:mod:`planefx.api`)::

    import planefx
    image, stats = planefx.render("projects/showcase.json", size=(640, 360))
    with planefx.Renderer(samples=4) as r:           # one GL context for many frames
        for path in paths:
            image, stats = r.render(path)
    project = planefx.load_project("scene.json")     # the editable model

``planefx`` is the one installed top-level name. Its subpackages live in the repository's
own folders (``editor/``, ``passes/``, ``reference/``, ``plugins/``, ``bench/``), mapped to
``planefx.editor``, ``planefx.passes``, ... by the build configuration (``pyproject.toml``).
"""
from __future__ import annotations

from pathlib import Path as _Path

__all__ = ["load_project", "render", "Renderer", "ProjectError"]

# In a source checkout this file sits in ``<repo>/planefx/`` beside the subpackages' folders:
# let ``planefx.passes`` resolve to ``<repo>/passes`` there too (a wheel holds them inside).
_repo = _Path(__file__).resolve().parent.parent
if (_repo / "pyproject.toml").is_file() and (_repo / "passes" / "chain.py").is_file():
    __path__.append(str(_repo))
del _Path, _repo


def __getattr__(name: str):
    """The API names, imported on first use (``import planefx`` stays cheap)."""
    if name in __all__:
        from . import api
        return getattr(api, name)
    raise AttributeError(f"module 'planefx' has no attribute {name!r}")
