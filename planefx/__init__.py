"""planefx: a scene editor whose renderer chains pluggable effect passes.

The public API (docs/python.md)::

    import planefx
    image, stats = planefx.render(planefx.bundled_project("showcase"), size=(640, 360))
    with planefx.Renderer(samples=4) as r:           # one GL context for many frames
        for path in paths:
            image, stats = r.render(path)
    project = planefx.load_project("scene.json")     # the model: planefx.Project
    project.objects.append(planefx.ObjectSpec("ball", planefx.MeshSpec.of("sphere")))
    planefx.save_project(project, "scene2.json")

Every name is imported on first use (``import planefx`` stays cheap). ``planefx`` is the one
installed top-level name; its subpackages live in the repository's own folders
(``editor/``, ``passes/``, ...), mapped to ``planefx.editor``, ``planefx.passes``, ... by the
build configuration (``pyproject.toml``).
"""
from __future__ import annotations

from pathlib import Path as _Path

#: public name -> the module that defines it
_EXPORTS = {
    **dict.fromkeys(["render", "Renderer", "BudgetError", "Limits", "DEFAULT_LIMITS",
                     "load_project", "save_project"], "planefx.api"),
    **dict.fromkeys(["parse_project", "check_project", "project_to_json", "ProjectError"],
                    "planefx.editor.project"),
    **dict.fromkeys(["Project", "ObjectSpec", "MeshSpec", "CameraSpec", "LightSpec",
                     "TransformSpec", "MaterialSpec", "PRIMITIVES"], "planefx.editor.scene"),
    "import_scene": "planefx.scenes",
    "export_scene": "planefx.scenes",
    "projects_dir": "planefx.bundled",
    "bundled_project": "planefx.bundled",
    "FrameStats": "planefx.passes.chain",
    "PassReport": "planefx.passes.chain",
}

__all__ = ["__version__", *_EXPORTS]

# In a source checkout this file sits in ``<repo>/planefx/`` beside the subpackages' folders:
# let ``planefx.passes`` resolve to ``<repo>/passes`` there too (a wheel holds them inside).
_repo = _Path(__file__).resolve().parent.parent
if (_repo / "pyproject.toml").is_file() and (_repo / "passes" / "chain.py").is_file():
    __path__.append(str(_repo))
del _Path, _repo


def _version() -> str:
    """The installed distribution's version (``pyproject.toml``'s)."""
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("planefx")
    except PackageNotFoundError:  # a checkout on sys.path, never installed
        return "0+unknown"


def __getattr__(name: str):
    """The API names, imported on first use."""
    if name == "__version__":
        return _version()
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'planefx' has no attribute {name!r}")
    import importlib
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The public names (and the module's own dunders)."""
    return sorted({*__all__, *(n for n in globals() if n.startswith("__"))})
