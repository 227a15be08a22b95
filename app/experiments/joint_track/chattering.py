"""What a run's command and error did, for any law, and the sliding surface of a sliding-mode run
(course I.4.3: choosing the surface, reaching it, chattering).

control_metrics: the command u at the control samples (N·m in torque mode, V in voltage mode),
  sign_changes — how often per second each joint's command turns back (its increments change
  sign): a smooth law turns a few times per move, sign(s) nearly at every sample;
  control_tv — the total variation Σ|Δu| per second of each joint's command.
error_envelope: for each whole second of the run, the largest |e| of each joint.
sliding_metrics: s = ė + Λe per joint along the run, the layer's bound φ/Λ on |e|, when the run
  reached the layer |s| ≤ φ for good, the largest |e| after that, and the switching gain the
  reaching condition ½ d(s²)/dt ≤ −η|s| needs against what the model missed along this run:
  K_needed,k = max |Δ_k| + η max d_kk, with Δ = [D q̈_r + C q̇_r + g + B q̇_r](arm) − (model)
  at the run's states, plus the Coulomb friction's largest value (no model here has it).
"""
from __future__ import annotations

import numpy as np

from app.control.multivariable import RigidModel


def control_samples(res, exp) -> tuple[np.ndarray, float]:
    """(u at every control sample, the seconds they span)."""
    m = max(1, round(exp.period / exp.dt))
    u = res.u[::m]
    return u, max(float(res.t[-1] - res.t[0]), exp.period)


def control_metrics(res, exp) -> dict:
    u, T = control_samples(res, exp)
    du = np.diff(u, axis=0)
    tiny = 1e-9 * (1.0 + np.max(np.abs(u), axis=0))
    turns = []
    for k in range(u.shape[1]):
        steps = du[:, k][np.abs(du[:, k]) > tiny[k]]
        turns.append(int(np.sum(np.diff(np.sign(steps)) != 0)) if steps.size > 1 else 0)
    return {"sign_changes": (np.array(turns) / T).tolist(),
            "control_tv": (np.sum(np.abs(du), axis=0) / T).tolist()}


def error_envelope(res) -> list[list[float]]:
    """[[max |e| of each joint over second 0–1], [1–2], …]; a last partial second counts too."""
    t, e = res.t, np.abs(res.error)
    seconds = np.floor(t + 1e-9).astype(int)
    out = []
    for k in range(int(seconds[-1]) + 1):
        rows = seconds == k
        if k == seconds[-1] and k > 0 and rows.sum() < 2:   # the single sample at a whole end time
            out[-1] = np.maximum(out[-1], e[rows].max(axis=0)).tolist()
            continue
        out.append(e[rows].max(axis=0).tolist())
    return out


def surface(res, reference, lam) -> np.ndarray:
    """s = ė + Λe at every step of the run, e = q* − q (rad/s)."""
    _, qd_ref, _ = reference.sample_many(res.t)
    return (qd_ref - res.qd) + np.asarray(lam) * res.error


def reach_index(s: np.ndarray, phi: np.ndarray) -> list[int | None]:
    """Per joint, the first step from which |s| ≤ φ (1 % slack for the sampling) holds to the end."""
    out = []
    for k in range(s.shape[1]):
        if phi[k] <= 0:
            out.append(None)
            continue
        outside = np.flatnonzero(np.abs(s[:, k]) > 1.01 * phi[k])
        i = 0 if outside.size == 0 else int(outside[-1]) + 1
        out.append(i if i < len(s) else None)
    return out


def model_error(exp, res, reference, arm: RigidModel, own: RigidModel, plant, every: int = 5) -> np.ndarray:
    """max over the run (every `every`-th step) of |Δ_k|, N·m, Δ as in the module docstring (arm:
    the simulated robot `plant` as a RigidModel, own: the controller's model)."""
    lam = np.asarray(exp.lam, float)
    _, qd_ref, qdd_ref = reference.sample_many(res.t)
    worst = np.zeros(plant.nq)
    for i in range(0, len(res.t), every):
        q, qd = res.q[i], res.qd[i]
        qd_r = qd_ref[i] + lam * (res.q_ref[i] - q)
        qdd_r = qdd_ref[i] + lam * (qd_ref[i] - qd)
        worst = np.maximum(worst, np.abs(arm.reference_torque(q, qd, qd_r, qdd_r)
                                         - own.reference_torque(q, qd, qd_r, qdd_r)))
    coulomb = exp.coulomb * np.array([max(abs(c) for c in a.link_coulomb) for a in plant.actuators])
    return worst + coulomb


def sliding_metrics(exp, res, reference, plant, model) -> dict:
    lam, phi = np.asarray(exp.lam, float), np.asarray(exp.phi, float)
    s = surface(res, reference, lam)
    reach = reach_index(s, phi)
    after = [None if i is None else float(np.max(np.abs(res.error[i:, k]))) for k, i in enumerate(reach)]
    arm = RigidModel(plant)
    d_max = np.max([np.diag(arm.mass(q)) for q in res.q[::max(1, len(res.t) // 50)]], axis=0)
    delta = model_error(exp, res, reference, arm, RigidModel(model), plant)
    return {"s_max": np.max(np.abs(s), axis=0).tolist(),
            "layer_bound": (phi / lam).tolist(),
            "reached_at": [None if i is None else float(res.t[i]) for i in reach],
            "error_after_reach": after,
            "model_error": delta.tolist(),
            "K_needed": (delta + exp.eta * d_max).tolist()}
