"""Whether a simulated response settled, and if not, why: the verdict a run gets before any step
metric is read from it. A bounded oscillation through the voltage limit is not a stable step,
and a joint still moving at the end of the run has no settling time or final value.

    settled       over the last tenth of the run the signal stays within `band` of its last value
    diverged      the simulator stopped the run (a state beyond its bounds: its reason says
                  "diverged"), or the signal is not finite
    limit_cycle   it oscillates over the second half of the run, the drive saturates there, and the
                  swing does not die out (the last quarter keeps 90 % of the quarter before)
    growing       it oscillates and the swing grows by 5 % from one quarter to the next, or the
                  simulator saw the error grow or keep swinging over the run (its reason is kept)
    hunting       the joint sticks and breaks away again at least HUNT times over the second half
                  of the run: the stick–slip limit cycle of an integral action against static
                  friction (it may look settled while it sticks, so this comes first)
    not_settled   none of these: still creeping or still ringing when the run ends
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TEXT = {"settled": "settled",
        "diverged": "unstable: it diverges",
        "limit_cycle": "unstable: limit cycle through the voltage limit",
        "growing": "unstable: the oscillation grows",
        "not_settled": "not settled within the run",
        "hunting": "hunting: a stick–slip cycle (integral action against static friction)"}
TAIL = 0.1          # the fraction of the run, at its end, that must lie within the band
MIN_TAIL = 5        # samples
KEEP = 0.9          # … and the share of it a limit cycle keeps (a swing dying faster is still ringing)
GROWTH = 1.05       # the swing of the last quarter over the quarter before, for "growing"
HUNT = 2            # break-aways over the second half of the run, for "hunting"


@dataclass(frozen=True)
class Verdict:
    kind: str       # a key of TEXT
    text: str

    @property
    def settled(self) -> bool:
        return self.kind == "settled"

    @property
    def stable(self) -> bool:
        """False for the verdicts that say "unstable"; a run merely not settled, or hunting (a
        bounded stick–slip cycle, not an unstable loop), is not called so."""
        return self.kind in ("settled", "not_settled", "hunting")


def _crossings(x: np.ndarray) -> int:
    s = np.sign(x - x.mean())
    s = s[s != 0]
    return int(np.sum(s[1:] != s[:-1]))


def verdict(y: np.ndarray, saturated: np.ndarray | None, band: float, diverged: str | None = None,
            stuck: np.ndarray | None = None) -> Verdict:
    """The verdict on the samples y (uniform in time, the run's whole length) of the signal that
    must settle, `band` its tolerance (e.g. 2 % of the step), `saturated` whether the drive was at
    its limit at each sample (None: never), `diverged` the simulator's reason when it stopped the
    run (None: it ran to the end), `stuck` whether static friction held the joint at each sample
    (None: no dry friction)."""
    y = np.asarray(y, dtype=float)
    if (diverged is not None and "diverged" in diverged) or not np.all(np.isfinite(y)):
        return Verdict("diverged", f"unstable: {diverged}" if diverged else TEXT["diverged"])
    n = y.size
    if diverged is None and stuck is not None and _hunts(np.asarray(stuck, bool)):
        return Verdict("hunting", TEXT["hunting"])
    v = _classify(y, saturated, band) if n >= 2 * MIN_TAIL else Verdict("not_settled", TEXT["not_settled"])
    if diverged is not None and v.stable:       # the simulator saw it grow over the whole run
        return Verdict("growing", f"unstable: {diverged}" if diverged else TEXT["growing"])
    return v


def _hunts(stuck: np.ndarray) -> bool:
    late = stuck[stuck.size // 2 - 1:] if stuck.size >= 2 else stuck
    return int(np.sum(late[:-1] & ~late[1:])) >= HUNT


def _classify(y: np.ndarray, saturated: np.ndarray | None, band: float) -> Verdict:
    n = y.size
    tail = y[-max(MIN_TAIL, int(TAIL * n)):]
    if np.max(np.abs(tail - y[-1])) <= band:
        return Verdict("settled", TEXT["settled"])
    half, q3, q4 = y[n // 2:], y[n // 2: 3 * n // 4], y[3 * n // 4:]
    a3, a4 = np.ptp(q3), np.ptp(q4)
    oscillates = _crossings(half) >= 2
    late_saturation = saturated is not None and bool(np.any(np.asarray(saturated)[n // 2:]))
    if oscillates and late_saturation and a4 >= KEEP * a3:
        return Verdict("limit_cycle", TEXT["limit_cycle"])
    if oscillates and a4 > GROWTH * a3:
        return Verdict("growing", TEXT["growing"])
    return Verdict("not_settled", TEXT["not_settled"])


def oscillation_period(t: np.ndarray, y: np.ndarray) -> float | None:
    """The period [s] of the oscillation over the second half of the run: the mean spacing of the
    upward crossings of its mean value; None with fewer than three crossings."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    n = y.size
    tt, yy = t[n // 2:], y[n // 2:] - np.mean(y[n // 2:])
    up = np.flatnonzero((yy[:-1] < 0) & (yy[1:] >= 0))
    if up.size < 3:
        return None
    # the crossing times, interpolated between samples
    tc = tt[up] - yy[up] * (tt[up + 1] - tt[up]) / (yy[up + 1] - yy[up])
    return float(np.mean(np.diff(tc)))
