"""The viewport's upload path: the chain's image is recognised as the RGB view of its RGBA
readback (so its RGBA rows go up as they are), anything else is copied first."""
from __future__ import annotations

import numpy as np

from planefx.editor import viewport


def test_the_readback_view_is_recognised_and_other_arrays_are_not():
    buf = np.random.default_rng(1).integers(0, 256, (5, 7, 4), dtype=np.uint8)
    image = buf[::-1, :, :3]  # as FrameTarget.read returns it
    rows = viewport._rows_of(image)
    assert rows is buf  # bottom row first, as GL reads and uploads rows
    assert viewport._rows_of(image.copy()) is None
    assert viewport._rows_of(buf[:, :, :3]) is None  # bottom row first
    assert viewport._rows_of(buf[:0:-1, :, :3]) is None  # not the whole buffer


def test_the_alpha_test_finds_any_alpha_below_255():
    buf = np.full((3, 4, 4), 255, dtype=np.uint8)
    assert buf.view(np.uint32).min() >= viewport._OPAQUE
    buf[2, 1, 3] = 254
    buf[2, 1, :3] = 255
    assert buf[::-1].view(np.uint32).min() < viewport._OPAQUE
