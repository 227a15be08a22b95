"""Gravity feedforward (course I.3): a link-side torque added to the feedback command."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GravityFeedforward:
    """τ_ff = g(q) from the measured q, or g(q*) from the reference (use_reference=True).

    The reference variant is computed in open loop, so measurement noise does not enter it.
    Link side, N·m (N for prismatic joints); the simulator converts to voltage (v = R r τ / K_m).
    """

    gravity_fn: Callable[[np.ndarray], np.ndarray]
    use_reference: bool = False

    def torque(self, q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        return np.asarray(self.gravity_fn(q_ref if self.use_reference else q), dtype=float)

    def __call__(self, t: float, q: np.ndarray, qd: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
        """The simulator's feedforward signature (t, q, q̇, q*)."""
        return self.torque(q, q_ref)
