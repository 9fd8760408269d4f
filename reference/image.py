"""The reference image and PNG output."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planefx.passes.srgb import encode_srgb, srgb  # noqa: F401 (the PNG's encode, here too)


def quantize(rgb: np.ndarray) -> np.ndarray:
    """floor(255·c + ½) of colors in [0, 1] as uint8 (values outside are clamped first)."""
    c = np.clip(np.asarray(rgb, dtype=np.float64), 0.0, 1.0)
    return np.floor(255.0 * c + 0.5).astype(np.uint8)


@dataclass(eq=False)
class RefImage:
    """``rgb`` (H, W, 3) float64 in [0, 1] before quantisation, top row first; ``signature``
    (H, W) int64, equal on neighbouring pixels where the image is continuous between them;
    ``item`` (H, W) int64, the index in ``frame.items`` of the primary opaque hit (−1: none);
    ``srgb``: the PNG encodes ``rgb`` with the sRGB transfer function (the physical light
    model), else linearly."""

    rgb: np.ndarray
    signature: np.ndarray
    item: np.ndarray = field(default=None)
    srgb: bool = False

    @property
    def size(self) -> tuple[int, int]:
        return self.rgb.shape[1], self.rgb.shape[0]

    def to_uint8(self) -> np.ndarray:
        return encode_srgb(self.rgb) if self.srgb else quantize(self.rgb)

    def interior_mask(self) -> np.ndarray:
        """(H, W) bool: the "non-edge" pixels where GL and reference must agree (SPEC): those
        whose whole 3x3 neighbourhood inside the image has their signature (same object, same
        reflected object, same shadow bits, same transparent layers). The tests and the
        bench both use this mask."""
        s = self.signature
        h, w = s.shape
        pad = np.pad(s, 1, mode="edge")
        ok = np.ones((h, w), dtype=bool)
        for dy in (0, 1, 2):
            for dx in (0, 1, 2):
                ok &= pad[dy:dy + h, dx:dx + w] == s
        return ok
