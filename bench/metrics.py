"""The bench's error metrics: resampling, mean absolute error and mismatch fractions, and the
reference images they compare with (the SPEC image and a supersampled ideal)."""
from __future__ import annotations

import time

import numpy as np

#: the size errors are measured at (the CPU reference is the slow part)
ERROR_SIZE = (320, 180)
#: rays per pixel side of the supersampled reference
SUPERSAMPLE = 4

def box_down(img: np.ndarray, k: int) -> np.ndarray:
    """(H·k, W·k, C) -> (H, W, C) mean over k×k blocks (float64)."""
    h, w = img.shape[0] // k, img.shape[1] // k
    return img[:h * k, :w * k].reshape(h, k, w, k, -1).mean(axis=(1, 3))


def resample_to(img_u8: np.ndarray, size_px: tuple[int, int]) -> np.ndarray:
    """``img_u8`` (h, w, 3) brought to ``size_px`` (W, H): pixel replication when it is an
    integer factor smaller, box filter (then rounding) when an integer factor larger."""
    h, w = img_u8.shape[:2]
    W, H = size_px
    if (w, h) == (W, H):
        return img_u8
    if W % w == 0 and H % h == 0 and W // w == H // h:
        k = W // w
        return np.repeat(np.repeat(img_u8, k, axis=0), k, axis=1)
    if w % W == 0 and h % H == 0 and w // W == h // H:
        return np.floor(box_down(img_u8.astype(np.float64), w // W) + 0.5).astype(np.uint8)
    raise ValueError(f"cannot resample {w}x{h} to {W}x{H} by an integer factor")


def errors(img_u8: np.ndarray, truth_u8: np.ndarray, mask: np.ndarray | None = None):
    """(mean absolute error in [0, 1], fraction of pixels with a channel off by > 2/255),
    optionally over ``mask`` (h, w) bool only."""
    diff = np.abs(img_u8.astype(np.int16) - truth_u8.astype(np.int16))
    off = diff.max(axis=2) > 2
    if mask is not None:
        n = int(mask.sum())
        return (float(diff[mask].mean()) / 255 if n else 0.0,
                float(off[mask].sum()) / n if n else 0.0)
    return float(diff.mean()) / 255, float(off.mean())


class References:
    """Reference images of one project at the error size, computed once per run.

    ``point_u8`` and ``interior``: ``frame`` (the project's own settings) at ``error_size``,
    one ray per pixel centre: the SPEC image and its non-edge mask (made here).
    ``ss_u8``: the *truth* every row's error is measured against (:meth:`add_truth`): a frame
    (the project's, or one refined by the sweep: e.g. area lights with many samples) rendered
    at ``k`` times the size and box-filtered down, the anti-aliased ideal. ``seconds``: the
    reference renderer's time so far."""

    def __init__(self, frame, error_size):
        from planefx import reference
        t0 = time.perf_counter()
        self.error_size = tuple(error_size)
        point = reference.render(frame.with_size(self.error_size))
        self.point_u8 = point.to_uint8()
        self.interior = point.interior_mask()
        self.point_seconds = self.seconds = time.perf_counter() - t0
        self.ss_u8, self.truth_notes = None, []

    def estimate_truth_seconds(self, k: int) -> float:
        """About how long :meth:`add_truth` takes at ``k``: k² times the rays."""
        return self.point_seconds * k * k

    def add_truth(self, truth, k: int, notes=()) -> None:
        """Render the truth ``truth`` at ``k`` times the error size; ``notes`` say how it
        differs from the project's own frame."""
        from planefx import reference
        from planefx.reference.image import encode_srgb, quantize
        t0 = time.perf_counter()
        W, H = self.error_size
        big = reference.render(truth.with_size((W * k, H * k)))
        self.ss_u8 = (encode_srgb if big.srgb else quantize)(box_down(big.rgb, k))
        self.truth_notes = list(notes)
        self.seconds += time.perf_counter() - t0
