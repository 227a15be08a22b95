"""Polynomial arithmetic on coefficient arrays (highest power first), as numpy's polyadd /
polymul / trim_zeros compute it, without their poly1d wrapping: the page's linear analysis
does a few hundred of these per slider move, and numpy's versions cost ~10 µs each."""
from __future__ import annotations

import numpy as np


def trim(p, ends: str = "f") -> np.ndarray:
    """Leading ("f"), trailing ("b") or both ("fb") zero coefficients removed (possibly empty)."""
    p = np.atleast_1d(np.asarray(p, dtype=float))
    nz = np.flatnonzero(p)
    if nz.size == 0:
        return p[:0]
    return p[(nz[0] if "f" in ends else 0):(nz[-1] + 1 if "b" in ends else p.size)]


def add(a, b) -> np.ndarray:
    a, b = np.atleast_1d(np.asarray(a, dtype=float)), np.atleast_1d(np.asarray(b, dtype=float))
    if a.size < b.size:
        a, b = b, a
    out = a.copy()
    out[a.size - b.size:] += b
    return out


def sub(a, b) -> np.ndarray:
    return add(a, -np.atleast_1d(np.asarray(b, dtype=float)))


def mul(a, b) -> np.ndarray:
    """The product; an empty factor counts as the zero polynomial (as numpy's polymul has it)."""
    a, b = np.atleast_1d(np.asarray(a, dtype=float)), np.atleast_1d(np.asarray(b, dtype=float))
    if a.size == 0 or b.size == 0:
        return np.zeros(1)
    return np.convolve(a, b)
