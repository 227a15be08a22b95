"""When a slider's value is taken: the number box beside every slider sends each keystroke.

What viser 1.1.1's client sends (client/src/components/Slider.tsx: a Mantine Slider and a Mantine
NumberInput side by side, one value, one message type `GuiUpdateMessage {value}` for both):
- the box sends the number it holds after every keystroke that leaves a number: "4", "40",
  "400.4"; nothing for "", "-" or "."; "4." sends 4 again, which the server drops as unchanged.
  It does not clamp while typing. Digits after the point are cut to the slider's `precision`
  (viser derives it from value, min, max and step: an integer slider's box refuses the point, and
  "400.4" arrives as 4004). Enter sends nothing. Leaving the box sends min or max if the number
  is outside them (Mantine's blur clamping), else nothing. Arrow keys in the box step by `step`.
- the track sends in-range values on the grid min + k·step (or max): a drag one message per
  move, a click one, an arrow key on the thumb the value one step away.
- the client's throttle sends at most one message every 50 ms, the newest last.
The server therefore never hears "Enter" or "left the box" for an in-range number; it must tell
a keystroke from a drag by the value itself, and take a typed number after a pause.

The rules, for a value v arriving from the browser (in the slider's shown units; "text" is the
number as the box writes it, "one key away" means one text is the other with characters added or
removed at the end, as typing and Backspace do; "held" means remembered, neither written back,
clamped, nor computed):
1. v is the bound that Mantine's blur puts in place of a held out-of-range number u (v = clamp(u),
   v not one key away from u): the student left the box, and u is taken now: clamped to v, with
   one "Value clamped" note. (Where clamp(u) is one key away from u — "2" → "20" with min 20 —
   it cannot be told from typing on; it is held by rule 4 and taken after the pause without a note.)
2. v is outside [min, max]: it can only have been typed: held until PAUSE_S pass without another
   value; then clamped to the range, written back into the box, one note, computed.
3. v is on the grid and came less than DRAG_GAP_S after the previous value: a drag (its messages
   are 50 ms apart): taken now, the newest wins.
4. a value is held and v is one key away from it: typing goes on: held, the pause starts again.
5. v is one step from the value before (what an arrow key or a slow drag sends): taken now.
6. v is off the grid: typed: held until PAUSE_S.
7. v is one key away from the value before: a key typed or deleted: held until PAUSE_S.
8. v is a single digit ("4"), more than one step away: perhaps the first key of "45", perhaps a
   click on the track: held until PAUSE_S.
9. anything else (a click or a jump of the thumb, a number pasted or filled at once): taken now.
A held value is taken when its time is up (`poll`). A value the server writes into the box
(`moved`: a tuning action, or a test driving the handle) is taken at once and ends any holding.
The pause counts from the last key that changed the number: the point and zeros after it change
nothing, and viser's server drops a value equal to the one it holds before any callback sees it,
so "0.005" is three silent keys after "0". PAUSE_S covers four such keys at 250 ms each; a held
0, nearly always the start of "0.0…", waits ZERO_S more.

What this cannot do: keys closer than DRAG_GAP_S, on the grid, are taken as they come (the final
value still wins); a key that lands one grid step away from the number before (0.01 → 0.011 with
step 0.001, or a first "4" over 4.5) is taken like an arrow key; a click on the track at a
one-digit value more than a step away waits PAUSE_S; a student who stops for longer than PAUSE_S
in the middle of a number has that part taken (and, outside the range, clamped into the box). The box's precision is raised by
EXTRA_DECIMALS (`box_decimals`) so that a decimal point can be typed into any box.
"""
from __future__ import annotations

import re
import time
from dataclasses import dataclass
from decimal import Decimal
from typing import Callable

PAUSE_S = 1.2          # a typed value is taken after this long without a change of the number
ZERO_S = 0.8           # and a held 0 this much longer (its point and zeros send nothing)
DRAG_GAP_S = 0.07      # viser's client sends a drag at most every 50 ms
EXTRA_DECIMALS = 2     # digits a student may type beyond those of the slider's step
MAX_DECIMALS = 8

_ONE_DIGIT = re.compile(r"-?\d")


def decimals_of(x: float) -> int:
    """Digits after the point in the shortest writing of x (0.005 → 3, 40.0 → 0)."""
    exponent = Decimal(repr(float(x))).normalize().as_tuple().exponent
    return max(0, -int(exponent))


def box_decimals(lo: float, hi: float, step: float, value: float) -> int:
    """The digits the box takes after the point: those the slider's numbers need, plus
    EXTRA_DECIMALS, so that "400.4" can be typed beside an integer step."""
    need = max(decimals_of(x) for x in (lo, hi, step, value))
    return min(MAX_DECIMALS, need + EXTRA_DECIMALS)


@dataclass(frozen=True)
class Taken:
    """A value to use now: `value` in range, `typed` what arrived (they differ when clamped)."""

    value: float
    typed: float

    @property
    def clamped(self) -> bool:
        return self.value != self.typed


class Entry:
    """The typed-entry state of one slider (shown units). Not thread-safe: one caller at a time.

    `receive(v)` for each value from the browser, `moved(v)` for a value the server set, `poll()`
    when `deadline` (on `clock`) has passed; each returns the Taken value to use, or None."""

    def __init__(self, lo: float, hi: float, step: float, value: float, decimals: int,
                 clock: Callable[[], float] = time.monotonic):
        self.lo, self.hi, self.step, self.decimals = float(lo), float(hi), float(step), decimals
        self.clock = clock
        self.shown = float(value)          # what the box holds, as far as the server knows
        self.held: float | None = None
        self.deadline: float | None = None
        self._last = -1e9                  # clock time of the previous value from the browser

    # --- what a number looks like -------------------------------------------------------------
    def text(self, x: float) -> str:
        s = f"{float(x) + 0.0:.{self.decimals}f}"
        if "." in s:
            s = s.rstrip("0").rstrip(".")
        return "0" if s == "-0" else s

    def _one_key(self, a: float, b: float) -> bool:
        ta, tb = self.text(a), self.text(b)
        return ta != tb and (_extends(ta, tb) or _extends(tb, ta))

    def clamp(self, x: float) -> float:
        return min(max(float(x), self.lo), self.hi)

    def _in_range(self, x: float) -> bool:
        return abs(self.clamp(x) - x) <= 1e-12 * max(1.0, abs(x))

    def _on_grid(self, x: float) -> bool:
        if x in (self.lo, self.hi):
            return True
        k = (x - self.lo) / self.step
        return abs(k - round(k)) <= 1e-6

    def _near(self, a: float, b: float) -> bool:
        return abs(a - b) <= self.step * (1 + 1e-6)

    # --- events --------------------------------------------------------------------------------
    def receive(self, v: float) -> Taken | None:
        """A value from the browser (a key in the box or a move of the thumb)."""
        v = float(v)
        now = self.clock()
        gap, self._last = now - self._last, now
        before, held = self.shown, self.held
        self.shown = v
        if (held is not None and not self._in_range(held) and v == self.clamp(held)
                and not self._one_key(v, held)):
            return self._take(held)                                  # 1: left the box
        if not self._in_range(v):
            return self._hold(v, now)                                # 2
        on_grid = self._on_grid(v)
        if on_grid and gap < DRAG_GAP_S:
            return self._take(v)                                     # 3: a drag
        if held is not None and self._one_key(v, held):
            return self._hold(v, now)                                # 4: typing goes on
        if self._near(v, before):
            return self._take(v)                                     # 5: an arrow key, a slow drag
        if not on_grid or self._one_key(v, before):
            return self._hold(v, now)                                # 6, 7: typed
        if _ONE_DIGIT.fullmatch(self.text(v)):
            return self._hold(v, now)                                # 8: a first key?
        return self._take(v)                                         # 9

    def poll(self) -> Taken | None:
        """The held value, once its time is up."""
        if self.held is None or self.clock() < self.deadline:
            return None
        return self._take(self.held)

    def moved(self, v: float) -> Taken | None:
        """The server set the slider to v: taken at once; None if the box already shows it
        (the echo of a value the server wrote, or of one just received)."""
        v = float(v)
        if v == self.shown:
            return None
        return self._take(v)

    def _hold(self, v: float, now: float) -> None:
        self.held, self.deadline = v, now + PAUSE_S + (ZERO_S if v == 0 else 0.0)
        return None

    def _take(self, v: float) -> Taken:
        value = self.clamp(v)
        self.shown, self.held, self.deadline = value, None, None
        return Taken(value, v)


def _extends(longer: str, prefix: str) -> bool:
    """`longer` is `prefix` with keys typed after it. "-0" arrives as 0 (the minus sign alone sends
    nothing, and −0 is 0), so "−0.5" extends "0" too."""
    return longer.startswith(prefix) or (prefix == "0" and longer.startswith("-0"))
