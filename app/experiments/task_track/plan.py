"""The elementary controller's joint reference (course II.2.1): x*(t) through the inverse
geometric model on ONE aspect gives q*(t); q̇* = J⁻¹ ẋ* and q̈* = J⁻¹ (ẍ* − J̇ q̇*) on the
controller's model (J its task rows, J̇ q̇ its classical acceleration at q̈ = 0).

The IGM is solved at every time step of the motion (the times the simulator asks for). Each
sample takes, among the solutions of the chosen aspect (a boundary solution, "stretched" or
"folded", belongs to both sides of it), the one nearest the previous sample, every angle taken
modulo 2π nearest the previous sample's (the IGM itself gives the angle nearest 0).

Refused before anything is simulated (PlanError, a ParamError), saying where — the first failing
s, its time t and the point, refined by bisection in t to 1e-9 s — and why:
- WORKSPACE: no allowed solution reaches the point (the kinematics' reason: inside the hole,
  outside the outer boundary, beyond a joint limit, off the arm's plane), or the chosen branch
  would have to pass a joint's limit to go on;
- ASPECT: the point is reachable, but only in other aspects (named): the aspects of BEGIN and
  END differ and no branch of the IGM joins them (no reconfiguration happens along a path).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from app.analysis.kinematics import LIMIT, Planar2RGeometry, geometry_of, inverse
from app.analysis.kinematics.reasons import past_limit
from app.experiments.task_track.path import CartesianPath
from app.params import ParamError
from app.references import Reference

WORKSPACE, ASPECT = "workspace", "aspect"
_BOUNDARY = ("stretched", "folded")


class PlanError(ParamError):
    """A path the elementary controller cannot follow; `problem` is WORKSPACE or ASPECT, and
    s, t, point say where."""

    def __init__(self, message: str, problem: str, s: float, t: float, point: np.ndarray) -> None:
        super().__init__(message)
        self.problem, self.s, self.t, self.point = problem, s, t, point


def matches(label: str, aspect: str) -> bool:
    """Whether a solution labelled `label` belongs to `aspect` (a boundary part fits both sides)."""
    parts, want = label.split(", "), aspect.split(", ")
    return len(parts) == len(want) and all(p == w or p.endswith(_BOUNDARY) for p, w in zip(parts, want))


@dataclass(frozen=True, eq=False)
class Plan(Reference):
    """q*(t) on the grid `t` over the motion (held after it, at rest before it) with x*(t)."""

    path: CartesianPath
    aspect: str
    rotation: np.ndarray | None      # PUMA: the orientation held; planar: None
    t: np.ndarray                    # (N,) s, 0 … T_move
    x: np.ndarray                    # (N, 3) m, world
    xd: np.ndarray
    q: np.ndarray                    # (N, n) rad
    qd: np.ndarray
    qdd: np.ndarray

    def sample(self, t: float):
        q, qd, qdd = self.sample_many(np.array([t]))
        return q[0], qd[0], qdd[0]

    def sample_many(self, ts):
        """Exact on the grid (the simulator's times); linear between grid points."""
        ts = np.asarray(ts, float)
        return tuple(np.column_stack([np.interp(ts, self.t, a[:, k]) for k in range(a.shape[1])])
                     for a in (self.q, self.qd, self.qdd))

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    @property
    def peak_speed(self) -> np.ndarray:
        """Per joint, rad/s: the larger of max |q̇*| and the largest step of q* over its time step.
        A jump of the branch (the PUMA's wrist turning by π as q5 passes 0 on one aspect) has no
        derivative; its step over dt is the speed it asks of the loop."""
        steps = np.abs(np.diff(self.q, axis=0)) / np.diff(self.t)[:, None]
        return np.maximum(np.max(np.abs(self.qd), axis=0), np.max(steps, axis=0, initial=0.0))


def plan(path: CartesianPath, robot, aspect: str, rotation=None, dt: float = 1e-3, seed=None) -> Plan:
    """The joint reference of `path` on `aspect` for the controller's model `robot` (its geometry
    read from its pinocchio model), the PUMA holding `rotation`; seed: the joint values the first
    sample is taken nearest (None: the IGM's own). PlanError where it cannot be done."""
    geom = geometry_of(robot)
    t = np.unique(np.append(np.arange(0.0, path.T_move, dt), path.T_move))
    X, Xd, Xdd = path.sample(t)
    Q = np.zeros((t.size, robot.nq))
    why = _branch(geom, X[-1], rotation, aspect, None)[1]
    if why is not None and why[0] == WORKSPACE:                       # B itself out of reach: say so first
        _refuse(path, geom, rotation, aspect, None, None, t[-1], why)
    prev = None if seed is None else np.asarray(seed, float)
    for i, x in enumerate(X):
        q, why = _branch(geom, x, rotation, aspect, prev)
        if q is None:
            _refuse(path, geom, rotation, aspect, prev, t[i - 1] if i else None, t[i], why)
        Q[i] = prev = q
    QD, QDD = _rates(robot, geom, Q, Xd, Xdd)
    return Plan(path, aspect, rotation, t, X, Xd, Q, QD, QDD)


def _branch(geom, x, rotation, aspect, prev):
    """(q, None) on the aspect's branch nearest prev, or (None, (problem, why)). After the first
    sample the geometry's closed form alone is tried (no FK check of the other solutions: the
    tests check FK(q*) = x* over whole plans); the full IGM says why when that finds nothing."""
    if prev is not None:
        raw, reason = geom.solve(x) if isinstance(geom, Planar2RGeometry) else geom.solve(x, rotation)
        if reason is None:
            best, _ = _nearest([q for q, a in raw if matches(a, aspect)], prev, geom)
            if best is not None:
                return best, None
    res = inverse(geom, x, rotation)
    if res.reason == LIMIT:
        return None, (WORKSPACE, f"{LIMIT} (" + "; ".join(f"{s.aspect}: {s.reason}" for s in res.solutions) + ")")
    if res.reason is not None:
        return None, (WORKSPACE, res.reason + _distance(geom, x))
    mine = [s.q for s in res.usable() if matches(s.aspect, aspect)]
    if not mine:
        others = sorted({s.aspect for s in res.usable()})
        own = [f"{s.aspect}: {s.reason}" for s in res.solutions if matches(s.aspect, aspect)]
        return None, (ASPECT, f"the aspect {aspect!r} has no solution here ({'; '.join(own) or 'none'}); "
                              f"only {', '.join(repr(a) for a in others)} reach it")
    if prev is None:
        return mine[0], None
    best, passed = _nearest(mine, prev, geom)
    if best is None:
        return None, (WORKSPACE, f"beyond a joint limit: the branch {aspect!r} would take {passed}")
    return best, None


def _nearest(candidates, prev, geom):
    """(the candidate nearest prev once each angle is moved by 2πk nearest prev's, None), or (None,
    the first joint that would pass its limit) when every candidate must wrap to stay within."""
    best, passed = None, None
    for q in candidates:
        near, beyond = _near(q, prev, geom.lower, geom.upper)
        if beyond is None and (best is None or np.max(np.abs(near - prev)) < np.max(np.abs(best - prev))):
            best = near
        passed = passed or beyond
    return best, passed


def _distance(geom, x) -> str:
    """For the planar arm: how far the point is from the shoulder, against the annulus."""
    if not isinstance(geom, Planar2RGeometry):
        return ""
    u, v, off = geom.plane_coordinates(x)
    inner, outer = geom.radii()
    return (f" ({math.hypot(u, v):.4g} m from the shoulder, {abs(off):.3g} m off the plane; "
            f"the arm reaches {inner:.4g} … {outer:.4g} m)")


def _near(q, prev, lower, upper):
    """q with each angle moved by 2πk nearest prev; (q, None), or (None, the joint and value) when
    the nearest lies beyond that joint's limit (the branch cannot go on without wrapping)."""
    k = np.round((prev - q) / (2 * math.pi))
    near = q + 2 * math.pi * k
    bad = np.flatnonzero((near < lower - 1e-9) | (near > upper + 1e-9))
    if bad.size:
        j = int(bad[0])
        return None, past_limit(j, near[j], lower[j], upper[j])
    return near, None


def _refuse(path, geom, rotation, aspect, prev, t_ok, t_bad, why):
    """Bisect between the last good time and the first bad one, then raise PlanError."""
    if t_ok is not None:
        for _ in range(60):
            if t_bad - t_ok <= 1e-9:
                break
            mid = 0.5 * (t_ok + t_bad)
            q, w = _branch(geom, path.sample([mid])[0][0], rotation, aspect, prev)
            if q is None:
                t_bad, why = mid, w
            else:
                t_ok = mid
    problem, reason = why
    s = path.s_of(t_bad)
    point = path.sample([t_bad])[0][0]
    xyz = "(" + ", ".join(f"{v:.4f}" for v in point) + ") m"
    end = "A" if s <= 0 else "B" if s >= 1 - 1e-9 else None
    where = f"at s = {s:.4f} of the {path.kind} (t = {t_bad:.4f} s, x = {xyz})"
    if problem == WORKSPACE:
        head = (f"{end} = {xyz} is out of the arm's reach" if end else
                f"the {path.kind} from A to B leaves the workspace {where}")
    elif end == "A":
        head = f"A = {xyz} cannot be reached in the aspect {aspect!r}"
    else:
        head = (f"BEGIN and END are in different aspects: the IGM branch {aspect!r} from A ends "
                + (f"at B = {xyz}" if end else where) + ", and no branch of the IGM joins A to B")
    raise PlanError(f"{head}: {reason}", problem, s, t_bad, point)


def _rates(robot, geom, Q, Xd, Xdd):
    """q̇* = J⁻¹ ẋ*, q̈* = J⁻¹ (ẍ* − J̇ q̇*), task rows (PUMA: ω* = ω̇* = 0), least squares where J
    is singular."""
    model, data = robot.model, robot.model.createData()
    fid = model.getFrameId(robot.ee_frame)
    n = robot.nq
    QD, QDD = np.zeros_like(Q), np.zeros_like(Q)
    pad = np.zeros(3)
    for i, q in enumerate(Q):
        J = geom.task_jacobian(pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED))
        v = geom.task_jacobian(np.concatenate([Xd[i], pad])[:, None])[:, 0]
        QD[i] = np.linalg.lstsq(J, v, rcond=None)[0]
        pin.forwardKinematics(model, data, q, QD[i], np.zeros(n))
        a = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).vector
        b = geom.task_jacobian(np.concatenate([Xdd[i], pad])[:, None] - a[:, None])[:, 0]
        QDD[i] = np.linalg.lstsq(J, b, rcond=None)[0]
    return QD, QDD
