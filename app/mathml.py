"""Markdown with LaTeX math → Markdown with MathML, converted on the server once
(latex2mathml): $inline$ and $$display$$, \\$ for a dollar sign, code spans left alone. Lessons'
texts and the figures' Markdown (readouts, exercises) go through here.

latex2mathml's output is then adjusted for Chromium's native MathML (issue 11 §6):
- a font with a MATH table is asked for by name: Chromium's `math` family can resolve to a plain
  serif (it does on Debian even with DejaVu Math TeX Gyre installed), and without one no bracket
  or radical stretches;
- a prime goes next to its base, T′ (then the subscript, T′ᵢ), not into the superscript, where
  Chromium draws U+2032 at script size, a speck above the letter;
- \\lim (max, min, sup, inf) takes its limit in an munder: below it in display math, at the side
  inline as TeX does (the operator's movablelimits);
- a matrix and its brackets get an mrow of their own, so the brackets stretch to the matrix and
  not to the tallest thing on the line;
- a radical over a fraction, or in a denominator, gets 0.15em above it, so that its bar does not
  run into a fraction bar."""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from latex2mathml.converter import convert as _latex_to_mathml

_MATH_RE = re.compile(r"(?<!\\)\$\$(.+?)(?<!\\)\$\$|(?<!\\)\$(?!\$)(.+?)(?<!\\)\$", re.S)
_CODE_RE = re.compile(r"```.*?```|`[^`\n]*`", re.S)
# Characters Markdown would read inside MathML text (the converter leaves letters and some
# punctuation bare): written as character references, they reach the browser unchanged.
_MD_SPECIAL = {c: f"&#{ord(c)};" for c in "*_~`[]\\|<>$"}


class MathError(ValueError):
    """Unbalanced $ or LaTeX that latex2mathml refuses; offset = index in the text."""

    def __init__(self, message: str, offset: int):
        super().__init__(message)
        self.offset = offset


_NS = ' xmlns="http://www.w3.org/1998/Math/MathML"'
MATH_FONTS = ("'STIX Two Math', 'Cambria Math', 'Latin Modern Math', 'DejaVu Math TeX Gyre', "
              "'Libertinus Math', 'Noto Sans Math', math")
_PRIMES = "\u2032\u2033\u2034\u2057"
_LIMITS = {"lim", "max", "min", "sup", "inf"}
_FENCES = {"(": ")", "[": "]", "{": "}", "|": "|", "\u2016": "\u2016"}   # a matrix's, opening: closing
GAP = "padding-top: 0.15em"


def _el(tag: str, *children: ET.Element, text: str | None = None, **attrib: str) -> ET.Element:
    el = ET.Element(tag, attrib)
    el.text = text
    el.extend(children)
    return el


def _is_prime(el: ET.Element) -> bool:
    return el.tag in ("mi", "mo") and bool(el.text) and not el.text.strip(_PRIMES)


def _prime_to_base(el: ET.Element) -> None:
    """msup/msubsup whose superscript starts with primes: the primes join the base."""
    sup = el[-1]
    items = list(sup) if sup.tag == "mrow" else [sup]
    n = next((k for k, item in enumerate(items) if not _is_prime(item)), len(items))
    if not n:
        return
    base = [el[0], _el("mo", text="".join(item.text for item in items[:n]))]
    scripts = list(el)[1:-1] + ([_el("mrow", *items[n:])] if items[n:] else [])
    el[:] = [_el("mrow", *base), *scripts] if scripts else base
    el.tag = ("mrow", "msup" if el.tag == "msup" else "msub", "msubsup")[len(scripts)]


def _polish(math: ET.Element) -> None:
    math.set("style", f"font-family: {MATH_FONTS}")
    parent = {child: p for p in math.iter() for child in p}
    for el in list(math.iter()):
        if el.tag in ("msup", "msubsup"):
            _prime_to_base(el)
        elif el.tag == "msub" and el[0].tag == "mo" and el[0].text in _LIMITS:
            el.tag = "munder"
            el[0].set("movablelimits", "true")   # Chromium's dictionary does not say so for lim
        elif el.tag == "mo" and el.text == "\u221e":   # \infty comes as an <mo>, spaced as one
            el.tag = "mi"
        elif el.tag == "mtable" and el in parent:   # bmatrix, pmatrix, …: <mo>(</mo><mtable/><mo>)</mo>
            row = list(parent[el])
            i = row.index(el)
            fences = row[i - 1:i + 2:2] if 0 < i < len(row) - 1 else []
            if [f.tag for f in fences] == ["mo", "mo"] and _FENCES.get(fences[0].text, 0) == fences[1].text:
                for mo, form in zip(fences, ("prefix", "postfix")):
                    mo.attrib.update(stretchy="true", fence="true", form=form)
                if len(row) > 3:
                    parent[el][i - 1:i + 2] = [_el("mrow", fences[0], el, fences[1])]
        elif el.tag == "msqrt":
            if any(d.tag == "mfrac" for d in el.iter()):
                el[:] = [_el("mrow", *el, style=GAP)]
            up, below = parent.get(el), el
            while up is not None and up.tag != "mfrac":
                up, below = parent.get(up), up
            if up is not None and below is up[1]:
                el.set("style", GAP)


def _mathml(latex: str, display: bool) -> str:
    html = _latex_to_mathml(latex.strip(), display="block" if display else "inline").replace("\n", "")
    try:
        math = ET.fromstring(html.replace(_NS, "", 1))
    except ET.ParseError:  # e.g. a bare < inside \text{}: left as latex2mathml wrote it
        pass
    else:
        _polish(math)
        html = re.sub(r"[^\x00-\x7f]", lambda m: f"&#x{ord(m.group()):05X};",
                      ET.tostring(math, encoding="unicode")).replace("<math", "<math" + _NS, 1)
    return re.sub(r">([^<]+)<", lambda m: ">" + "".join(_MD_SPECIAL.get(c, c) for c in m.group(1)) + "<",
                  html)


def markdown_with_mathml(text: str) -> str:
    """Markdown with $…$ (inline) and $$…$$ (display) LaTeX replaced by MathML; code spans
    and blocks are left alone, \\$ is a dollar sign. Raises MathError."""
    out, pos = [], 0
    for code in list(_CODE_RE.finditer(text)) + [None]:
        end = code.start() if code else len(text)
        out.append(_convert_math(text[pos:end], pos))
        if code:
            out.append(code.group(0))
            pos = code.end()
    return "".join(out)


def _convert_math(text: str, base: int) -> str:
    out, pos = [], 0
    for m in _MATH_RE.finditer(text):
        out.append(text[pos:m.start()])
        latex, display = (m.group(1), True) if m.group(1) is not None else (m.group(2), False)
        try:
            out.append(_mathml(latex, display))
        except Exception as exc:  # latex2mathml raises its own exception types
            raise MathError(f"LaTeX {latex.strip()!r} cannot be converted: {exc}", base + m.start()) from None
        pos = m.end()
    rest = text[pos:]
    stray = re.search(r"(?<!\\)\$", rest)
    if stray:
        raise MathError("unbalanced $ (write \\$ for a dollar sign)", base + pos + stray.start())
    out.append(rest)
    return "".join(out).replace("\\$", "$")
