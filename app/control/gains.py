"""Per-joint parameters: a scalar shared by all joints, or one value per joint."""
from __future__ import annotations

import numpy as np


def gain(name: str, value: float | np.ndarray) -> np.ndarray:
    """A controller parameter as a float array of shape () or (n,)."""
    arr = np.array(value, dtype=float)
    if arr.ndim > 1:
        raise ValueError(f"{name} must be a scalar or a 1-D array (one value per joint), got shape {arr.shape}")
    return arr


def joint_vector(name: str, value: float | np.ndarray, n: int) -> np.ndarray:
    """Broadcast a scalar or an (n,) array to a fresh (n,) array, naming the culprit on mismatch."""
    arr = gain(name, value)
    if arr.ndim == 1 and arr.shape != (n,):
        raise ValueError(f"{name} has {arr.shape[0]} values but the controller drives n = {n} joints")
    return np.broadcast_to(arr, (n,)).copy()


def first(value: np.ndarray) -> float:
    """The value for the first joint: what the single-joint transfer functions use."""
    return float(np.ravel(value)[0])


def reset_first(controller: object) -> RuntimeError:
    return RuntimeError(f"{type(controller).__name__}: call reset(n) before output()")
