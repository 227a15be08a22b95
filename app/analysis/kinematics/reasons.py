"""Why a target cannot be reached, in the words the lab shows (one string per reason).

Every refusal of the inverse geometric model and of the workspace test is one of these, so a
lesson, the CLI and a test can compare them as they are.
"""
import math

OUTSIDE = "outside the outer boundary"   # farther than the stretched arm reaches
HOLE = "inside the hole"                 # nearer than the most folded allowed arm reaches
LIMIT = "beyond a joint limit"           # only joint values outside the limits reach it
OFF_PLANE = "off the arm's plane"        # a planar arm's target out of its plane of motion

REASONS = (OUTSIDE, HOLE, LIMIT, OFF_PLANE)


class KinematicsError(ValueError):
    """A robot whose structure has no closed form here, or a target of the wrong shape."""


def past_limit(j: int, value: float, lower: float, upper: float) -> str:
    """Joint j (from 0) at `value`, past one of its limits, said so that it reads right even
    when the value rounds to the limit (a bisection stops 1e-9 rad past it)."""
    side, bound = ("lower", lower) if value < lower else ("upper", upper)
    return (f"q{j + 1} = {value:.4g} rad ({math.degrees(value):.1f}°), past its {side} limit "
            f"{bound:.4g} rad ({math.degrees(bound):.1f}°)")
