"""A robot = a URDF (links: geometry, inertials, limits) + a YAML file (actuators, poses, …).

The files are read and checked in app.physics.robot_file. The pinocchio model holds the links
only (armature = 0): the rotor inertia J_m/r² belongs to the actuators, and the simulator adds it
itself. A Robot is immutable and shared by every session; the pinocchio Data (scratch space) is
per thread, so concurrent calls do not trample each other.

Variants for model mismatch (course I.3–I.4): Robot.variant(payload=…, mass_scale=…) gives the
same robot with a point mass at the end effector and/or every link's mass and inertia scaled, so
that a controller's model and the simulated robot can differ.
"""
from __future__ import annotations

import functools
import threading
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pinocchio as pin
from scipy.optimize import minimize

from app import ROBOTS_DIR
from app.physics.motor import Actuator
from app.physics.robot_file import RobotFileError, Visual, read_robot_file, show_path

__all__ = ["JEffRange", "Robot", "RobotFileError", "Visual", "list_robots", "load_robot"]


@dataclass(frozen=True, eq=False)
class JEffRange:
    """J_eff = J_m + r² d_kk(q) of one joint over the joint-limit box (motor side, kg m²)."""

    mean: float
    worst: float        # the largest J_eff (the slowest, most loaded case)
    min: float
    q_worst: np.ndarray


@dataclass(frozen=True, eq=False)
class Robot:
    name: str
    title: str
    source: Path                      # the YAML file
    urdf_path: Path
    model: pin.Model                  # links only, armature = 0
    actuators: tuple[Actuator, ...]   # one per joint, in model velocity order
    joint_names: tuple[str, ...]
    q_lower: np.ndarray               # rad (m for prismatic joints)
    q_upper: np.ndarray
    poses: dict[str, np.ndarray]
    home: str
    ee_frame: str
    visuals: tuple[Visual, ...] = ()
    provenance: str = ""
    payload: float = 0.0              # kg, a point mass at ee_frame that the file does not have
    mass_scale: float = 1.0           # every link's mass and inertia times this (not the rotors)
    file_model: pin.Model | None = field(default=None, repr=False)  # the links as the file has them
    _local: threading.local = field(default_factory=threading.local, init=False, repr=False)
    _j_eff_cache: dict = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        if self.file_model is None:
            object.__setattr__(self, "file_model", self.model)
        if len(self.actuators) != self.model.nv:
            raise ValueError(f"{self.name}: {len(self.actuators)} actuators "
                             f"for {self.model.nv} joints")
        if not all(isinstance(a, Actuator) for a in self.actuators):
            raise TypeError(f"{self.name}: actuators must be Actuator instances")

    @property
    def nq(self) -> int:
        return self.model.nq

    def q_home(self) -> np.ndarray:
        return self.poses[self.home].copy()

    def __reduce__(self):
        """A robot travels to another process (a simulation worker) as its file, its motors and
        its variant (payload, mass_scale): the receiver loads the file (once: loading is cached),
        puts these motors in and makes the variant again. The pinocchio model and the per-thread
        scratch space are rebuilt there, never pickled."""
        return (_restore, (str(self.source), self.actuators, self.payload, self.mass_scale))

    def variant(self, payload: float = 0.0, mass_scale: float = 1.0) -> Robot:
        """The robot of the file with an extra point mass `payload` (kg) at the end-effector
        frame and every link's mass and inertia multiplied by `mass_scale` (the payload is not
        scaled). Both values are absolute, counted from the file, not from this robot; the motors
        (and so the reflected rotor inertia J_m/r²) stay this robot's. variant() is the file's
        robot. For model mismatch: simulate one, give the controller the other."""
        if not (payload >= 0 and np.isfinite(payload)):
            raise ValueError(f"payload must be a finite mass >= 0 kg, got {payload!r}")
        if not (mass_scale > 0 and np.isfinite(mass_scale)):
            raise ValueError(f"mass_scale must be a finite number > 0, got {mass_scale!r}")
        if payload == self.payload and mass_scale == self.mass_scale:
            return self
        plain = payload == 0 and mass_scale == 1
        model = self.file_model if plain else _varied_model(self.file_model, self.ee_frame,
                                                             float(payload), float(mass_scale))
        return replace(self, model=model, payload=float(payload), mass_scale=float(mass_scale))

    def with_actuators(self, actuators: Sequence[Actuator]) -> Robot:
        """The same links with other motors (e.g. a lesson's slider on r or K_m)."""
        other = replace(self, actuators=tuple(actuators))
        object.__setattr__(other, "_j_eff_cache", self._j_eff_cache)  # same links, same d_kk range
        return other

    # --- dynamics of the links: D(q) q̈ + C(q, q̇) q̇ + g(q) = τ ---------------------------
    def _data(self) -> pin.Data:
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = self.model.createData()
        return data

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        M = pin.crba(self.model, self._data(), _vec(q))
        return np.triu(M) + np.triu(M, 1).T       # C++ fills only the upper triangle

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self._data(), _vec(q)).copy()

    def coriolis(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, q̇) in the Christoffel form (so that Ḋ − 2C is skew-symmetric)."""
        return pin.computeCoriolisMatrix(self.model, self._data(), _vec(q), _vec(v)).copy()

    def nle(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """C(q, q̇) q̇ + g(q)."""
        return pin.nonLinearEffects(self.model, self._data(), _vec(q), _vec(v)).copy()

    def disturbance(self, k: int, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> float:
        """The course's d_k, so that τ_k = d_kk q̈_k + d_k:
        d_k = Σ_{j≠k} d_kj q̈_j + Σ_l c_kl q̇_l + g_k."""
        a = _vec(a)
        D_k = self.mass_matrix(q)[k]
        coupling = D_k @ a - D_k[k] * a[k]
        return float(coupling + self.coriolis(q, v)[k] @ _vec(v) + self.gravity(q)[k])

    def j_eff(self, k: int, q: np.ndarray) -> float:
        """J_eff = J_m + r² d_kk(q), the inertia joint k's motor sees (motor side)."""
        act = self.actuators[k]
        return float(act.Jm + act.r**2 * self.mass_matrix(q)[k, k])

    def j_eff_range(self, k: int, n_samples: int = 256) -> JEffRange:
        """J_eff of joint k over the joint limits of all joints (d_kk depends on the others).

        Deterministic: fixed-seed uniform samples, then the extreme samples refined by a bounded
        local search, so `worst` is the true worst case near the best sample. The search is on
        the links' d_kk alone, cached per (k, n) and shared with every robot made from this one
        by with_actuators (J_eff = J_m + r² d_kk has the same extremes whatever the motor).
        """
        key = (k, n_samples)
        if key not in self._j_eff_cache:
            self._j_eff_cache[key] = self._sample_dkk(k, n_samples)
        d_mean, d_max, d_min, q_worst = self._j_eff_cache[key]
        a = self.actuators[k]
        return JEffRange(mean=a.Jm + a.r**2 * d_mean, worst=a.Jm + a.r**2 * d_max,
                         min=a.Jm + a.r**2 * d_min, q_worst=q_worst)

    def _dkk(self, k: int, q: np.ndarray) -> float:
        return float(self.mass_matrix(q)[k, k])

    def _sample_dkk(self, k: int, n_samples: int) -> tuple[float, float, float, np.ndarray]:
        lo, hi = self.q_lower, self.q_upper
        Q = lo + (hi - lo) * np.random.default_rng(0).random((n_samples, self.nq))
        d = np.array([self._dkk(k, q) for q in Q])
        d_max, q_worst = self._refine(k, 1.0, Q[d.argmax()])
        d_min, _ = self._refine(k, -1.0, Q[d.argmin()])
        # clip: the mean of equal samples (a constant d_kk) may round one ulp past them
        return float(np.clip(d.mean(), d_min, d_max)), d_max, d_min, q_worst

    def _refine(self, k: int, sign: float, q0: np.ndarray) -> tuple[float, np.ndarray]:
        """Local search from q0 for the largest (sign = 1) or smallest (−1) d_kk in the box."""
        res = minimize(lambda q: -sign * self._dkk(k, q), q0, method="L-BFGS-B",
                       bounds=list(zip(self.q_lower, self.q_upper)))
        q = (res.x if sign * self._dkk(k, res.x) > sign * self._dkk(k, q0) else q0).copy()
        q.flags.writeable = False
        return self._dkk(k, q), q

    # --- kinematics --------------------------------------------------------------------------
    def fk(self, q: np.ndarray) -> list[tuple[str, np.ndarray]]:
        """World pose (4x4) of every link that has visuals, in URDF order."""
        data = self._data()
        pin.framesForwardKinematics(self.model, data, _vec(q))
        links = dict.fromkeys(v.link for v in self.visuals)
        return [(name, data.oMf[self.model.getFrameId(name, pin.BODY)].homogeneous)
                for name in links]

    def ee_position(self, q: np.ndarray) -> np.ndarray:
        data = self._data()
        pin.framesForwardKinematics(self.model, data, _vec(q))
        return data.oMf[self.model.getFrameId(self.ee_frame)].translation.copy()

    def ee_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position and 3 x 3 rotation of ee_frame (copies: oMf is a live view)."""
        data = self._data()
        pin.framesForwardKinematics(self.model, data, _vec(q))
        M = data.oMf[self.model.getFrameId(self.ee_frame)]
        return M.translation.copy(), M.rotation.copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """J(q), 6 x n at ee_frame, LOCAL_WORLD_ALIGNED: rows ẋ, ẏ, ż, ω_x, ω_y, ω_z (world axes)."""
        return pin.computeFrameJacobian(self.model, self._data(), _vec(q),
                                        self.model.getFrameId(self.ee_frame),
                                        pin.LOCAL_WORLD_ALIGNED).copy()


def _vec(x: Any) -> np.ndarray:
    return np.asarray(x, dtype=float)


def _varied_model(model: pin.Model, ee_frame: str, payload: float, mass_scale: float) -> pin.Model:
    """A copy of model with every body's inertia scaled, then a point mass at ee_frame."""
    out = model.copy()
    for j in range(1, out.njoints):
        body = out.inertias[j]
        out.inertias[j] = pin.Inertia(mass_scale * body.mass, body.lever.copy(), mass_scale * body.inertia)
    if payload > 0:
        frame = out.frames[out.getFrameId(ee_frame)]
        point = pin.Inertia(payload, frame.placement.translation.copy(), np.zeros((3, 3)))
        out.inertias[frame.parentJoint] = out.inertias[frame.parentJoint] + point
    return out


def _restore(source: str, actuators: tuple[Actuator, ...], payload: float = 0.0,
             mass_scale: float = 1.0) -> Robot:
    base = _load(Path(source))
    robot = base if actuators == base.actuators else base.with_actuators(actuators)
    return robot.variant(payload, mass_scale)


def list_robots() -> list[str]:
    return sorted(p.stem for p in ROBOTS_DIR.glob("*.yaml"))


def load_robot(name_or_path: str | Path) -> Robot:
    """'puma560' -> robots/puma560.yaml; a path to a YAML file works too. Cached (immutable)."""
    text = str(name_or_path)
    if isinstance(name_or_path, str) and "/" not in text and not text.endswith((".yaml", ".yml")):
        path = ROBOTS_DIR / f"{text}.yaml"
        if not path.is_file():
            known = ", ".join(list_robots())
            raise RobotFileError(f"{show_path(path)}: no such robot (known: {known})")
    else:
        path = Path(name_or_path)
    return _load(path.resolve())


@functools.lru_cache(maxsize=None)
def _load(path: Path) -> Robot:
    return Robot(**read_robot_file(path))
