"""The dynamic model linear in its parameters, for the adaptive laws of course I.4.4.

The arm with its drives, link side (what app.physics.simulator integrates in torque mode):
    D(q) q̈ + C(q, q̇) q̇ + g(q) + I_a q̈ + F_v q̇ = τ,
I_a = diag(J_m/r²) the reflected rotors (armature), F_v = diag(B_m/r²) their viscous friction.
It is linear in the parameter vector
    π = [π_1 … π_N, I_a1 … I_an, F_v1 … F_vn],
    π_j = [m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]_j
(body j's mass, first moment and inertia about its joint frame, in that frame: pinocchio's
toDynamicParameters), so that
    Y(q, q̇, q̈) π = τ,     Y = [pinocchio's joint-torque regressor | diag(q̈) | diag(q̇)].

Slotine–Li's regressor, Y(q, q̇, q̇_r, q̈_r) π = D q̈_r + C(q, q̇) q̇_r + g + I_a q̈_r + F_v q̇_r,
comes from three calls: h(v) = C(q, v) v is the quadratic form of the symmetric bilinear map
b(v, w) = C(q, v) w = C(q, w) v (Christoffel symbols), so with u = (q̇ + q̇_r)/2, w = (q̇ − q̇_r)/2,
h(u) − h(w) = b(u + w, u − w) = C(q, q̇) q̇_r, and
    Y(q, q̇, q̇_r, q̈_r) = Y(q, u, q̈_r) − Y(q, w, 0) + Y(q, 0, 0).

Not every column is excited: a planar arm's out-of-plane inertias never act, and some columns
are combinations of others (the elbow's mass acts at the shoulder as l₁² m₂ on I_xx1 and l₁ m₂
on m₁c_y1). The base (identifiable) parameters β = E π are found numerically: stack Y at random
states, keep each column, in order, that is not a combination of the columns kept before it
(Gram–Schmidt on the normalised columns), and express the others in the kept ones,
Y_dropped = Y_kept K. Then Y π = Y_kept β with β = π_kept + K π_dropped: the earlier bodies'
parameters absorb the later ones', as in the classical regrouping.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from app.physics.robot import Robot

BODY_PARAMETERS = ("m{j}", "m{j}·cx{j}", "m{j}·cy{j}", "m{j}·cz{j}", "Ixx{j}", "Ixy{j}", "Iyy{j}", "Ixz{j}",
                   "Iyz{j}", "Izz{j}")


def parameter_names(n_bodies: int, n_joints: int, friction: bool = True) -> tuple[str, ...]:
    """'m1', 'm1·cx1', …, 'Izz<N>', then 'Ia1' … (armature) and 'Fv1' … (viscous friction)."""
    names = [p.format(j=j) for j in range(1, n_bodies + 1) for p in BODY_PARAMETERS]
    names += [f"Ia{k}" for k in range(1, n_joints + 1)]
    if friction:
        names += [f"Fv{k}" for k in range(1, n_joints + 1)]
    return tuple(names)


def parameter_vector(robot: Robot, friction: bool = True) -> np.ndarray:
    """π of a robot: its links' dynamic parameters, its rotors' J_m/r² (and B_m/r²)."""
    model = robot.model
    links = [model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)]
    parts = links + [np.array([a.armature for a in robot.actuators])]
    if friction:
        parts.append(np.array([a.link_viscous for a in robot.actuators]))
    return np.concatenate(parts)


class Regressor:
    """Y(q, q̇, q̈) of a robot's kinematics (its inertial values do not enter Y).

    One per law: it keeps its own pinocchio Data. Columns: 10 per body, then one armature
    column per joint, then (friction=True) one viscous-friction column per joint."""

    def __init__(self, robot: Robot, friction: bool = True) -> None:
        self.robot, self.friction = robot, friction
        self._model = robot.model
        self._data = self._model.createData()
        self.n = self._model.nv
        self.n_bodies = self._model.njoints - 1
        self.names = parameter_names(self.n_bodies, self.n, friction)
        self.p = len(self.names)
        self._links = 10 * self.n_bodies
        self._diag = np.arange(self.n)
        # the same kinematics without gravity: Slotine–Li's velocity part alone
        self._model0 = self._model.copy()
        self._model0.gravity.linear = np.zeros(3)
        self._data0 = self._model0.createData()

    def _assemble(self, links: np.ndarray, qdd: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """[links | diag(q̈) | diag(q̇)] without building the diagonal matrices."""
        out = np.zeros((self.n, self.p))
        out[:, :self._links] = links
        k = self._diag
        out[k, self._links + k] = qdd
        if self.friction:
            out[k, self._links + self.n + k] = qd
        return out

    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Y(q, q̇, q̈), shape (n, p): Y π = D q̈ + C q̇ + g + I_a q̈ (+ F_v q̇)."""
        return self._assemble(pin.computeJointTorqueRegressor(self._model, self._data, q, qd, qdd), qdd, qd)

    def slotine_li(self, q: np.ndarray, qd: np.ndarray, qd_r: np.ndarray, qdd_r: np.ndarray) -> np.ndarray:
        """Y(q, q̇, q̇_r, q̈_r): Y π = D q̈_r + C(q, q̇) q̇_r + g + I_a q̈_r (+ F_v q̇_r).

        C(q, a) b is symmetric in a and b, so with u = (q̇ + q̇_r)/2, w = (q̇ − q̇_r)/2,
        C(q, u) u − C(q, w) w = C(q, q̇) q̇_r: the regressor at (u, q̈_r) less the velocity part at w,
        the latter from the model without gravity (two calls)."""
        links = (pin.computeJointTorqueRegressor(self._model, self._data, q, (qd + qd_r) / 2, qdd_r)
                 - pin.computeJointTorqueRegressor(self._model0, self._data0, q, (qd - qd_r) / 2, np.zeros(self.n)))
        return self._assemble(links, qdd_r, qd_r)

    def parameters(self, robot: Robot | None = None) -> np.ndarray:
        """π of `robot` (default: the regressor's own robot) in this regressor's columns."""
        return parameter_vector(self.robot if robot is None else robot, self.friction)


@dataclass(frozen=True, eq=False)
class BaseParameters:
    """The identifiable combinations β = E π of a regressor's columns: Y π = Y[:, columns] β.

    columns: the kept columns of Y (indices, increasing); K: Y[:, dropped] = Y[:, columns] K
    (the other columns, `dropped`, are combinations of the kept ones, or never excited);
    names: each β_i as its sum, e.g. 'Ixx1 + Ia1 + 0.25·m2'."""

    columns: np.ndarray
    dropped: np.ndarray
    K: np.ndarray
    names: tuple[str, ...]

    @property
    def E(self) -> np.ndarray:
        """β = E π, shape (r, p)."""
        p = self.columns.size + self.dropped.size
        E = np.zeros((self.columns.size, p))
        E[:, self.columns] = np.eye(self.columns.size)
        E[:, self.dropped] = self.K
        return E

    def of(self, pi: np.ndarray) -> np.ndarray:
        """β of a full parameter vector π."""
        return pi[self.columns] + self.K @ pi[self.dropped]

    def select(self, Y: np.ndarray) -> np.ndarray:
        """The base regressor Y_b = Y[:, columns] (Y_b β = Y π)."""
        return Y[:, self.columns]


def base_parameters(regressor: Regressor, n_samples: int = 200, seed: int = 0,
                    tol: float = 1e-7) -> BaseParameters:
    """The base parameters of `regressor`, from Y stacked at n_samples random states (q uniform
    within the joint limits, q̇ and q̈ standard normal; fixed seed, so deterministic).

    A column is kept when its part orthogonal to the columns kept before it exceeds tol times
    its norm; the coefficients K are the least-squares fit of the others on the kept ones,
    entries below 1e-9 (relative) set to 0."""
    robot = regressor.robot
    rng = np.random.default_rng(seed)
    lo, hi = robot.q_lower, robot.q_upper
    W = np.vstack([regressor(lo + (hi - lo) * rng.random(regressor.n), rng.standard_normal(regressor.n),
                             rng.standard_normal(regressor.n)) for _ in range(n_samples)])
    basis: list[np.ndarray] = []
    kept = []
    for j in range(W.shape[1]):
        c = W[:, j]
        norm = np.linalg.norm(c)
        if norm == 0:
            continue
        res = c / norm
        for _ in range(2):                       # twice: Gram–Schmidt keeps its orthogonality
            for b in basis:
                res = res - (b @ res) * b
        if np.linalg.norm(res) > tol:
            basis.append(res / np.linalg.norm(res))
            kept.append(j)
    columns = np.array(kept, int)
    dropped = np.setdiff1d(np.arange(W.shape[1]), columns)
    K = np.linalg.lstsq(W[:, columns], W[:, dropped], rcond=None)[0]
    K[np.abs(K) < 1e-9 * max(1.0, np.abs(K).max(initial=0.0))] = 0.0
    names = tuple(_sum_name(regressor.names, i, columns, dropped, K) for i in range(columns.size))
    return BaseParameters(columns, dropped, K, names)


def _sum_name(names: tuple[str, ...], i: int, columns: np.ndarray, dropped: np.ndarray,
              K: np.ndarray) -> str:
    terms = [names[columns[i]]]
    for k, j in enumerate(dropped):
        c = K[i, k]
        if c != 0.0:
            coef = "" if abs(abs(c) - 1) < 1e-9 else f"{abs(c):.4g}·"
            terms.append(f"{'−' if c < 0 else '+'} {coef}{names[j]}")
    return " ".join(terms)
