"""Named, ranged parameters: what a student may set from the command line (and later a slider).

Refusals say the name, the allowed range and the unit, so that a typo never silently runs
something else.
"""
from __future__ import annotations

from dataclasses import dataclass
import math


class ParamError(ValueError):
    """A parameter a user set is unknown, not a number, or out of range."""


@dataclass(frozen=True)
class ParamSpec:
    name: str
    lo: float
    hi: float
    unit: str
    doc: str

    def check(self, value: float) -> float:
        if not math.isfinite(value) or not (self.lo <= value <= self.hi):
            raise ParamError(f"{self.name} = {value:g} is out of range: allowed {self.lo:g} … {self.hi:g} {self.unit}".rstrip())
        return value


def parse_assignments(items: list[str], specs: dict[str, ParamSpec]) -> dict[str, float]:
    """Parse ["Kp=5", "Kd=0.1", …] against specs: unknown names, non-numbers and out-of-range
    values raise ParamError naming the allowed names or range."""
    out: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep:
            raise ParamError(f"expected NAME=VALUE, got {item!r}")
        if name not in specs:
            raise ParamError(f"unknown parameter {name!r}; allowed: {', '.join(specs)}")
        try:
            value = float(text)
        except ValueError:
            raise ParamError(f"{name} must be a number, got {text.strip()!r}") from None
        out[name] = specs[name].check(value)
    return out
