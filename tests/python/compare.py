"""Comparisons that cannot pass by accident: max_err(a, b) is the largest
|a - b| over arrays of the same shape (a shape mismatch raises instead of
broadcasting), 0 where the values are equal (infinities included) and
+inf if any difference is NaN, so `max_err(a, b) <= tol` fails on NaN."""
import math

import numpy as np


def max_err(a, b) -> float:
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.shape != b.shape:
        raise AssertionError(f"comparing arrays of shapes {a.shape} and {b.shape}")
    if a.size == 0:
        return 0.0
    with np.errstate(invalid="ignore"):
        d = np.where(a == b, 0.0, np.abs(a - b))
    return math.inf if np.isnan(d).any() else float(d.max())
