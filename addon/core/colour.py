# SPDX-License-Identifier: GPL-3.0-or-later
"""The sRGB transfer function (IEC 61966-2-1), exact and vectorised, for encoding colour maps."""

import numpy as np

__all__ = ["srgb_to_linear", "linear_to_srgb"]


def srgb_to_linear(values) -> np.ndarray:
    """Decode sRGB-encoded values in [0, 1] to linear light: ``(...) -> (...) float32``."""
    values = np.asarray(values, dtype=np.float64)
    low = values / 12.92
    high = ((np.maximum(values, 0.04045) + 0.055) / 1.055) ** 2.4
    return np.where(values <= 0.04045, low, high).astype(np.float32)


def linear_to_srgb(values) -> np.ndarray:
    """Encode linear values to sRGB, clipped to [0, 1]: ``(...) -> (...) float32``."""
    values = np.clip(np.asarray(values, dtype=np.float64), 0.0, 1.0)
    low = values * 12.92
    high = 1.055 * np.maximum(values, 0.0031308) ** (1 / 2.4) - 0.055
    return np.where(values <= 0.0031308, low, high).astype(np.float32)
