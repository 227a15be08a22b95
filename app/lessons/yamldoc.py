"""Reading a lesson's front matter: YAML with the line of every node, and the small checks every
field goes through (known keys, numbers, texts), each refusal a LessonError "file:line: field '…': …"."""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import yaml

from app import ROOT
from app.lessons.model import LessonError

# --- YAML with line numbers ----------------------------------------------------------------
class _Doc:
    """The front matter as Python values plus the line of every node, by field path."""

    def __init__(self, where: str, first_line: int):
        self.where, self.first_line = where, first_line
        self.lines: dict[str, int] = {}
        self.etype = None          # the scenario's experiment type, once read (its params, quantities, …)

    def error(self, path: str, message: str) -> LessonError:
        line = self.lines.get(path)
        while line is None and path:
            path_up = re.sub(r"(\.[^.\[]+|\[\d+\])$", "", path)
            if path_up == path:
                break
            path, line = path_up, self.lines.get(path_up)
        line = self.first_line if line is None else line
        return LessonError(f"{self.where}:{line}: field '{path or '(front matter)'}': {message}")

    def plain(self, node: yaml.Node, path: str) -> Any:
        self.lines.setdefault(path, self.first_line + node.start_mark.line)
        if isinstance(node, yaml.MappingNode):
            out = {}
            for key_node, value_node in node.value:
                if not isinstance(key_node, yaml.ScalarNode):
                    raise self.error(path, "keys must be plain names")
                key = key_node.value
                sub = f"{path}.{key}" if path else key
                self.lines[sub] = self.first_line + key_node.start_mark.line
                if key in out:
                    raise self.error(sub, "given twice")
                out[key] = self.plain(value_node, sub)
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.plain(item, f"{path}[{i}]") for i, item in enumerate(node.value)]
        return _scalar(node)


_FLOAT_RE = re.compile(r"^[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$")


def _scalar(node: yaml.ScalarNode) -> Any:
    """A scalar as YAML 1.2 reads it (2e-4 is a number; yes/no stay text)."""
    text = node.value
    if node.style in ("'", '"', "|", ">"):
        return text
    if text in ("true", "True"):
        return True
    if text in ("false", "False"):
        return False
    if text in ("null", "~", ""):
        return None
    if re.fullmatch(r"[-+]?\d+", text):
        return int(text)
    if _FLOAT_RE.match(text):
        return float(text)
    return text


# --- loading --------------------------------------------------------------------------------
def _show(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def _split(text: str, where: str) -> tuple[str, str, int]:
    """(front matter, body, line of the body's first line)."""
    lines = text.splitlines(keepends=True)
    if not lines or lines[0].strip() != "---":
        raise LessonError(f"{where}:1: field '(front matter)': a lesson starts with a line '---', "
                          f"then YAML, then a line '---', then the Markdown text")
    for i in range(1, len(lines)):
        if lines[i].strip() == "---":
            return "".join(lines[1:i]), "".join(lines[i + 1:]), i + 2
    raise LessonError(f"{where}:1: field '(front matter)': no closing '---' line")


def _keys(doc: _Doc, value: Any, path: str, spec: dict[str, bool]) -> dict:
    if not isinstance(value, dict):
        raise doc.error(path, f"must be a mapping with {', '.join(spec)}")
    for key in value:
        if key not in spec:
            raise doc.error(f"{path}.{key}" if path else key,
                            f"unknown field (allowed: {', '.join(spec)})")
    for key, required in spec.items():
        if required and key not in value:
            raise doc.error(path, f"missing field '{key}'")
    return value


def _number(doc: _Doc, value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise doc.error(path, f"must be a number, got {value!r}")
    return float(value)


def _text(doc: _Doc, value: Any, path: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise doc.error(path, f"must be a non-empty text, got {value!r}")
    return value.strip()


def _yaml_error(exc: yaml.YAMLError, front: str, where: str) -> LessonError:
    """file:line: field 'key': … from a YAML error; the line is where the construct that failed
    began (an unclosed bracket, a bad indent), the key the nearest one at or above it."""
    marks = [m for m in (getattr(exc, "context_mark", None), getattr(exc, "problem_mark", None)) if m]
    line0 = marks[0].line if marks else 0
    src = front.splitlines()
    key = None
    for j in range(min(line0, len(src) - 1), -1, -1):
        m = re.match(r"\s*-?\s*([A-Za-z_]\w*)\s*:", src[j])
        if m:
            key = m.group(1)
            break
    problem = getattr(exc, "problem", None) or str(exc)
    if len(marks) == 2 and marks[1].line != marks[0].line:
        problem += f" (noticed on line {2 + marks[1].line})"
    return LessonError(f"{where}:{2 + line0}: field '{key or '(front matter)'}': not valid YAML: {problem}")
