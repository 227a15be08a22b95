"""The converted MathML as Chromium lays it out, in a bare page (no lab server): a matrix's
brackets as tall as the matrix and no taller than it, lim's limit under it in display math and
at its side inline. Needs one of app.mathml.MATH_FONTS installed (without a font with a MATH
table Chromium stretches no bracket at all)."""
from __future__ import annotations

import re
import shutil
import subprocess

import pytest

from app.mathml import MATH_FONTS, markdown_with_mathml

STATE_SPACE = (r"$$\dot x = \begin{pmatrix} 0 & 1 \\ 0 & -\frac{B}{J} \end{pmatrix} x"
               r" + \begin{pmatrix} 0 \\ \frac{K_m}{R J} \end{pmatrix} u, \qquad"
               r" y = \begin{pmatrix} 1 & 0 \end{pmatrix} x$$"
               r"$$\begin{bmatrix} a & b \\ c & d \end{bmatrix}$$")
LIMITS = r"$$\varepsilon = \lim_{t\to\infty} e(t)$$ and inline $\lim_{t\to\infty} e(t)$."


def installed_math_font() -> bool:
    if shutil.which("fc-list") is None:
        return False
    families = subprocess.run(["fc-list", ":", "family"], capture_output=True, text=True).stdout
    return any(name in families for name in re.findall(r"'([^']+)'", MATH_FONTS))


@pytest.fixture
def bare_page(chromium):
    if not installed_math_font():
        pytest.skip(f"none of {MATH_FONTS} is installed")
    ctx = chromium.new_context(viewport={"width": 800, "height": 600})
    page = ctx.new_page()

    def show(markdown: str):
        page.set_content(f"<!doctype html><meta charset=utf-8><body style='font: 14px sans-serif'>"
                         f"{markdown_with_mathml(markdown)}</body>")
        return page

    yield show
    ctx.close()


def test_matrix_brackets_span_their_matrix(bare_page):
    boxes = bare_page(STATE_SPACE).evaluate("""() => [...document.querySelectorAll('mtable')].map(t => {
        const h = (el) => el.getBoundingClientRect().height;
        return {table: h(t), fences: [t.previousElementSibling, t.nextElementSibling].map(h)}; })""")
    assert len(boxes) == 4
    for b in boxes:
        assert all(b["table"] - 0.5 <= f <= 1.5 * b["table"] for f in b["fences"]), boxes


def test_lim_has_its_limit_under_it_in_display_math_only(bare_page):
    found = bare_page(LIMITS).evaluate("""() => [...document.querySelectorAll('munder')].map(u => {
        const [op, lim] = [...u.children].map(c => c.getBoundingClientRect());
        return {below: lim.top >= op.bottom - 1, aside: lim.left >= op.right - 1}; })""")
    assert found == [{"below": True, "aside": False}, {"below": False, "aside": True}]
