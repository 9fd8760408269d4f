"""``planefx batch --check``: an image against a golden PNG, the way the tests compare a render
with the reference (SPEC: non-edge pixels within 2/255 per channel).

A golden PNG carries no object signature, so its edges are found in its colours: a pixel is
an *edge* when a pixel of its 3x3 neighbourhood (inside the image) differs from it by more
than 2/255 in some channel. Such a pixel may legitimately take its neighbour's colour when a
silhouette moves by one pixel, so it is not compared; every other pixel must be within 2/255.
On smooth shading the neighbours of a pixel differ by less than that, so almost all of a
surface is compared (docs/cli.md gives the fractions for the bundled projects).

The 2/255 rule passes any change smaller than that: a uniform shift of 0.005 (1.3/255) of a
whole object's colour. The mean absolute difference over the compared pixels and channels
(``mean_diff``, in 1/255; ``--max-mean``) catches it: same code, same images, a mean of 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["TOLERANCE", "GoldenComparison", "golden_interior", "compare_golden",
           "check_image", "read_png"]

TOLERANCE = 2  # /255, per channel (SPEC)


@dataclass(frozen=True)
class GoldenComparison:
    mismatch_fraction: float  # of the compared pixels, those off by more than TOLERANCE
    compared: int             # non-edge pixels of the golden image
    max_diff: int             # largest channel difference over the compared pixels
    mean_diff: float          # mean absolute channel difference over them, in 1/255


def golden_interior(golden: np.ndarray, step: int = TOLERANCE) -> np.ndarray:
    """(H, W) bool: the pixels of (H, W, 3) uint8 ``golden`` whose every 3x3 neighbour is
    within ``step``/255 of them in each channel (the non-edge pixels)."""
    g = golden.astype(np.int16)
    h, w = g.shape[:2]
    pad = np.pad(g, ((1, 1), (1, 1), (0, 0)), mode="edge")
    ok = np.ones((h, w), dtype=bool)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            ok &= (np.abs(pad[dy:dy + h, dx:dx + w] - g) <= step).all(axis=2)
    return ok


def compare_golden(image: np.ndarray, golden: np.ndarray) -> GoldenComparison:
    """Compare two (H, W, 3) uint8 images of the same size on ``golden``'s non-edge pixels."""
    mask = golden_interior(golden)
    diff = np.abs(image.astype(np.int16) - golden.astype(np.int16)).max(axis=2)
    n = int(mask.sum())
    bad = int(((diff > TOLERANCE) & mask).sum())
    mean = float(np.abs(image[mask].astype(np.int16) - golden[mask]).mean()) if n else 0.0
    return GoldenComparison(bad / n if n else 0.0, n, int(diff[mask].max()) if n else 0,
                            mean)


class WrongSize(ValueError):
    """A PNG of another size than the render; the message says both."""


def read_png(path: Path, size: tuple[int, int] | None = None) -> np.ndarray:
    """A PNG as (H, W, 3) uint8 RGB (other modes converted). With ``size`` (w, h), a PNG of
    another size is :class:`WrongSize` before its pixels are decoded."""
    from PIL import Image
    with Image.open(path) as img:
        if size is not None and img.size != tuple(size):
            raise WrongSize(f"is {img.size[0]}x{img.size[1]}, the render is "
                             f"{size[0]}x{size[1]}")
        return np.asarray(img.convert("RGB"))


def check_image(image: np.ndarray, golden_path: Path, tolerance: float,
                max_mean: float | None = None) -> dict:
    """The manifest's check fields for ``image`` against the PNG at ``golden_path``:
    ``mismatch_fraction``, ``compared_pixels``, ``mean_diff``, ``ok`` (fraction <=
    ``tolerance`` and, with ``max_mean``, mean_diff <= it) and ``check_error`` (None, or why
    no comparison was possible: then ``ok`` is false)."""
    out = {"mismatch_fraction": None, "compared_pixels": 0, "mean_diff": None, "ok": False,
           "check_error": None}
    try:
        golden = read_png(golden_path, (image.shape[1], image.shape[0]))
    except FileNotFoundError:
        out["check_error"] = f"{golden_path}: no golden image"
        return out
    except WrongSize as e:
        out["check_error"] = f"{golden_path}: {e}"
        return out
    except Exception as e:  # OSError, PIL.UnidentifiedImageError, a truncated file...
        out["check_error"] = f"{golden_path}: cannot read ({type(e).__name__}: {e})"
        return out
    c = compare_golden(image, golden)
    out.update(mismatch_fraction=c.mismatch_fraction, compared_pixels=c.compared,
               mean_diff=round(c.mean_diff, 6),
               ok=c.mismatch_fraction <= tolerance and (max_mean is None
                                                        or c.mean_diff <= max_mean))
    return out
