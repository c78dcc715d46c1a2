"""glTF accessor component types and their conversion to float (glTF 2.0 sec. 3.6, 3.11),
shared by the loader and the decoders of compressed data."""

from __future__ import annotations

from typing import Any

import numpy as np

COMPONENT_DTYPES: dict[int, np.dtype[Any]] = {
    5120: np.dtype("<i1"),
    5121: np.dtype("<u1"),
    5122: np.dtype("<i2"),
    5123: np.dtype("<u2"),
    5125: np.dtype("<u4"),
    5126: np.dtype("<f4"),
}
# glTF 3.11: a normalized integer c means c / (2^bits - 1), or max(c / (2^(bits-1) - 1), -1).
NORMALIZED_DIVISORS = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}


def dequantize(raw: np.ndarray, component_type: int, normalized: bool) -> np.ndarray:
    """Accessor values as float32, normalized integers mapped per glTF 3.11."""
    if not normalized:
        return raw.astype(np.float32)
    x = raw.astype(np.float64) / NORMALIZED_DIVISORS[component_type]
    return np.maximum(x, -1.0).astype(np.float32)
