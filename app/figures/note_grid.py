"""The reference chart on which app.figures.notes places notes: the size of a note's text, each
subplot's rectangle in pixels, the value → pixel mapping of its axes, and the grid of cells where
something is drawn (app.figures.notes says what counts as drawn, and why the estimate holds on
wider charts).
"""
from __future__ import annotations

import functools
import math
import re

import numpy as np

WIDTH = 460.0            # px: a chart in its right-hand panel on a 1280 px wide page is ~480
ASPECT = 0.66            # height / width (app/ui/views/base.py: PLOT_ASPECT)
CELL = 3.0               # px: the grid the drawn things are marked on
INSET = 3.0              # px between a note and the edge of its plot
LINE = 17.0              # px: a caption line of 13 px text
_TAG = re.compile(r"<[^>]+>")


# Advance widths of Liberation Sans / Arial (what "Helvetica, Arial" resolves to on Debian's
# Chromium), per 1000 em, for printable ASCII; other characters (Greek, ·, −, ≤) take 600.
_ASCII = [278, 278, 355, 556, 556, 889, 667, 191, 333, 333, 389, 584, 278, 333, 278, 278] + [556] * 10 + [
    278, 278, 584, 584, 584, 556, 1015, 667, 667, 722, 722, 667, 611, 778, 722, 278, 500, 667, 556, 833, 722,
    778, 667, 778, 722, 667, 611, 722, 667, 944, 667, 667, 611, 278, 278, 278, 469, 556, 333, 556, 556, 500,
    556, 556, 278, 556, 556, 222, 222, 500, 222, 833, 556, 556, 556, 556, 333, 500, 278, 556, 500, 722, 500,
    500, 500, 334, 260, 334, 584]
_SMALL = re.compile(r"<(sub|sup)>(.*?)</\1>")


@functools.lru_cache(maxsize=4096)
def _em(text: str) -> float:
    """The width of a line of text in em (sub- and superscripts at 0.7 of the size)."""
    def plain(s: str) -> float:
        s = _TAG.sub("", s)
        return sum(0.0 if 0x300 <= ord(c) < 0x370 or c == "\u200b" else
                   _ASCII[ord(c) - 32] / 1000 if 32 <= ord(c) < 127 else 0.6 for c in s)
    small = sum(plain(m.group(2)) for m in _SMALL.finditer(text))
    return plain(_SMALL.sub("", text)) + 0.7 * small


def text_box(note: dict) -> tuple[float, float]:
    """(width, height) px of a note's text box: the widest line at the font's advance widths
    (plus 4 %), 1.3 em a line, plus the box's padding."""
    size = float((note.get("font") or {}).get("size", 13))
    lines = re.split(r"<br\s*/?>", str(note.get("text", "")))
    return 1.04 * size * max((_em(s) for s in lines), default=0.0) + 6.0, 1.3 * size * len(lines) + 4.0


class Plot:
    """One subplot's rectangle on the reference chart, px from the top left, and its axes."""

    def __init__(self, layout: dict, m: dict, x: str, y: str, width: float, height: float):
        """m: the chart's margin (px: l, r, t, b)."""
        self.xa, self.ya = layout.get("xaxis" + x[1:]) or {}, layout.get("yaxis" + y[1:]) or {}
        self.name = (x, y)
        X0, X1, Y0, Y1 = m["l"], width - m["r"], m["t"], height - m["b"]
        dx, dy = self.xa.get("domain", [0, 1]), self.ya.get("domain", [0, 1])
        self.left, self.right = X0 + dx[0] * (X1 - X0), X0 + dx[1] * (X1 - X0)
        self.top, self.bottom = Y1 - dy[1] * (Y1 - Y0), Y1 - dy[0] * (Y1 - Y0)
        self.domain_x, self.domain_y = dx, dy

    def contains_paper_y(self, y: float) -> bool:
        return self.domain_y[0] - 1e-9 <= y <= self.domain_y[1] + 1e-9


def _values(v) -> np.ndarray:
    if v is None:
        return np.zeros(0)
    a = np.asarray(v, dtype=object if isinstance(v, list) and any(e is None for e in v) else None)
    if a.dtype == object:
        a = np.array([np.nan if e is None else e for e in a], dtype=float)
    return np.asarray(a, dtype=float) if a.dtype.kind in "fiub" else np.zeros(0)


def _mapping(axis: dict, values: list[np.ndarray], lo_px: float, hi_px: float):
    """value → px along one axis (its range, or the data's when it autoranges; log10 on log axes)."""
    log = axis.get("type") == "log"
    if axis.get("range") is not None:
        a, b = (float(v) for v in axis["range"])
    else:
        finite = [v[np.isfinite(v) & ((v > 0) if log else True)] for v in values]
        finite = np.concatenate(finite) if finite else np.zeros(0)
        if not finite.size:
            return None
        if log:
            finite = np.log10(finite)
        a, b = float(finite.min()), float(finite.max())
        pad = 0.05 * (b - a) if b > a else 1.0
        a, b = a - pad, b + pad
    if b == a:
        b = a + 1.0
    return log, a, b, lo_px, hi_px


def _to_px(m, v: np.ndarray) -> np.ndarray:
    log, a, b, lo, hi = m
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.log10(np.where(v > 0, v, np.nan)) if log else v
    return lo + (u - a) / (b - a) * (hi - lo)


class Grid:
    """The cells of the reference chart where something is drawn, with a summed-area table."""

    def __init__(self, width: float, height: float):
        self.nx, self.ny = int(math.ceil(width / CELL)) + 1, int(math.ceil(height / CELL)) + 1
        self.cells = np.zeros((self.ny, self.nx), dtype=bool)
        self._sum = None

    def mark_points(self, px: np.ndarray, py: np.ndarray, radius: float = 1.5) -> None:
        """Points with a radius [px]: their cells and the cells within the radius (a square)."""
        ok = np.isfinite(px) & np.isfinite(py)
        if not ok.any():
            return
        hit = np.zeros_like(self.cells)
        hit[np.clip((py[ok] / CELL).astype(int), 0, self.ny - 1),
            np.clip((px[ok] / CELL).astype(int), 0, self.nx - 1)] = True
        r = int(math.ceil(radius / CELL))
        for axis in (0, 1):                       # a square dilation, one axis after the other
            grown = hit.copy()
            n = hit.shape[axis]
            for k in range(1, min(r, n - 1) + 1):
                lo, hi = [slice(None)] * 2, [slice(None)] * 2
                lo[axis], hi[axis] = slice(0, n - k), slice(k, n)
                grown[tuple(lo)] |= hit[tuple(hi)]
                grown[tuple(hi)] |= hit[tuple(lo)]
            hit = grown
        self.cells |= hit
        self._sum = None

    def mark_path(self, px: np.ndarray, py: np.ndarray, radius: float = 1.5) -> None:
        """A polyline (NaN breaks it), sampled every CELL px along each segment."""
        self.mark_points(*path_points(px, py), radius)

    def mark_box(self, x0: float, y0: float, x1: float, y1: float) -> None:
        i0, i1 = max(0, int(y0 // CELL)), min(self.ny - 1, int(y1 // CELL))
        j0, j1 = max(0, int(x0 // CELL)), min(self.nx - 1, int(x1 // CELL))
        self.cells[i0:i1 + 1, j0:j1 + 1] = True
        self._sum = None

    def free(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        if self._sum is None:
            self._sum = np.pad(self.cells.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
        i0, i1 = max(0, int(y0 // CELL)), min(self.ny - 1, int(y1 // CELL))
        j0, j1 = max(0, int(x0 // CELL)), min(self.nx - 1, int(x1 // CELL))
        s = self._sum
        return s[i1 + 1, j1 + 1] - s[i0, j1 + 1] - s[i1 + 1, j0] + s[i0, j0] == 0


def path_points(px: np.ndarray, py: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A polyline's points sampled every CELL px along each segment (NaN breaks the line)."""
    if len(px) < 2:
        return px, py
    dx, dy = np.diff(px), np.diff(py)
    seg = np.hypot(dx, dy)
    ok = np.isfinite(seg)
    n = np.where(ok, np.minimum(np.ceil(np.where(ok, seg, 0.0) / CELL), 2000), 0).astype(int) + 1
    idx = np.repeat(np.arange(len(seg)), n)
    first = np.repeat(np.cumsum(n) - n, n)
    frac = (np.arange(len(idx)) - first) / np.repeat(n, n)
    keep = ok[idx]
    idx, frac = idx[keep], frac[keep]
    return np.concatenate([px[idx] + frac * dx[idx], px]), np.concatenate([py[idx] + frac * dy[idx], py])
