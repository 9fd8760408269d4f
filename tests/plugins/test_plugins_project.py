"""The bundled projects/plugins.json: both example plugins on, at a small size."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from planefx import reference
from planefx.editor.build import build_frame
from planefx.editor.project import load_project
from planefx.plugins.outline import ring_mask
from plugscenes import bundled_passes, dilate, without_plugins

SIZE = (160, 90)


def test_bundled_plugins_project(make_renderer, projects_dir):
    fr = build_frame(load_project(projects_dir / "plugins.json"), size=SIZE)
    assert list(fr.passes.plugins) == ["fog", "outline"]
    passes = bundled_passes(fr)
    img, stats = make_renderer(extra_passes=passes).render(fr)
    order = [p.name for p in stats.passes]
    assert order.index("shadow") < order.index("fog") < order.index("transparent") \
        < order.index("outline")
    assert all(p.ran for p in stats.passes if p.name in ("opaque", "fog", "outline"))
    # without the outline: the outline's ring is the only difference
    no_outline = replace(fr, passes=replace(fr.passes, plugins={
        "fog": fr.passes.plugins["fog"], "outline": {"enabled": False}}))
    fogged, stats2 = make_renderer(extra_passes=bundled_passes(no_outline)).render(no_outline)
    assert {p.name: p.reason for p in stats2.passes}["outline"] == "disabled in the project"
    alone = replace(without_plugins(fr), items=[it for it in fr.items if it.name == "sphere"])
    ring = ring_mask(reference.render(alone).item >= 0, 3)
    changed = (img != fogged).any(axis=2)
    assert changed.sum() > 0.8 * ring.sum()
    assert not (changed & ~dilate(ring, 1)).any()
    # fog changes the image (the background is the fog colour, so it stays)
    plain, _ = make_renderer().render(without_plugins(fr))
    sky = (plain == plain[0, 0]).all(axis=2)
    assert np.array_equal(fogged[sky], plain[sky])
    assert (np.abs(fogged.astype(int) - plain.astype(int)).max(axis=2) > 10).mean() > 0.3
