"""Where a chart's notes go: never on the data, never cut. A figure function writes its notes
(annotations in paper coordinates) where it would like them; `place(spec)` keeps each one there
if nothing drawn lies under it, else moves it to the free spot of its subplot nearest to that,
else writes it under the chart as a caption line (and grows the bottom margin to hold it).

The page's charts are as wide as their panel and `aspect` times as tall, while a note is a
fixed size in pixels. Everything is estimated on a chart of the reference width
(note_grid.WIDTH): a note anchored at a corner or an edge of its plot that covers nothing there
covers nothing on a wider chart, where it stays at its anchor and covers less of the plot. So a
moved note is anchored at its plot's corners or edges with pixel offsets.

What counts as drawn: the traces' lines and markers, the line shapes (limits, a band's edges)
and the notes tied to data (a line's label, which the figure puts at its line and which stays
there). Filled rectangles (shaded intervals) are backgrounds: a note may sit on them.
"""
from __future__ import annotations

import copy

import numpy as np

from app.figures.note_grid import (ASPECT, CELL, INSET, LINE, WIDTH, Grid, Plot, _mapping, _to_px, _values, path_points,
                                   text_box)

_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)


def _is_paper(ref: str | None) -> bool:
    return ref in (None, "paper") or str(ref).endswith(" domain")


def _plots(layout: dict, m: dict, data: list[dict], width: float, height: float) -> list[Plot]:
    pairs = {(t.get("xaxis", "x"), t.get("yaxis", "y")) for t in data}
    for key in layout:
        if key.startswith("yaxis"):
            y = "y" + key[5:]
            anchor = (layout[key] or {}).get("anchor")
            pairs.add((anchor if anchor and anchor != "free" else "x" + key[5:], y))
    plots = [Plot(layout, m, x, y, width, height) for x, y in sorted(pairs)]
    for p in plots:
        xs = [_values(t.get("x")) for t in data if t.get("xaxis", "x") == p.name[0]]
        ys = [_values(t.get("y")) for t in data if t.get("yaxis", "y") == p.name[1]]
        p.mx = _mapping(p.xa, xs, p.left, p.right)
        p.my = _mapping(p.ya, ys, p.bottom, p.top)
        if p.mx and p.my and p.ya.get("scaleanchor") == p.name[0]:
            _equal_scales(p, float(p.ya.get("scaleratio", 1.0)))
    return plots


def _equal_scales(p: Plot, ratio: float) -> None:
    """Plotly's scaleanchor (constrain="range"): the axis with more px per unit widens its range
    about its middle until 1 unit of y is `ratio` times 1 unit of x on screen."""
    (lx, ax, bx, x0, x1), (ly, ay, by, y0, y1) = p.mx, p.my
    px_x, px_y = abs(x1 - x0) / (bx - ax), abs(y1 - y0) / (by - ay)
    if px_y > ratio * px_x:
        half, mid = abs(y1 - y0) / (ratio * px_x) / 2, (ay + by) / 2
        p.my = (ly, mid - half, mid + half, y0, y1)
    else:
        half, mid = abs(x1 - x0) / (px_y / ratio) / 2, (ax + bx) / 2
        p.mx = (lx, mid - half, mid + half, x0, x1)


def _ref_px(ref: str | None, v: float, plots: list[Plot], axis: str, paper: tuple[float, float]) -> float | None:
    """A coordinate of a shape or an annotation in px on the reference chart."""
    ref = ref or "paper"
    if ref == "paper":
        lo, hi = paper
        return lo + v * (hi - lo)
    name = ref.split(" ")[0]
    for p in plots:
        if p.name[0 if axis == "x" else 1] == name:
            if ref.endswith(" domain"):
                lo, hi = (p.left, p.right) if axis == "x" else (p.bottom, p.top)
                return lo + v * (hi - lo)
            m = p.mx if axis == "x" else p.my
            return float(_to_px(m, np.array([float(v)]))[0]) if m else None
    return None


def _mark_drawn(grid: Grid, layout: dict, data: list[dict], plots: list[Plot], paper) -> None:
    found: dict[int, list] = {}          # cells of radius → the points drawn with it

    def add(px, py, radius):
        found.setdefault(int(np.ceil(radius / CELL)), []).append((px, py))

    for t in data:
        if t.get("visible") in (False, "legendonly") or t.get("type", "scatter") not in ("scatter", "scattergl"):
            continue
        p = next((p for p in plots if p.name == (t.get("xaxis", "x"), t.get("yaxis", "y"))), None)
        if p is None or not (p.mx and p.my):
            continue
        px, py = _to_px(p.mx, _values(t.get("x"))), _to_px(p.my, _values(t.get("y")))
        n = min(len(px), len(py))
        px, py = px[:n], py[:n]
        inside = (px >= p.left - 2) & (px <= p.right + 2) & (py >= p.top - 2) & (py <= p.bottom + 2)
        px, py = np.where(inside, px, np.nan), np.where(inside, py, np.nan)
        mode = t.get("mode", "lines+markers" if n < 20 else "lines")
        if "lines" in mode:
            add(*path_points(px, py), (t.get("line") or {}).get("width", 2) / 2 + 1)
        if "markers" in mode:
            size = (t.get("marker") or {}).get("size", 6)
            add(px, py, (max(size) if isinstance(size, (list, np.ndarray)) else size) / 2 + 1)
    for s in layout.get("shapes") or []:
        if s.get("type") != "line":
            continue
        ends = [(_ref_px(s.get("xref"), s[f"x{k}"], plots, "x", paper[0]),
                 _ref_px(s.get("yref"), s[f"y{k}"], plots, "y", paper[1])) for k in (0, 1)]
        if all(c is not None for e in ends for c in e):
            add(*path_points(np.array([ends[0][0], ends[1][0]]), np.array([ends[0][1], ends[1][1]])),
                (s.get("line") or {}).get("width", 1) / 2 + 1)
    for r, parts in found.items():
        grid.mark_points(np.concatenate([x for x, _ in parts]), np.concatenate([y for _, y in parts]), r * CELL)


def _rect(note: dict, x: float, y: float) -> tuple[float, float, float, float]:
    """The box of a note whose anchor point is at (x, y) px."""
    w, h = text_box(note)
    xa, ya = note.get("xanchor", "center"), note.get("yanchor", "middle")
    x0 = x - (w if xa == "right" else w / 2 if xa in ("center", "auto") else 0.0) + note.get("xshift", 0)
    y0 = y - (h if ya == "bottom" else h / 2 if ya in ("middle", "auto") else 0.0) - note.get("yshift", 0)
    return x0, y0, x0 + w, y0 + h


def _plot_of(note: dict, plots: list[Plot]) -> Plot:
    yref = note.get("yref") or "paper"
    if yref.endswith(" domain"):
        return next((p for p in plots if p.name[1] == yref.split(" ")[0]), plots[0])
    y = float(note.get("y", 0.5))
    return next((p for p in plots if p.contains_paper_y(y)), max(plots, key=lambda p: p.domain_y[1]))


def _spots(plot: Plot, w: float, h: float, prefer: tuple[float, float]):
    """Anchors along the plot's edges and inside it, nearest the preferred point first:
    (fx, fy, rect) with fx, fy the anchor's fractions of the plot (0 left/bottom)."""
    out = []
    for fx in _FRACTIONS:
        for fy in _FRACTIONS:
            x = plot.left + INSET + fx * (plot.right - plot.left - 2 * INSET - w)
            y = plot.bottom - INSET - h - fy * (plot.bottom - plot.top - 2 * INSET - h)
            cx, cy = x + (w if fx == 1 else w / 2 if fx else 0), y + (0 if fy == 1 else h / 2 if fy else h)
            out.append(((cx - prefer[0]) ** 2 + (cy - prefer[1]) ** 2, fx, fy, (x, y, x + w, y + h)))
    return [(fx, fy, r) for _, fx, fy, r in sorted(out, key=lambda o: o[0])]


def _anchor(note: dict, plot: Plot, fx: float, fy: float) -> dict:
    """The note moved to the spot (fx, fy) of its plot, in paper coordinates with px offsets."""
    dx, dy = plot.domain_x, plot.domain_y
    xa = "left" if fx == 0 else "right" if fx == 1 else "center"
    ya = "bottom" if fy == 0 else "top" if fy == 1 else "middle"
    return {**note, "xref": "paper", "yref": "paper", "x": dx[0] + fx * (dx[1] - dx[0]),
            "y": dy[0] + fy * (dy[1] - dy[0]), "xanchor": xa, "yanchor": ya,
            "xshift": INSET if fx == 0 else -INSET if fx == 1 else 0,
            "yshift": INSET if fy == 0 else -INSET if fy == 1 else 0}


def _wrapped(text: str, size: float, width: float) -> list[str]:
    """The text in lines that fit `width` px, broken at spaces."""
    lines = []
    for part in text.split("<br>"):
        line = ""
        for word in part.split(" "):
            longer = f"{line} {word}" if line else word
            if line and text_box({"text": longer, "font": {"size": size}})[0] > width:
                lines.append(line)
                line = word
            else:
                line = longer
        lines.append(line)
    return lines


def place(spec: dict, width: float = WIDTH, aspect: float = ASPECT) -> dict:
    """`spec` with its paper notes where they cover nothing drawn and are not cut (see the
    module's text); the notes tied to data and every other part of the spec unchanged."""
    layout = spec.get("layout") or {}
    notes = layout.get("annotations") or []
    movable = [_is_paper(n.get("xref")) and _is_paper(n.get("yref")) for n in notes]
    if not any(movable):
        return spec
    m = {"l": 60, "r": 16, "t": 48, "b": 48, **(layout.get("margin") or {})}
    below = m["b"]
    placed, caption = _arrange(spec, notes, movable, width, width * aspect, m, set())
    if placed is None:
        return spec
    if caption:     # the plot is shorter by the caption: place the others again on it
        lines = sum(len(_wrapped(str(notes[i].get("text", "")), _size(notes[i]), width)) for i in caption)
        m = {**m, "b": below + LINE * lines + 4}
        placed, caption = _arrange(spec, notes, movable, width, width * aspect, m, caption)
    out = copy.copy(spec)
    plot_width = width - m["l"] - m["r"]
    tail = _caption([notes[i] for i in sorted(caption)], below, plot_width)
    lines = sum(len(c["text"].split("<br>")) for c in tail)
    out["layout"] = {**layout, "annotations": placed + tail,
                     "margin": {**m, "b": below + LINE * lines + 4} if tail else m}
    return out


def _size(note: dict) -> float:
    return float((note.get("font") or {}).get("size", 13))


def _arrange(spec, notes, movable, width, height, m, caption: set):
    """(the notes in place, the indices of those that go to the caption), on the reference chart
    of this size and margin; `caption`: the notes already sent there. (None, _) without axes."""
    layout, data = spec.get("layout") or {}, spec.get("data") or []
    plots = _plots(layout, m, data, width, height)
    if not plots:
        return None, set()
    paper = ((m["l"], width - m["r"]), (height - m["b"], m["t"]))
    grid = Grid(width, height)
    _mark_drawn(grid, layout, data, plots, paper)
    for n, mv in zip(notes, movable):
        if not mv:
            x = _ref_px(n.get("xref"), n.get("x", 0.5), plots, "x", paper[0])
            y = _ref_px(n.get("yref"), n.get("y", 0.5), plots, "y", paper[1])
            if x is not None and y is not None:
                grid.mark_box(*_rect(n, x, y))
    placed, caption = [], set(caption)
    for i, (n, mv) in enumerate(zip(notes, movable)):
        if not mv:
            placed.append(n)
            continue
        if i in caption:
            continue
        plot = _plot_of(n, plots)
        r = _rect(n, _ref_px(n.get("xref"), n.get("x", 0.5), plots, "x", paper[0]),
                  _ref_px(n.get("yref"), n.get("y", 0.5), plots, "y", paper[1]))
        inside = plot.left <= r[0] and r[2] <= plot.right and plot.top <= r[1] and r[3] <= plot.bottom
        if inside and grid.free(*r):
            grid.mark_box(*r)
            placed.append(n)
            continue
        w, h = text_box(n)
        fits = w + 2 * INSET <= plot.right - plot.left and h + 2 * INSET <= plot.bottom - plot.top
        spot = next(((fx, fy, s) for fx, fy, s in _spots(plot, w, h, ((r[0] + r[2]) / 2, (r[1] + r[3]) / 2))
                     if grid.free(*s)), None) if fits else None
        if spot is None:
            caption.add(i)
            continue
        grid.mark_box(*spot[2])
        placed.append(_anchor(n, plot, spot[0], spot[1]))
    return placed, caption


def _caption(notes: list[dict], below: float, width: float) -> list[dict]:
    """The notes as lines under the chart, from `below` px under the plot's bottom edge."""
    out, offset = [], below
    for n in notes:
        lines = _wrapped(str(n.get("text", "")), _size(n), width)
        out.append({**n, "text": "<br>".join(lines), "xref": "paper", "yref": "paper", "x": 0.0, "y": 0.0,
                    "xanchor": "left", "yanchor": "top", "align": "left", "xshift": 0, "yshift": -offset})
        offset += LINE * len(lines)
    return out
