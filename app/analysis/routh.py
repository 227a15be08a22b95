"""The Routh–Hurwitz test on a real polynomial (course I.2.2–I.2.3), any degree.

Coefficients are given highest power first, a_n s^n + … + a_1 s + a_0, and are named a_k
after the power of s they multiply, so that the 3rd-order condition reads a2·a1 > a3·a0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.analysis import poly

# An entry of the array counts as zero when it is below this fraction of the two products it
# is the difference of (the cancellation error is a few machine epsilons of those products).
_ZERO_RTOL = 1e-9
# Stand-in for a zero first-column entry in the epsilon method (relative to its row).
_EPS = 1e-9


@dataclass(frozen=True)
class RouthResult:
    """stable: every root in the open left half plane.
    marginal: no root in the right half plane but some on the jω axis (a zero row or a zero
        first-column entry appeared; a root at the origin counts), so not asymptotically stable.
    rhp_roots: number of roots with Re > 0 (sign changes of the first column).
    conditions: (text, value, ok) — every coefficient > 0, then the first-column entries of
        rows s^(n-2) … s^1; all ok ⇔ stable. For degree 2 only the coefficients remain.
    first_column: the first column of the array (epsilon stand-ins included).
    axis_omegas: ω ≥ 0 of the jω-axis roots found from auxiliary polynomials (zero rows).
    """

    stable: bool
    marginal: bool
    rhp_roots: int
    conditions: list[tuple[str, float, bool]]
    first_column: np.ndarray
    axis_omegas: list[float]


def routh_array(coeffs: np.ndarray) -> RouthResult:
    c = poly.trim(coeffs, "f")
    if c.size < 2:
        raise ValueError(f"Routh test needs a polynomial of degree >= 1, got {coeffs!r}")
    if c[0] < 0:
        c = -c
    n = c.size - 1
    width = n // 2 + 1
    rows = [np.zeros(width), np.zeros(width)]
    rows[0][: c[0::2].size] = c[0::2]
    rows[1][: c[1::2].size] = c[1::2]
    zero_seen = False
    axis_omegas: list[float] = []
    row_entry_zero: dict[int, bool] = {}

    for i in range(1, n + 1):
        if i >= 2:
            up, prev = rows[i - 2], rows[i - 1]
            new = np.zeros(width)
            for j in range(width - 1):
                p1, p2 = prev[0] * up[j + 1], up[0] * prev[j + 1]
                value = (p1 - p2) / prev[0]
                scale = (abs(p1) + abs(p2)) / abs(prev[0])
                new[j] = 0.0 if abs(value) <= _ZERO_RTOL * scale else value
            rows.append(new)
        row = rows[i]
        if not np.any(row):
            # Whole row zero: roots symmetric about the origin, those of the auxiliary
            # polynomial built on the row above; continue with its derivative.
            zero_seen = True
            row_entry_zero[i] = True
            above = rows[i - 1]
            degree = n - i + 1
            powers = degree - 2 * np.arange(width)
            aux = np.zeros(degree + 1)
            for j, p in enumerate(powers):
                if p >= 0:
                    aux[degree - p] = above[j]
            axis_omegas += _axis_omegas(np.roots(aux) if degree > 0 else np.array([]))
            rows[i] = np.where(powers > 0, above * powers, 0.0)
        elif row[0] == 0.0:
            zero_seen = True
            row_entry_zero[i] = True
            row[0] = _EPS * np.max(np.abs(row))

    first = np.array([r[0] for r in rows])
    signs = np.sign(first)
    rhp = int(np.count_nonzero(signs[1:] != signs[:-1]))
    conditions = [(f"a{k} > 0", float(c[n - k]), bool(c[n - k] > 0)) for k in range(n, -1, -1)]
    for i in range(2, n):
        text = "(a2·a1 − a3·a0)/a2 > 0" if n == 3 else f"Routh row s^{n - i}: first entry > 0"
        value = 0.0 if row_entry_zero.get(i) else float(first[i])
        conditions.append((text, value, value > 0))
    return RouthResult(
        stable=rhp == 0 and not zero_seen,
        marginal=rhp == 0 and zero_seen,
        rhp_roots=rhp,
        conditions=conditions,
        first_column=first,
        axis_omegas=sorted(set(axis_omegas)),
    )


def _axis_omegas(roots: np.ndarray) -> list[float]:
    return [float(abs(r.imag)) for r in roots if abs(r.real) <= 1e-6 * max(abs(r), 1e-300)]
