"""planefx: a scene editor whose renderer chains pluggable effect passes.

The one installed top-level name. Its subpackages live in the repository's own folders
(``editor/``, ``passes/``, ``reference/``, ``plugins/``), mapped to ``planefx.editor``,
``planefx.passes``, ... by the build configuration (``pyproject.toml``).
"""
from __future__ import annotations

from pathlib import Path as _Path

# In a source checkout this file sits in ``<repo>/planefx/`` beside the subpackages' folders:
# let ``planefx.passes`` resolve to ``<repo>/passes`` there too (a wheel holds them inside).
_repo = _Path(__file__).resolve().parent.parent
if (_repo / "pyproject.toml").is_file() and (_repo / "passes" / "chain.py").is_file():
    __path__.append(str(_repo))
del _Path, _repo
