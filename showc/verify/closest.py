"""Exact closest approach of pairs of drones moving linearly over an interval (the narrow
phase of ``min_separation``).
"""

from __future__ import annotations

import numpy as np


def closest_approach(
    p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Exact closest approach of two points moving linearly over one interval.

    ``p0, p1`` (..., 3) start/end of the first, ``q0, q1`` of the second (m). Returns
    ``(distance (...,) m, s (...,))`` with ``s`` in [0, 1] the fraction of the interval at
    which the minimum distance is reached (the earliest one when the distance is constant).
    """
    r0 = np.asarray(p0, dtype=np.float64) - np.asarray(q0, dtype=np.float64)
    r1 = np.asarray(p1, dtype=np.float64) - np.asarray(q1, dtype=np.float64)
    return _closest(r0, r1)


def _closest(r0: np.ndarray, r1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance, s) of the segment r0 -> r1 (relative positions, (..., 3)) from the origin."""
    dr = r1 - r0
    a = np.einsum("...i,...i->...", dr, dr)
    b = np.einsum("...i,...i->...", r0, dr)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(a > 0, -b / np.where(a > 0, a, 1), 0)
    s = np.clip(s, 0, 1).astype(r0.dtype, copy=False)
    c = r0 + s[..., None] * dr
    return np.sqrt(np.einsum("...i,...i->...", c, c)), s


def _closest2(r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Squared closest approach per interval of component-major relative positions.

    ``r`` (3, M, F+1): relative position of M pairs at F+1 frames. Returns
    ``(d2 (M, F), s (M, F), q (M, F+1))``: squared minimum distance on each interval's
    segment, the fraction of the interval where it is reached, and the squared relative
    distances at the frames. Rounding makes the computed d2 differ from the exact one of
    these ``r`` by a multiple of the unit roundoff times ``q_k + q_k+1`` (which long
    segments make large), never of the result: ``_SCREEN_SLACK`` eps is such a bound with
    a wide margin. Written as a few in-place passes over contiguous arrays
    (q_k = |r_k|^2, c_k = r_k . r_k+1) because this is the hot loop.
    """
    q = r[0] * r[0]
    q += r[1] * r[1]
    q += r[2] * r[2]
    c = r[0, :, :-1] * r[0, :, 1:]
    c += r[1, :, :-1] * r[1, :, 1:]
    c += r[2, :, :-1] * r[2, :, 1:]
    q0 = q[:, :-1]
    b = c - q0  # r0 . (r1 - r0)
    aa = q0 + q[:, 1:]
    aa -= 2 * c  # |r1 - r0|^2
    np.maximum(aa, np.finfo(r.dtype).tiny, out=aa)
    s = np.negative(b)
    with np.errstate(over="ignore", invalid="ignore"):
        s /= aa
    np.clip(s, 0, 1, out=s)
    aa *= s  # d2 = q0 + s (2 b + s aa)
    aa += b
    aa += b
    aa *= s
    aa += q0
    np.maximum(aa, 0, out=aa)
    return aa, s, q


def _below_interval(r0: np.ndarray, r1: np.ndarray, m: float) -> tuple[np.ndarray, np.ndarray]:
    """Sub-interval [s_in, s_out] of [0, 1] where |r0 + s (r1 - r0)| < m (float64 (M, 3)).

    Only meaningful for segments whose closest approach is below ``m``.
    """
    dr = r1 - r0
    a = np.einsum("ij,ij->i", dr, dr)
    b = np.einsum("ij,ij->i", r0, dr)
    c = np.einsum("ij,ij->i", r0, r0) - m * m
    disc = np.maximum(b * b - a * c, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        sq = np.sqrt(disc)
        lo = np.where(a > 0, (-b - sq) / np.where(a > 0, a, 1), 0.0)
        hi = np.where(a > 0, (-b + sq) / np.where(a > 0, a, 1), 1.0)
    return np.clip(lo, 0, 1), np.clip(hi, 0, 1)


# float32 eps units of (|r_k|^2 + |r_k+1|^2) by which a float32 closest approach may exceed
# the exact one of the same numbers: about 35 from a worst-case error analysis, 2.1 seen
# over 10^7 random long, passing and near-parallel segments.
_SCREEN_SLACK = 64.0
