"""The outline plugin's pixels: the ring is the reference silhouette of the selected object
dilated by the disc of ``width_px``, minus the silhouette; every other pixel is the frame
without the plugin, byte for byte."""
from __future__ import annotations

import numpy as np
import pytest

from planefx import reference
from planefx.plugins.outline import ring_mask
from plugscenes import BOX, FLOOR, SPHERE, dilate, frame, render_both, without_plugins
from planefx.passes.plugin import validate_settings
from planefx.passes.settings import SettingsError as PluginSettingsError

ORANGE = np.array([255, 153, 0])


def silhouette(fr, name):
    """(h, w) bool: pixels whose centre ray hits object ``name`` (reference, object alone)."""
    from dataclasses import replace
    alone = replace(without_plugins(fr), items=[it for it in fr.items if it.name == name])
    return reference.render(alone).item >= 0


@pytest.mark.parametrize("width", [1, 3])
def test_ring_matches_the_dilated_silhouette(make_renderer, width):
    fr = frame([FLOOR, BOX, SPHERE], plugins={"outline": {"objects": ["sphere"],
                                                          "color": [1, 0.6, 0], "width_px": width}})
    img, plain, stats = render_both(make_renderer, fr)
    assert {p.name: p.ran for p in stats.passes}["outline"]
    sil = silhouette(fr, "sphere")
    want = ring_mask(sil, width)
    got = (img == ORANGE).all(axis=2) & (plain != ORANGE).any(axis=2)
    wrong = got ^ want
    # ties on the silhouette's edge may go either way; nothing else may differ
    edge = dilate(sil, 1) & ~dilate(~sil, 1) | (dilate(want, 1) & ~dilate(~want, 1))
    assert not (wrong & ~edge).any(), f"{(wrong & ~edge).sum()} ring pixels away from edges"
    assert wrong.sum() <= 0.05 * want.sum(), (wrong.sum(), want.sum())
    # away from the ring: the frame without the plugin
    away = ~dilate(want, 1)
    assert np.array_equal(img[away], plain[away])
    # the ring covers what plain had there completely (opaque colour)
    ring = want & ~edge
    assert ring.sum() > 20 * width
    assert (img[ring] == ORANGE).all()


def test_translucent_ring_blends_once(make_renderer):
    fr = frame([FLOOR, SPHERE], plugins={"outline": {"objects": ["sphere"], "alpha": 0.5,
                                                     "color": [1, 1, 1], "width_px": 4}})
    img, plain, _ = render_both(make_renderer, fr)
    ring = ring_mask(silhouette(fr, "sphere"), 4)
    core = ring & ~dilate(~ring, 1)
    want = np.floor(255 * (0.5 + 0.5 * plain[core] / 255.0) + 0.5)
    assert core.sum() > 50
    assert np.abs(img[core].astype(int) - want).max() <= 1  # once, not once per copy


def test_hidden_parts_are_outlined_too(make_renderer):
    # the box behind the sphere (seen from the eye): its whole silhouette gets the ring
    fr = frame([FLOOR, SPHERE, {**BOX, "transform": {"translation": [1.3, 0.5, -1.0]}}],
               plugins={"outline": {"objects": ["box"], "width_px": 2}})
    img, plain, _ = render_both(make_renderer, fr)
    want = ring_mask(silhouette(fr, "box"), 2)
    got = (img == ORANGE).all(axis=2)
    assert (got & want).sum() >= 0.9 * want.sum()


def test_missing_and_empty_selections(make_renderer):
    fr = frame([FLOOR, SPHERE], plugins={"outline": {"objects": ["sphere", "teapot"]}})
    _, _, stats = render_both(make_renderer, fr)
    rep = {p.name: p for p in stats.passes}["outline"]
    assert rep.ran and rep.reason == "no object named 'teapot'"
    for objects, why in (([], "no objects to outline"),
                         (["teapot"], "none of the objects to outline is in the scene")):
        fr = frame([FLOOR], plugins={"outline": {"objects": objects}})
        img, plain, stats = render_both(make_renderer, fr)
        rep = {p.name: p for p in stats.passes}["outline"]
        assert not rep.ran and rep.reason.startswith(why)
        assert np.array_equal(img, plain)


def test_settings_are_checked():
    from planefx.plugins.outline import OutlinePass
    with pytest.raises(PluginSettingsError, match=r"\$\.passes\.outline\.width_px: must be in \[1, 16\]"):
        validate_settings(OutlinePass, {"width_px": 0})
    with pytest.raises(PluginSettingsError, match=r"\$\.passes\.outline\.objects\[1\]: must be a string"):
        validate_settings(OutlinePass, {"objects": ["a", 3]})
    with pytest.raises(PluginSettingsError, match=r"\$\.passes\.outline\.color\[2\]: must be in \[0, 1\]"):
        validate_settings(OutlinePass, {"color": [0, 0, 2]})
