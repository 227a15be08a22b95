"""app/mathml.py's adjustments of latex2mathml's output (issue 11 §6): primes next to their base,
limits under lim, matrices with their brackets in an mrow of their own, room above a radical over
a fraction or in a denominator, a math font asked for by name; every lesson's math keeps them."""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import pytest

import app.mathml as M
from app.lessons import load_lessons

NS = "{http://www.w3.org/1998/Math/MathML}"
PRIME = "\u2032"


def parse(html: str) -> ET.Element:
    """A <math> element, its tags without their namespace."""
    math = ET.fromstring(html)
    for el in math.iter():
        el.tag = el.tag.removeprefix(NS)
    return math


def tree(latex: str, display: bool = False) -> ET.Element:
    return parse(M._mathml(latex, display))


def shape(el: ET.Element) -> str:
    """A compact picture of a subtree: tag(children) or tag:text."""
    inner = ",".join(shape(c) for c in el)
    return f"{el.tag}({inner})" if len(el) else f"{el.tag}:{el.text or ''}"


def problems(math: ET.Element) -> list[str]:
    """What the adjustments should have removed, in one converted formula."""
    out = []
    for el in math.iter():
        if el.tag in ("msup", "msubsup") and any(PRIME in (s.text or "") for s in el[-1].iter()):
            out.append("a prime in a superscript")
        if el.tag == "msub" and el[0].tag == "mo" and el[0].text in M._LIMITS:
            out.append(f"{el[0].text}'s limit as a subscript")
        for i, child in enumerate(el):
            fenced = child.tag == "mtable" and 0 < i < len(el) - 1 and el[i - 1].text in M._FENCES
            if fenced and (len(el) != 3 or el[i - 1].get("stretchy") != "true"):
                out.append("a matrix's brackets not in an mrow of their own")
        if el.tag == "msqrt" and el.find(".//mfrac") is not None and "padding-top" not in el[0].get("style", ""):
            out.append("no room between a radical and the fraction under it")
    return out


def test_math_font_by_name():
    math = tree("x")
    assert math.get("display") == "inline" and "'DejaVu Math TeX Gyre'" in math.get("style")
    assert math.get("style").startswith("font-family:") and math.get("style").endswith(", math")


@pytest.mark.parametrize("latex, expected", [
    ("k'", "math(mrow(mrow(mi:k,mo:′)))"),
    ("T_i'", "math(mrow(msub(mrow(mi:T,mo:′),mi:i)))"),
    ("x'^2", "math(mrow(msup(mrow(mi:x,mo:′),mrow(mn:2))))"),
    ("y''", "math(mrow(mrow(mi:y,mo:″)))"),
    (r"x^{\prime}", "math(mrow(mrow(mi:x,mo:′)))"),
    ("x^2", "math(mrow(msup(mi:x,mn:2)))"),
])
def test_prime_joins_its_base(latex, expected):
    assert shape(tree(latex)) == expected


@pytest.mark.parametrize("display", [True, False])
def test_lim_takes_its_limit_underneath(display):
    math = tree(r"\lim_{t\to\infty} x(t)", display)
    under = math.find(".//munder")
    assert under is not None and math.find(".//msub") is None
    assert under[0].tag == "mo" and under[0].text == "lim" and under[0].get("movablelimits") == "true"
    assert shape(under[1]) == "mrow(mi:t,mo:→,mi:∞)"           # ∞ an identifier, not an operator


@pytest.mark.parametrize("env, fences", [("pmatrix", "()"), ("bmatrix", "[]"), ("vmatrix", "||")])
def test_matrix_gets_its_own_row_with_stretchy_fences(env, fences):
    math = tree(rf"\dot x = \begin{{{env}}} 0 & 1 \\ 0 & -\frac{{B}}{{J}} \end{{{env}}} x", display=True)
    row = next(el for el in math.iter() if any(c.tag == "mtable" for c in el))
    assert [c.tag for c in row] == ["mo", "mtable", "mo"]
    assert (row[0].text, row[2].text) == tuple(fences)
    assert [(c.get("stretchy"), c.get("fence"), c.get("form")) for c in (row[0], row[2])] == \
        [("true", "true", "prefix"), ("true", "true", "postfix")]


def test_matrix_without_brackets_leaves_its_neighbours_alone():
    math = tree(r"a + \begin{matrix} 1 \end{matrix} + b")
    assert not [mo for mo in math.iter("mo") if mo.get("stretchy")]


def test_left_right_around_a_matrix_stays_as_it_was():
    math = tree(r"\left(\begin{matrix} a \\ b \end{matrix}\right)", display=True)
    assert shape(math).startswith("math(mrow(mrow(mo:(,mtable(")


def test_room_above_a_radical_over_a_fraction_or_in_a_denominator():
    over = tree(r"\omega_n = \sqrt{\frac{K_p K_m}{R J}}", display=True).find(".//msqrt")
    assert len(over) == 1 and over[0].tag == "mrow" and over[0].get("style") == M.GAP
    assert over[0].find(".//mfrac") is not None
    under = tree(r"\zeta = \frac{B}{2\sqrt{K_p J}}").find(".//msqrt")
    assert under.get("style") == M.GAP
    plain = tree(r"\sqrt{2} + \frac{\sqrt{x}}{2}")
    assert not [el for el in plain.iter() if el.get("style") and el.tag != "math"]


def test_output_stays_markdown_safe():
    out = M.markdown_with_mathml(r"$T_i' + \begin{bmatrix} a_1 \\ b \end{bmatrix} + |x|$")
    texts = re.findall(r">([^<]+)<", out)
    assert texts and not any(c in t for t in texts for c in "*_[]`|")
    assert "&#x02032;" in out and "&#91;" in out and "&#124;" in out


def test_unparsable_output_is_left_as_latex2mathml_wrote_it():
    assert M._mathml(r"\text{a < b}", False).count("<math") == 1


def test_every_lesson_converts_with_the_adjustments(monkeypatch):
    seen, convert = [], M._mathml

    def recording(latex, display):
        seen.append((latex, convert(latex, display)))
        return seen[-1][1]

    monkeypatch.setattr(M, "_mathml", recording)
    load_lessons()
    assert len(seen) > 100
    found = {}
    for latex, html in seen:
        math = parse(html)
        assert not problems(math), (latex, problems(math))
        assert math.get("style", "").startswith("font-family:"), latex
        for name, hit in (("prime", "'" in latex), ("lim", r"\lim" in latex), ("matrix", "matrix}" in latex),
                          ("sqrt of frac", math.find(".//msqrt//mfrac") is not None)):
            found[name] = found.get(name, 0) + hit
    assert all(found.values()), found                      # the lessons still have each case
