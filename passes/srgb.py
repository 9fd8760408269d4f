"""The sRGB transfer function (IEC 61966-2-1) of the physical light model's output, float64:
the reference renderer's PNG and the frame target's clear colour both encode with it."""
from __future__ import annotations

import numpy as np


def srgb(c: np.ndarray) -> np.ndarray:
    """The sRGB transfer function of linear values in [0, 1] (clamped first), float64:
    12.92·c for c ≤ 0.0031308, else 1.055·c^(1/2.4) − 0.055."""
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def encode_srgb(rgb: np.ndarray) -> np.ndarray:
    """floor(255·s(c) + ½) of linear colors as uint8 (the physical light model's PNG)."""
    return np.floor(255.0 * srgb(rgb) + 0.5).astype(np.uint8)
