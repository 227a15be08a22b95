"""Chart notes placed off the data (app/figures/notes.py), on the reference chart it estimates:
a note stays where it is free, moves to a free spot of its plot when it covers data, goes under
the chart (wrapped to the plot's width, the bottom margin grown by its lines) when no spot is
free; labels tied to data and diagrams are left alone. Coverage is checked here by an
independent computation: the data's segments sampled every 0.5 px on the reference chart,
against the moved note's box. The browser's own measure is tests/e2e/test_chart_notes_e2e.py."""
from __future__ import annotations

import numpy as np
import pytest

from app.figures.common import _note, _spec
from app.figures.note_grid import ASPECT, LINE, WIDTH, text_box

M = {"l": 60, "r": 20, "t": 40, "b": 40}          # the margin of the charts built here
H = WIDTH * ASPECT
PLOT = (M["l"], M["t"], WIDTH - M["r"], H - M["b"])   # x0, y0 (top), x1, y1 (bottom), px


def chart(traces, notes, **layout):
    return _spec(traces, {"xaxis": {"range": [0, 1]}, "yaxis": {"range": [0, 1]}, "margin": M,
                          "annotations": notes, **layout})


def px(x, y):
    """Data (0…1 on both axes) → px of the reference chart."""
    x0, y0, x1, y1 = PLOT
    return x0 + np.asarray(x) * (x1 - x0), y1 - np.asarray(y) * (y1 - y0)


def box_of(n):
    """The box of a note placed by paper coordinates, as plotly draws it (anchors and shifts)."""
    w, h = text_box(n)
    x0, y0, x1, y1 = PLOT
    ax, ay = x0 + n["x"] * (x1 - x0) + n.get("xshift", 0), y1 - n["y"] * (y1 - y0) - n.get("yshift", 0)
    left = ax - {"left": 0, "right": w, "center": w / 2}[n["xanchor"]]
    top = ay - {"top": 0, "bottom": h, "middle": h / 2}[n["yanchor"]]
    return left, top, left + w, top + h


def covered(box, xs, ys) -> int:
    """Points of the polyline (data units), sampled every 0.5 px, inside the box."""
    X, Y = px(xs, ys)
    n = int(np.hypot(np.diff(X), np.diff(Y)).sum() / 0.5) + 2
    s = np.linspace(0, len(X) - 1, n)
    xi, yi = np.interp(s, np.arange(len(X)), X), np.interp(s, np.arange(len(Y)), Y)
    return int(np.sum((xi > box[0]) & (xi < box[2]) & (yi > box[1]) & (yi < box[3])))


DIAGONAL = {"type": "scatter", "x": np.array([0.0, 1.0]), "y": np.array([0.0, 1.0]), "mode": "lines"}


def test_a_free_note_stays_where_the_figure_put_it():
    n = _note("a free corner", y=0.98, x=0.02, xanchor="left")           # top left: the diagonal is far
    out = chart([DIAGONAL], [n])["layout"]
    assert out["annotations"] == [n]
    assert out["margin"]["b"] == M["b"]


def test_a_note_on_the_data_moves_to_a_free_spot_of_its_plot():
    n = _note("this note was on the diagonal's top end", y=0.98)         # top right: on the line
    assert covered(box_of({**n, "xshift": 0, "yshift": 0}), [0, 1], [0, 1]) > 0
    moved = chart([DIAGONAL], [n])["layout"]["annotations"][0]
    assert (moved["x"], moved["y"]) != (n["x"], n["y"])
    b = box_of(moved)
    assert covered(b, [0, 1], [0, 1]) == 0
    assert PLOT[0] <= b[0] and b[2] <= PLOT[2] and PLOT[1] <= b[1] and b[3] <= PLOT[3]   # inside its plot
    assert moved["text"] == n["text"] and moved["font"] == n["font"]


def test_two_notes_do_not_cover_each_other():
    a, b = _note("first note on the line", y=0.98), _note("second note on the line", y=0.9)
    na, nb = chart([DIAGONAL], [a, b])["layout"]["annotations"]
    ba, bb = box_of(na), box_of(nb)
    assert ba[2] <= bb[0] or bb[2] <= ba[0] or ba[3] <= bb[1] or bb[3] <= ba[1]


def test_with_no_free_spot_the_note_goes_under_the_chart_wrapped_to_the_plot():
    ys = np.linspace(0, 1, 40)                            # a horizontal line every ~6 px: no room
    traces = [{"type": "scatter", "x": np.array([0.0, 1.0]), "y": np.array([y, y]), "mode": "lines"} for y in ys]
    text = "a long note that cannot find room on the plot and is longer than the plot is wide, " * 2
    out = chart(traces, [_note(text.strip())])["layout"]
    cap = out["annotations"][0]
    lines = cap["text"].split("<br>")
    assert len(lines) >= 2 and " ".join(lines) == text.strip()
    assert max(text_box({**cap, "text": s})[0] for s in lines) <= PLOT[2] - PLOT[0]
    assert (cap["x"], cap["y"], cap["xanchor"], cap["yanchor"]) == (0.0, 0.0, "left", "top")
    assert cap["yshift"] == -M["b"]                        # under the x axis' ticks and title
    assert out["margin"]["b"] == pytest.approx(M["b"] + LINE * len(lines) + 4)


def test_labels_tied_to_data_stay_and_are_avoided():
    label = {"text": "a line's label", "xref": "x", "yref": "y", "x": 1, "y": 0.5, "xanchor": "right",
             "yanchor": "bottom", "showarrow": False}
    n = _note("a note at the label's place", y=0.5)
    n["yanchor"] = "bottom"
    out = chart([], [label, n])["layout"]["annotations"]
    assert out[0] == label
    lb, nb = box_of({**label, "x": 1.0, "y": 0.5}), box_of(out[1])
    assert lb[2] <= nb[0] or nb[2] <= lb[0] or lb[3] <= nb[1] or nb[3] <= lb[1]


def test_diagrams_keep_their_labels():
    n = _note("a block's label", y=0.5, x=0.5, xanchor="center")
    spec = _spec([DIAGONAL], {"annotations": [n], "margin": M}, place_notes=False)
    assert spec["layout"]["annotations"] == [n]


def test_log_axes_and_subplots():
    """A note of the lower subplot (y2, a log axis) stays in that subplot."""
    x = np.logspace(0, 3, 200)
    traces = [{"type": "scatter", "x": x, "y": 1 / x, "xaxis": "x", "yaxis": "y2", "mode": "lines"},
              {"type": "scatter", "x": x, "y": np.log10(x), "mode": "lines"}]
    layout = {"xaxis": {"type": "log", "range": [0, 3]}, "yaxis": {"domain": [0.55, 1]},
              "yaxis2": {"type": "log", "range": [-3, 0], "domain": [0, 0.45], "anchor": "x"},
              "margin": M, "annotations": [_note("on the lower curve's start", y=0.44, x=0.01, xanchor="left")]}
    n = _spec(traces, layout)["layout"]["annotations"][0]
    assert 0 <= n["y"] <= 0.45
    b = box_of(n)
    # the lower curve in px: y2 = log10(1/x) over −3…0 on the lower 45 %
    X = M["l"] + np.log10(x) / 3 * (PLOT[2] - PLOT[0])
    Y = PLOT[3] - (np.log10(1 / x) + 3) / 3 * 0.45 * (PLOT[3] - PLOT[1])
    assert not np.any((X > b[0]) & (X < b[2]) & (Y > b[1]) & (Y < b[3]))


@pytest.mark.parametrize("text, size, measured", [
    # widths of these notes' text measured in Debian's Chromium on the lesson pages (px)
    ("reduction does NOT hold · largest gap 21 % of the final speed", 13, 355.3),
    ("r τ_l (the load, through the gear)", 12, 170.2),
    ("dead band of K_p: ε ≤ 0.139 rad", 11, 156.5),
    ("break-away = slide (T_s = T_c) 2.77 V", 11, 186.9),
    ("1/(B_m + J s)", 13, 77.7),
])
def test_the_text_width_estimate_is_a_little_above_the_browsers(text, size, measured):
    w = text_box({"text": text, "font": {"size": size}})[0] - 6.0
    assert measured <= w <= 1.12 * measured
