"""What the browser drew of each chart's notes, measured in the page (independent of how
app.figures.notes estimated it): each note's text box, whether it is cut by the chart's edge,
and how many drawn points of the data lie under it (the lines sampled every 2 px along their SVG
paths, the markers, the line shapes, inside the plots they are clipped to; the time cursor and shaded
rectangles are not data).
"""
from __future__ import annotations

_NOTES_JS = r"""
() => Array.from(document.querySelectorAll(".js-plotly-plot")).filter((gd) => gd.getClientRects().length
    && gd._fullLayout && gd.layout && gd.layout.width > 0).map((gd) => {
  const L = gd._fullLayout, specNotes = (gd.layout.annotations || []), specShapes = (gd.layout.shapes || []);
  const svg = gd.querySelector(".main-svg").getBoundingClientRect();
  const pts = [];
  const sample = (path, r) => {
    const n = path.getTotalLength ? path.getTotalLength() : 0, M = path.getScreenCTM();
    if (!M || !n) return;
    for (let s = 0; s <= n; s += 2) {
      const p = path.getPointAtLength(s);
      pts.push([M.a * p.x + M.c * p.y + M.e, M.b * p.x + M.d * p.y + M.f, r]);
    }
  };
  gd.querySelectorAll(".scatterlayer .trace path.js-line").forEach((p) => sample(p, 1));
  gd.querySelectorAll(".scatterlayer .trace .points path").forEach((p) => {
    const b = p.getBoundingClientRect();
    if (b.width || b.height) pts.push([b.x + b.width / 2, b.y + b.height / 2, Math.max(b.width, b.height) / 2]);
  });
  gd.querySelectorAll(".shapelayer path[data-index]").forEach((p) => {
    const s = specShapes[+p.getAttribute("data-index")] || {};
    if (s.type === "line" && s.name !== "armlab-time-cursor") sample(p, 1);
  });
  const plotsAt = Array.from(gd.querySelectorAll(".nsewdrag")).map((e) => e.getBoundingClientRect())
    .map((b) => ({x0: b.x, y0: b.y, x1: b.x + b.width, y1: b.y + b.height}));
  // a trace is clipped to its plot: the parts of its path outside every plot are not drawn
  const drawn = pts.filter(([x, y]) => plotsAt.some((b) => x >= b.x0 - 1 && x <= b.x1 + 1 && y >= b.y0 - 1 && y <= b.y1 + 1));
  const ticks = Array.from(gd.querySelectorAll(".xtick text, .g-xtitle text, .g-x2title text, .xtitle"))
    .map((e) => e.getBoundingClientRect()).filter((b) => b.width > 0)
    .map((b) => ({x0: b.x, y0: b.y, x1: b.x + b.width, y1: b.y + b.height}));
  const notes = Array.from(gd.querySelectorAll(".annotation[data-index]")).map((el) => {
    const i = +el.getAttribute("data-index"), spec = specNotes[i] || {};
    const t = el.querySelector("text"), bg = el.querySelector("rect.bg");
    if (!t) return null;
    const tb = t.getBoundingClientRect(), bb = (bg || t).getBoundingClientRect();
    const box = {x0: tb.x, y0: tb.y, x1: tb.x + tb.width, y1: tb.y + tb.height};
    const hits = drawn.filter(([x, y, r]) => x + r > box.x0 + 1 && x - r < box.x1 - 1 && y + r > box.y0 + 1
      && y - r < box.y1 - 1).length;
    const overlaps = (a) => a.x0 < box.x1 - 1 && a.x1 > box.x0 + 1 && a.y0 < box.y1 - 1 && a.y1 > box.y0 + 1;
    return {
      text: t.textContent, xref: spec.xref || "paper", yref: spec.yref || "paper",
      size: (spec.font && spec.font.size) || 13, lines: t.querySelectorAll("tspan.line").length || 1,
      width: tb.width, height: tb.height, box,
      cut: bb.x < svg.x - 0.5 || bb.y < svg.y - 0.5 || bb.x + bb.width > svg.x + svg.width + 0.5
        || bb.y + bb.height > svg.y + svg.height + 0.5,
      hits, onPlot: plotsAt.some(overlaps), onAxis: ticks.some(overlaps),
    };
  }).filter((n) => n);
  return {title: (L.title && L.title.text) || "", width: svg.width, height: svg.height, points: drawn.length, notes};
})
"""


def chart_notes(page) -> list[dict]:
    """Every chart shown on the page: {title, width, height, points (data points sampled),
    notes: [{text, xref, yref, size, lines, width, height, box, cut, hits, onPlot, onAxis}]}
    (px of the page; hits: drawn points of the data under the note's text)."""
    return page.evaluate(_NOTES_JS)


def paper_note(note: dict) -> bool:
    """A note the figure placed by paper coordinates (app.figures.notes moves these); the others
    are labels tied to a line of the data, written at it."""
    return all(r == "paper" or r.endswith(" domain") for r in (note["xref"], note["yref"]))
