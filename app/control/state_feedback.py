"""State feedback u = N y* − K x, on the measured state or on a discrete observer's estimate."""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import control as ct
import numpy as np

from .base import Controller
from .gains import first, gain, joint_vector, reset_first
from .state_space import Observer, design_observer, lqr_gains, place_gains, reference_gain

Plant = ct.StateSpace | Sequence[ct.StateSpace]


def _systems(sys: Plant) -> list[ct.StateSpace]:
    """One model shared by every joint, or one model per joint."""
    return [sys] if isinstance(sys, ct.StateSpace) else list(sys)


def _design(sys: Plant, gains: Callable[[ct.StateSpace], np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """K (one row per model) and the reference gain N of each model (a scalar for one model)."""
    systems = _systems(sys)
    K = np.vstack([gains(s) for s in systems])
    N = np.array([reference_gain(s, k) for s, k in zip(systems, K)])
    return K, (N[0] if len(systems) == 1 else N)


def _rows(name: str, value: np.ndarray, nx: int) -> np.ndarray:
    """A per-state gain as an (m, nx) array, m = 1 (shared) or one row per joint."""
    arr = np.atleast_2d(np.array(value, dtype=float))
    if arr.ndim != 2 or arr.shape[1] != nx:
        raise ValueError(f"{name} must have shape ({nx},) or (n, {nx}), got {np.shape(value)}")
    return arr


def _check_rows(name: str, arr: np.ndarray, n: int) -> None:
    if arr.shape[0] not in (1, n):
        raise ValueError(f"{name} has {arr.shape[0]} rows but the controller drives n = {n} joints")


class StateFeedback(Controller):
    """u = N y* − K x with the measured state x = [y, ẏ] of each joint.

    K: shape (2,) shared, or (n, 2); N: scalar or (n,). With gains from place_gains/lqr_gains
    on joint_state_space and N = reference_gain, the step error is zero in steady state.
    """

    def __init__(self, period: float, K: np.ndarray, N: float | np.ndarray) -> None:
        super().__init__(period)
        self.K = _rows("K (the measured state is x = [y, y_dot])", K, 2)
        self.N = gain("N", N)

    @classmethod
    def from_poles(cls, period: float, sys: Plant, poles) -> StateFeedback:
        """Closed-loop poles placed on the 2-state model(s) sys (one shared, or one per joint)."""
        return cls(period, *_design(sys, lambda s: place_gains(s, poles)))

    @classmethod
    def from_lqr(cls, period: float, sys: Plant, Q, R) -> StateFeedback:
        """Continuous-time LQR gains on the 2-state model(s) sys."""
        return cls(period, *_design(sys, lambda s: lqr_gains(s, Q, R)))

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        _check_rows("K", self.K, n)
        joint_vector("N", self.N, n)

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        x = np.stack([np.asarray(y, float), np.asarray(y_dot, float)], axis=-1)
        return self.N * np.asarray(y_ref, float) - (self.K * x).sum(axis=-1)

    def transfer_function(self) -> ct.TransferFunction:
        """C_y(s) = K₁ + K₂ s: the state feedback is a tachometer law with Kp = K₁, Kd = K₂."""
        return ct.tf([self.K[0, 1], self.K[0, 0]], [1.0])

    def reference_transfer_function(self) -> ct.TransferFunction:
        return ct.tf([first(self.N)], [1.0])


class ObserverBasedFeedback(Controller):
    """u = N y* − K x̂ with x̂ from a discrete Luenberger observer fed by y alone.

    x̂ starts from estimate0 when set, else from the first measurement, x̂_0 = Cd⁺ y_0 = (θ_0, 0, …),
    and is advanced in commit() with the applied command. Observers: one shared, or one per joint.
    known_input (with observers that have Ed): w = known_input(y) from the measured y, one value per
    joint (e.g. the gravity load of the measured pose), added to the update as Ed w.
    """

    def __init__(self, period: float, K: np.ndarray, N: float | np.ndarray,
                 observer: Observer | Sequence[Observer],
                 known_input: Callable[[np.ndarray], np.ndarray] | None = None) -> None:
        super().__init__(period)
        observers = [observer] if isinstance(observer, Observer) else list(observer)
        for o in observers:
            if not math.isclose(o.period, self.period, rel_tol=1e-12):
                raise ValueError(f"observer designed for the period {o.period}, controller period is {self.period}")
        self.Ad = np.stack([o.Ad for o in observers])
        self.Bd, self.Cd, self.L = (np.stack([getattr(o, f) for o in observers]) for f in ("Bd", "Cd", "L"))
        if (known_input is None) != any(o.Ed is None for o in observers):
            raise ValueError("a known input needs observers designed with its column E, and such observers need it")
        self.Ed = None if known_input is None else np.stack([o.Ed for o in observers])
        self.known_input = known_input
        self.K = _rows("K", K, self.Ad.shape[-1])
        self.N = gain("N", N)
        self.estimate: np.ndarray | None = None
        # the estimate to start from (n × states), e.g. the observer's own rest under a load it
        # does not model (app.experiments.rest_state); None: from the first measurement
        self.estimate0: np.ndarray | None = None
        self._n: int | None = None
        self._pending: tuple[np.ndarray, np.ndarray] | None = None

    @classmethod
    def from_poles(cls, period: float, sys: Plant, poles, observer_poles) -> ObserverBasedFeedback:
        """Controller and observer poles (both continuous time) on the model(s) sys, any order."""
        K, N = _design(sys, lambda s: place_gains(s, poles))
        return cls(period, K, N, [design_observer(s, period, observer_poles) for s in _systems(sys)])

    def reset(self, n: int, e0: np.ndarray | None = None) -> None:
        _check_rows("K", self.K, n)
        _check_rows("observers", self.Ad, n)
        joint_vector("N", self.N, n)
        if self.estimate0 is not None and np.shape(self.estimate0) != self.Ad.shape[:2]:
            raise ValueError(f"estimate0 must have the shape {self.Ad.shape[:2]} (joints × states), "
                             f"got {np.shape(self.estimate0)}")
        start = None if self.estimate0 is None else np.array(self.estimate0, dtype=float)
        self._n, self.estimate, self._pending = n, start, None

    def output(self, t: float, y_ref: np.ndarray, y_ref_dot: np.ndarray,
               y: np.ndarray, y_dot: np.ndarray) -> np.ndarray:
        if self._n is None:
            raise reset_first(self)
        y = np.asarray(y, float)
        x_hat = self.estimate
        if x_hat is None:
            x_hat = self.Cd * (y / (self.Cd**2).sum(axis=-1))[:, None]
        self._pending = (x_hat, y)
        return self.N * np.asarray(y_ref, float) - (self.K * x_hat).sum(axis=-1)

    def commit(self, u_applied: np.ndarray) -> None:
        if self._pending is None:
            return
        x_hat, y = self._pending
        innovation = y - (self.Cd * x_hat).sum(axis=-1)
        self.estimate = ((self.Ad @ x_hat[..., None])[..., 0]
                         + self.Bd * np.asarray(u_applied, float)[:, None] + self.L * innovation[:, None])
        if self.known_input is not None:
            self.estimate += self.Ed * np.asarray(self.known_input(y), float)[:, None]
        self._pending = None
