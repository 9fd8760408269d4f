"""The budgets input is checked against before anything is allocated (SPEC "Limits and trust").

A project may come from someone else, so everything that costs memory or time in proportion
to what a file says is bounded: triangles per mesh and per scene, objects, different meshes
and transparent objects per scene, what one frame draws (views, draws and their triangles:
:mod:`editor.workload`), pixels (width x height x MSAA samples), JSON nesting depth and items
(counted on the text, before it is decoded), bytes read from a project or mesh file,
``--repeat``, the seconds a plugin's code may run per call, and bytes and texels of textures.
Each budget has a name; ``planefx render --limit NAME=N`` (and the editor's limits setting)
raises it, and an input over a budget is refused with a message naming the budget and how
to raise it (:meth:`Limits.over`).

The defaults keep every accepted project's whole ``planefx render`` at its camera's default
size (1280x720) to about 2 s and 500 MB on these machines (docs/limits.md has the
measurements).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

__all__ = ["Limits", "DEFAULT_LIMITS", "LIMIT_HELP", "MAX_JSON_DEPTH", "RAISE_IN_PYTHON",
           "RAISE_ON_COMMAND_LINE"]

#: the json_depth budget may be raised this far (the checks and the writer recurse per level)
MAX_JSON_DEPTH = 400

#: What each budget bounds, in words (docs, ``--help`` and messages).
LIMIT_HELP = {
    "mesh_triangles": "triangles in one mesh",
    "scene_triangles": "triangles in the whole scene (every object's mesh counted)",
    "file_triangles": "triangles of a scene's OBJ, PLY, OFF and STL files together (trimesh "
                      "parses and processes them)",
    "pixels": "pixels of one image times its MSAA samples (width x height x max(1, samples))",
    "objects": "objects in one scene",
    "meshes": "different meshes in one scene (each is built and uploaded once)",
    "views": "views one frame draws the scene through (the camera's and every reflection's)",
    "transparent": "transparent objects in one scene (each is sorted and drawn on its own)",
    "draws": "object draws of one frame (every view's objects and shadows, counted up front)",
    "drawn_triangles": "triangles all the draws of one frame send (every view counted)",
    "json_depth": "nesting depth of a JSON document (objects and arrays)",
    "json_items": "values and keys in a JSON document (an empty {} or [] counts one)",
    "project_bytes": "bytes of a project file",
    "mesh_bytes": "bytes of a mesh file",
    "texture_bytes": "bytes of one texture image file (PNG or JPEG, encoded)",
    "texture_pixels": "texels of all of a scene's textures together (width x height each)",
    "repeat": "frames one --repeat may render",
    "plugin_seconds": "seconds one call into a plugin (its import, setup, draw, release) may take",
}


#: how a message says to raise budget ``{name}``: in the Python API's words (the default) and
#: in the command line's (the limits the CLI makes)
RAISE_IN_PYTHON = "limits=planefx.Limits({name}=N)"
RAISE_ON_COMMAND_LINE = "--limit {name}=N"


@dataclass(frozen=True)
class Limits:
    """One value per budget (see :data:`LIMIT_HELP`); all positive integers. ``raise_with``
    is not a budget: how :meth:`over` tells the user to raise one (:data:`RAISE_IN_PYTHON`
    or :data:`RAISE_ON_COMMAND_LINE`)."""

    mesh_triangles: int = 350_000
    scene_triangles: int = 350_000
    file_triangles: int = 20_000
    pixels: int = 1 << 23
    objects: int = 2000
    meshes: int = 200
    views: int = 64
    transparent: int = 800
    draws: int = 20_000
    drawn_triangles: int = 4_000_000
    json_depth: int = 32
    json_items: int = 250_000
    project_bytes: int = 16 << 20
    mesh_bytes: int = 128 << 20
    texture_bytes: int = 64 << 20
    texture_pixels: int = 1 << 23
    repeat: int = 1000
    plugin_seconds: int = 10
    raise_with: str = field(default=RAISE_IN_PYTHON, compare=False, repr=False)

    def over(self, name: str, amount) -> str:
        """The reason for ``amount`` going over budget ``name``: what the budget is and how
        to raise it, e.g. ``2097152 triangles, over the mesh_triangles budget of 1000000
        (raise it with --limit mesh_triangles=N)`` (from the CLI's limits)."""
        return (f"{amount}, over the {name} budget of {getattr(self, name)} "
                f"(raise it with {self.raise_with.format(name=name)})")

    def with_overrides(self, items) -> "Limits":
        """These limits with ``NAME=N`` texts applied (ValueError saying what is wrong)."""
        known = set(LIMIT_HELP)
        changes = {}
        for text in items:
            name, sep, value = str(text).partition("=")
            name = name.strip()
            if not sep or name not in known:
                raise ValueError(f"--limit: expected NAME=N with NAME one of "
                                 f"{', '.join(sorted(known))}, got {text[:80]!r}")
            try:
                f = float(value)
            except ValueError:
                f = math.nan
            if not (f.is_integer() and 1 <= f <= 2.0 ** 62):
                raise ValueError(f"--limit {name}: must be a positive integer, got "
                                 f"{value[:40]!r}")
            n = int(f)
            if name == "json_depth" and n > MAX_JSON_DEPTH:
                raise ValueError(f"--limit json_depth: at most {MAX_JSON_DEPTH} (deeper "
                                 f"documents cannot be checked and saved), got {n}")
            changes[name] = n
        return replace(self, **changes)


DEFAULT_LIMITS = Limits()
