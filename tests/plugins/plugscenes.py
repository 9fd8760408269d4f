"""Frames for plugin tests, built through the project loader (so plugin settings travel as in
a project file), and helpers shared by the plugin tests."""
from __future__ import annotations

import copy

import numpy as np

from planefx.editor.build import build_frame
from planefx.editor.project import parse_project
from planefx.passes.discovery import discover

SIZE = (128, 96)


def project_dict(objects, *, plugins=None, background=(0.1, 0.1, 0.12), eye=(4.0, 3.0, 6.0),
                 target=(0.0, 0.5, 0.0)) -> dict:
    return {
        "format": "planefx-project", "version": 1,
        "camera": {"eye": list(eye), "target": list(target), "fov_y": 45, "size": list(SIZE)},
        "background": list(background), "ambient": 0.25,
        "lights": [{"name": "key", "position": [3.0, 6.0, 4.0, 1.0], "intensity": 0.8}],
        "objects": copy.deepcopy(objects),
        "passes": copy.deepcopy(plugins or {}),
    }


FLOOR = {"name": "floor", "mesh": {"primitive": "plane", "size": [30, 30]},
         "material": {"color": [0.7, 0.7, 0.65]}}
BOX = {"name": "box", "mesh": {"primitive": "box", "extents": [1, 1, 1]},
       "transform": {"translation": [-1.2, 0.5, -0.5]}, "material": {"color": [0.85, 0.35, 0.25]}}
SPHERE = {"name": "sphere", "mesh": {"primitive": "sphere", "radius": 0.7, "subdivisions": 3},
          "transform": {"translation": [0.9, 0.7, 0.6]}, "material": {"color": [0.3, 0.55, 0.85]}}


def frame(objects, **kw):
    data = project_dict(objects, **kw)
    return build_frame(parse_project(data, "test.json", "."))


def without_plugins(fr):
    """The same frame with no plugin settings (what the chain renders without them)."""
    from dataclasses import replace
    return replace(fr, passes=replace(fr.passes, plugins={}))


def bundled_passes(fr):
    """Instances of the bundled plugins the frame names (discovered from ``plugins/``)."""
    reg = discover(entry_points=False)
    passes, problems = reg.instantiate(fr.passes.plugins)
    assert problems == [] and reg.problems == []
    return passes


def render_both(make_renderer, fr):
    """(image with the frame's plugins, image of the same frame without any, stats)."""
    r = make_renderer(extra_passes=bundled_passes(fr))
    img, stats = r.render(fr)
    plain, _ = make_renderer().render(without_plugins(fr))
    return img, plain, stats


def dilate(mask: np.ndarray, r: int) -> np.ndarray:
    """Dilation by the square of radius ``r`` pixels."""
    out = mask.copy()
    h, w = mask.shape
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            out[max(0, dy):h - max(0, -dy), max(0, dx):w - max(0, -dx)] |= \
                mask[max(0, -dy):h - max(0, dy), max(0, -dx):w - max(0, dx)]
    return out
