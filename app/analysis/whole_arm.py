"""The whole arm under PD in torque mode (course I.4.1): where a PD without gravity compensation
comes to rest. With q* constant and τ = K_p (q* − q) − K_d q̇, a rest point has q̇ = 0 and
K_p ε = g(q* − ε), ε = q* − q: the arm sags until the springs K_p hold its weight. Solved by
Newton's method with pinocchio's ∂g/∂q; the error shrinks like 1/K_p. With ĝ(q) added to the
law (and ĝ = g) the rest point is ε = 0."""
from __future__ import annotations

import numpy as np
import pinocchio as pin


def pd_rest_error(robot, q_star, Kp, tol: float = 1e-12, iterations: int = 50) -> np.ndarray:
    """ε solving K_p ε = g(q* − ε) for the robot's gravity g (K_p: one gain or one per joint, link
    side, N·m/rad). ValueError if Newton's method does not converge (K_p too small for a unique
    rest point near q*)."""
    model, data = robot.model, robot.model.createData()
    q_star = np.asarray(q_star, float)
    K = np.diag(np.broadcast_to(np.asarray(Kp, float), q_star.shape))
    eps = np.linalg.solve(K, pin.computeGeneralizedGravity(model, data, q_star))
    for _ in range(iterations):
        q = q_star - eps
        F = K @ eps - pin.computeGeneralizedGravity(model, data, q)
        if np.max(np.abs(F)) < tol:
            return eps
        dg = pin.computeGeneralizedGravityDerivatives(model, data, q)      # ∂g/∂q at q
        eps = eps - np.linalg.solve(K + dg, F)                             # ∂F/∂ε = K + ∂g/∂q
    raise ValueError(f"no rest point found near q* for K_p = {np.diag(K).tolist()} (Newton did not converge)")
