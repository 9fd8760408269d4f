"""Comparing a GL image with the reference renderer's (SPEC: every pixel except edges)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TOLERANCE = 2  # /255, per channel


@dataclass
class Comparison:
    mismatch_fraction: float  # of the compared pixels, those off by more than TOLERANCE
    max_diff: int             # largest channel difference over compared pixels
    compared: int             # number of compared (non-edge, in-region) pixels
    mismatched: np.ndarray    # (h, w) bool

    def __str__(self) -> str:
        return (f"{self.mismatch_fraction:.4%} of {self.compared} pixels off by > {TOLERANCE}/255 "
                f"(max {self.max_diff})")


def compare(gl_image: np.ndarray, ref, region: np.ndarray | None = None,
            tolerance: int = TOLERANCE) -> Comparison:
    """Compare (h, w, 3) uint8 ``gl_image`` with ``ref`` (a reference RefImage) on non-edge
    pixels, optionally only inside ``region`` (h, w) bool."""
    mask = ref.interior_mask()
    if region is not None:
        mask &= region
    diff = np.abs(gl_image.astype(int) - ref.to_uint8().astype(int)).max(axis=2)
    bad = (diff > tolerance) & mask
    n = int(mask.sum())
    return Comparison(float(bad.sum()) / max(n, 1), int(diff[mask].max()) if n else 0, n, bad)
