"""The sRGB transfer function (IEC 61966-2-1) and its inverse, float64: the reference
renderer's PNG, the frame target's clear colour and the texels' decode use these."""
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


def decode_srgb(s: np.ndarray) -> np.ndarray:
    """The inverse of :func:`srgb`, float64: s/12.92 for s ≤ 0.04045, else
    ((s + 0.055)/1.055)^2.4."""
    s = np.asarray(s, dtype=np.float64)
    return np.where(s <= 0.04045, s / 12.92, ((s + 0.055) / 1.055) ** 2.4)
