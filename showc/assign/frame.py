"""The coordinates the solvers work in: validated float64 clouds, centred, and their costs.

Squared-distance costs are translation invariant for square problems (M == N): shifting either
cloud adds the same constant to every perfect matching. Both clouds are centred first, which keeps
the cost values small and well conditioned. For M > N only a common shift is allowed.
"""

from __future__ import annotations

import numpy as np

from showc.model import InputError

#: float64 machine epsilon: the unit of every rounding allowance.
EPS = np.finfo(np.float64).eps


def validate(starts: np.ndarray, goals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """starts (N, 3) and goals (M, 3) in m as float64; ``InputError`` unless finite, M >= N."""
    a = np.asarray(starts, dtype=np.float64)
    g = np.asarray(goals, dtype=np.float64)
    for name, x in (("starts", a), ("goals", g)):
        if x.ndim != 2 or x.shape[1] != 3:
            raise InputError("assign", f"{name} must have shape (N, 3), got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise InputError("assign", f"{name} contain NaN or infinite coordinates")
    if len(g) < len(a):
        raise InputError("assign", f"{len(a)} drones but only {len(g)} goals (need M >= N)")
    return a, g


def centre(a: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centred copies of starts a (N, 3) / goals g (M, 3) and the shift d (3,) removed, in m.

    For M == N both clouds are centred separately (d = mean(starts) - mean(goals)); for M > N a
    common shift is used (d = 0) because a separate one would favour some goal subsets.
    """
    if len(a) == 0:
        return a.copy(), g.copy(), np.zeros(3)
    if len(a) == len(g):
        ma, mg = a.mean(axis=0), g.mean(axis=0)
        return a - ma, g - mg, ma - mg
    mid = 0.5 * (a.mean(axis=0) + g.mean(axis=0))
    return a - mid, g - mid, np.zeros(3)


def pair_cost(a: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Squared distances (K,) between paired rows of a (K, 3) and g (K, 3), m^2."""
    d = a - g
    return np.einsum("ij,ij->i", d, d)


def extent(a: np.ndarray, g: np.ndarray) -> float:
    """``max |a_i|^2 + max |g_j|^2`` (m^2) for a (N, 3), g (M, 3): the scale of every cost and
    potential, from which the rounding allowances are derived."""
    return float(np.max(np.einsum("ij,ij->i", a, a), initial=0.0)) + float(
        np.max(np.einsum("ij,ij->i", g, g), initial=0.0)
    )
