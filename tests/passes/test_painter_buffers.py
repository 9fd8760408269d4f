"""The scene painter's GPU buffers grown between frames (an instance buffer too small for a
draw's rows: its vertex arrays made again; a larger multi-draw; new meshes in the arena): every
frame's image is the one a fresh renderer makes of it and matches the reference renderer, and
no GL error is left."""
from __future__ import annotations

import numpy as np

from planefx import reference
from pixels import compare
from stress import scenes


def _crowd(n: int) -> dict:
    """The showcase scene with ``n`` small spheres and boxes on its floor (two meshes, many
    items each: one draw of many rows per pass)."""
    doc = scenes.showcase_like(size=(48, 27))
    for i in range(n):
        x, z = (i % 10 - 4.5) * 0.35, (i // 10 - 4.5) * 0.35
        mesh = ({"primitive": "sphere", "radius": 0.12, "subdivisions": 1} if i % 2 else
                {"primitive": "box", "extents": [0.2, 0.2, 0.2]})
        doc["objects"].append(scenes._obj(f"c{i}", mesh, (x, 0.15, z),
                                          color=(0.2 + 0.004 * i, 0.5, 0.9)))
    return doc


def test_grown_buffers_draw_what_a_fresh_renderer_draws(make_renderer):
    small = scenes.frame_of(scenes.showcase_like(size=(48, 27)))
    big = scenes.frame_of(_crowd(150))  # 75 items of one mesh: more rows than 64
    kept = make_renderer()
    buffers = kept.chain.painter._buffers
    for k, frame in enumerate((small, big, small, big)):
        image, _ = kept.render(frame)
        image = image.copy()
        fresh, _ = make_renderer().render(frame)
        assert np.array_equal(image, fresh), k
        if k < 2:  # (the last two repeat these frames)
            assert compare(image, reference.render(frame)).mismatch_fraction == 0.0, k
    assert buffers._capacity > 64  # (rows) the instance buffer grew past its first size
