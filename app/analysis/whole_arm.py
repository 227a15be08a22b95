"""The whole arm under PD in torque mode (course I.4.1): where a PD without gravity compensation
comes to rest. With q* constant and τ = K_p (q* − q) − K_d q̇, a rest point has q̇ = 0 and
K_p ε = g(q* − ε), ε = q* − q: the arm sags until the springs K_p hold its weight. Solved by
Newton's method with pinocchio's ∂g/∂q; the error shrinks like 1/K_p. With ĝ(q) added to the
law (and ĝ = g) the rest point is ε = 0; with a ĝ of another robot (the model, while the arm
carries a payload it ignores) the arm rests where K_p ε = g(q* − ε) − ĝ(q* − ε)."""
from __future__ import annotations

import numpy as np
import pinocchio as pin


def pd_rest_error(robot, q_star, Kp, tol: float = 1e-12, iterations: int = 50, compensated=None) -> np.ndarray:
    """ε solving K_p ε = g(q* − ε) − ĝ(q* − ε) for the robot's gravity g (K_p: one gain or one per
    joint, link side, N·m/rad); ĝ is the gravity of `compensated` (the robot whose gravity the law
    adds), none when it is None. ValueError if Newton's method does not converge (K_p too small for
    a unique rest point near q*)."""
    models = [(robot.model, robot.model.createData(), 1.0)]
    if compensated is not None:
        models.append((compensated.model, compensated.model.createData(), -1.0))

    def gravity(q):
        return sum(s * pin.computeGeneralizedGravity(m, d, q) for m, d, s in models)

    def gravity_derivative(q):
        return sum(s * pin.computeGeneralizedGravityDerivatives(m, d, q) for m, d, s in models)

    q_star = np.asarray(q_star, float)
    K = np.diag(np.broadcast_to(np.asarray(Kp, float), q_star.shape))
    eps = np.linalg.solve(K, gravity(q_star))
    for _ in range(iterations):
        q = q_star - eps
        F = K @ eps - gravity(q)
        if np.max(np.abs(F)) < tol:
            return eps
        eps = eps - np.linalg.solve(K + gravity_derivative(q), F)          # ∂F/∂ε = K + ∂(g − ĝ)/∂q
    raise ValueError(f"no rest point found near q* for K_p = {np.diag(K).tolist()} (Newton did not converge)")
