"""Dry friction with sticking: Coulomb friction while a joint slides, static friction while it
sticks, taken implicitly over one integration step.

Over a step of length h the joint velocities are q̇⁺ = q̇_free − A f, where q̇_free is what they
would be without dry friction, f the dry-friction torques (link side, opposing the motion) and
A = h·M̃⁻¹ with M̃ the mass matrix plus the simulator's armature (rotor inertia and the implicit
damping). Each joint j then obeys, at the end of the step,

    q̇⁺_j > 0  →  f_j = T_j+,        q̇⁺_j < 0  →  f_j = −T_j−,        q̇⁺_j = 0  →  −T_j− ≤ f_j ≤ T_j+,

with T = T_c (Coulomb) for a joint that was sliding and T = T_s ≥ T_c (static, "stiction") for
a joint that was stuck: a stuck joint breaks away only when the torque it would need to stay at
rest exceeds T_s; a sliding joint stops as soon as T_c can hold it. These conditions are the
optimality conditions of the strictly convex box problem

    minimise ½ fᵀ A f − fᵀ q̇_free  over  −T− ≤ f ≤ T+,

(its gradient A f − q̇_free is −q̇⁺), which has one solution; it is found by projected
Gauss–Seidel, warm-started from the previous step's torques (n ≤ 6, a few sweeps). When no joint
sticks and every sliding joint keeps its direction over the step, the friction is simply
T_c± against the motion and no problem is solved: one articulated-body solve, as without
friction. A joint held at rest stays exactly at rest (q̇ = 0, q unchanged), so the dead band of a
position loop (the error no torque within ±T_s can correct) is reproduced exactly, and so is the
stick–slip "hunting" of an integrator against static friction.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

SWEEPS = 60          # at most, per step (a warm start needs one to three)
TOL = 1e-12          # relative change of f that ends the sweeps
LOCK = 1e12          # the armature that holds a stuck joint, over the largest inertia


class DryFriction:
    """Per-joint dry friction, link side: Coulomb magnitudes tc_pos (q̇ > 0), tc_neg (q̇ < 0) and
    static magnitudes ts_pos, ts_neg (≥ the Coulomb ones), all ≥ 0. One object per run."""

    def __init__(self, tc_pos, tc_neg, ts_pos, ts_neg, h: float) -> None:
        self.tc_pos, self.tc_neg = np.asarray(tc_pos, float), np.asarray(tc_neg, float)
        self.ts_pos = np.maximum(np.asarray(ts_pos, float), self.tc_pos)
        self.ts_neg = np.maximum(np.asarray(ts_neg, float), self.tc_neg)
        self.h = h
        n = self.tc_pos.size
        self.active = (self.ts_pos > 0) | (self.ts_neg > 0)
        # sign(q̇)·half + mid = T_c+ (q̇ > 0) or −T_c− (q̇ < 0), and 0 for a joint without friction
        self._mid_c, self._half_c = (self.tc_pos - self.tc_neg) / 2, (self.tc_pos + self.tc_neg) / 2
        # the same as plain floats, for the per-joint tests of the fast paths
        self._tcp_list, self._mtcn_list = self.tc_pos.tolist(), (-self.tc_neg).tolist()
        self._lo_s, self._hi_s = (-self.ts_neg).tolist(), self.ts_pos.tolist()
        self._free_list = (~self.active).tolist()      # joints without dry friction
        self._patterns: dict[bytes, _Pattern] = {}
        self._zero = np.zeros(n)
        self.f = np.zeros(n)                           # the last step's torques (warm start)
        self._set_stuck(np.zeros(n, bool))

    @property
    def any(self) -> bool:
        return bool(np.any(self.active))

    @property
    def stuck(self) -> np.ndarray:
        """Which joints static friction holds at rest (after the last step)."""
        return self._pat.stuck

    @stuck.setter
    def stuck(self, value) -> None:
        self._set_stuck(self.active & np.asarray(value, bool))

    def _set_stuck(self, stuck: np.ndarray) -> None:
        key = stuck.tobytes()
        pat = self._patterns.get(key)
        if pat is None:
            pat = self._patterns[key] = _Pattern(stuck.copy())
        self._pat = pat

    def start(self, qd: np.ndarray) -> None:
        """Before a run: a joint with friction that starts at rest is stuck."""
        self.stuck = qd == 0
        self.f[:] = 0.0

    def acceleration(self, model: pin.Model, data: pin.Data, q: np.ndarray, qd: np.ndarray,
                     tau: np.ndarray) -> np.ndarray:
        """The joint accelerations of the step (q̇⁺ = q̇ + h q̈) under the efforts tau and
        dry friction; updates which joints stick. A stuck joint's returned
        q̈ is −q̇/h: call pin_stuck on the new state to make its velocity exactly zero.

        A guess comes first, checked against the conditions: the same joints stick as before and
        every sliding joint keeps its direction (the common case: a joint moving while the
        others are held, or all at rest, or all moving). Only when it fails is the box problem
        solved. The guess is written for speed, with few numpy calls: a step costs little more
        than without friction."""
        pat = self._pat
        if pat.none:
            acc = self._moving(model, data, q, qd, tau)
        elif pat.all:
            acc = self._all_held(model, data, q, qd, tau)
        else:
            acc = self._some_held(pat, model, data, q, qd, tau)
        return self._solve(model, data, q, qd, tau) if acc is None else acc

    def _moving(self, model, data, q, qd, tau) -> np.ndarray | None:
        """No joint stuck: every joint against T_c, the direction of its motion kept."""
        f = np.sign(qd) * self._half_c + self._mid_c    # T_c+ for q̇ > 0, −T_c− for q̇ < 0
        acc = pin.aba(model, data, q, qd, tau - f)
        h = self.h
        if not all(w * (w + h * a) > 0 or free
                   for w, a, free in zip(qd.tolist(), acc.tolist(), self._free_list)):
            return None
        self.f = f
        return acc

    def _within_static(self, f: np.ndarray) -> bool:
        return all(lo <= x <= hi for x, lo, hi in zip(f.tolist(), self._lo_s, self._hi_s))

    def _all_held(self, model, data, q, qd, tau) -> np.ndarray | None:
        """Every joint stuck (q̇ = 0): each holds what inverse dynamics at rest leaves of tau."""
        f = tau - pin.rnea(model, data, q, qd, self._zero)
        if not self._within_static(f):
            return None
        self.f = f
        return self._zero.copy()

    def _some_held(self, pat: "_Pattern", model, data, q, qd, tau) -> np.ndarray | None:
        """The stuck joints held, the sliding ones against T_c: the accelerations if every stuck
        joint's holding torque is within its static friction and no sliding joint turns; else
        None. The held joints are locked in a copy of the model by an armature LOCK times the
        largest inertia: their q̈ is then below 1e-12 of the others' (pin_stuck makes their
        state exact), and the holding torques are what inverse dynamics (rnea, with the
        armature) leaves of tau. Plain floats where numpy's per-call cost would dominate."""
        locked, ldata = pat.locked(model, q)
        h = self.h
        qdl = qd.tolist()
        fs = [(j, self._tcp_list[j] if qdl[j] > 0 else self._mtcn_list[j]) for j in pat.slide_list]
        tau_in = tau.copy()
        for j, fj in fs:
            tau_in[j] -= fj
        acc = pin.aba(locked, ldata, q, qd, tau_in)
        accl = acc.tolist()
        free = self._free_list
        for j, _ in fs:
            w = qdl[j]
            if not (w * (w + h * accl[j]) > 0 or free[j]):
                return None
        f = tau - pin.rnea(model, data, q, qd, acc)
        for j, fj in fs:
            f[j] = fj
        if not self._within_static(f):
            return None
        self.f = f
        return acc

    def _solve(self, model, data, q, qd, tau) -> np.ndarray:
        """The box problem (module docstring): which joints stick, and the friction on each."""
        h = self.h
        acc_free = pin.aba(model, data, q, qd, tau)
        v_free = qd + h * acc_free
        A = h * pin.computeMinverse(model, data, q)    # pinocchio 4.1 fills all of it
        stuck = self.stuck
        hi = np.where(stuck, self.ts_pos, self.tc_pos)
        lo = -np.where(stuck, self.ts_neg, self.tc_neg)
        f = _box_gauss_seidel(A, v_free, lo, hi, np.clip(self.f, lo, hi))
        v = v_free - A @ f
        stuck = self.active & (f > lo) & (f < hi)
        v[stuck] = 0.0
        self.f = f
        self._set_stuck(stuck)
        return (v - qd) / h

    def pin_stuck(self, q_new: np.ndarray, qd_new: np.ndarray, q_old: np.ndarray) -> None:
        """After the step: a stuck joint keeps its angle and has exactly zero velocity."""
        held = self._pat.held
        if held.size:
            q_new[held] = q_old[held]
            qd_new[held] = 0.0


class _Pattern:
    """What a pattern of stuck joints fixes: the held and the sliding joints, and the model with
    the held ones locked (made on first use)."""

    def __init__(self, stuck: np.ndarray) -> None:
        self.stuck = stuck
        self.held = np.flatnonzero(stuck)
        self.none, self.all = not stuck.any(), bool(stuck.all())
        self.slide_list = np.flatnonzero(~stuck).tolist()
        self._locked: tuple[pin.Model, pin.Data] | None = None

    def locked(self, model: pin.Model, q: np.ndarray) -> tuple[pin.Model, pin.Data]:
        """The model with the held joints locked (by a huge armature), and its data."""
        if self._locked is None:
            m = model.copy()
            big = LOCK * (1.0 + float(np.max(np.diag(pin.crba(model, model.createData(), q)))))
            m.armature = model.armature + big * self.stuck
            self._locked = (m, m.createData())
        return self._locked


def _box_gauss_seidel(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                      f0: np.ndarray) -> np.ndarray:
    """argmin ½ fᵀAf − bᵀf over lo ≤ f ≤ hi (A symmetric positive definite), by projected
    Gauss–Seidel from f0. Plain floats: for n ≤ 6 this beats numpy's per-call cost."""
    n = b.size
    a = A.tolist()
    bb, l, u = b.tolist(), lo.tolist(), hi.tolist()
    f = f0.tolist()
    scale = max(max(abs(x) for x in u), max(abs(x) for x in l), 1e-300)
    for _ in range(SWEEPS):
        change = 0.0
        for j in range(n):
            row = a[j]
            v = bb[j] - sum(row[k] * f[k] for k in range(n))       # q̇⁺_j with the current f
            new = f[j] + v / row[j]
            new = l[j] if new < l[j] else u[j] if new > u[j] else new
            change = max(change, abs(new - f[j]))
            f[j] = new
        if change <= TOL * scale:
            break
    return np.array(f)
