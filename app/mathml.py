"""Markdown with LaTeX math → Markdown with MathML, converted on the server once
(latex2mathml): $inline$ and $$display$$, \\$ for a dollar sign, code spans left alone. Lessons'
texts and the figures' Markdown (readouts, exercises) go through here."""
from __future__ import annotations

import re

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


def _mathml(latex: str, display: bool) -> str:
    html = _latex_to_mathml(latex.strip(), display="block" if display else "inline")
    return re.sub(r">([^<]+)<", lambda m: ">" + "".join(_MD_SPECIAL.get(c, c) for c in m.group(1)) + "<",
                  html.replace("\n", ""))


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
