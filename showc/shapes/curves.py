"""Exactly ``n`` points spread by arc length along a network of polylines.

A point is pinned on every open end, junction and sharp corner (:func:`sample_curves`);
the rest are spaced evenly between the pins, the spacing bisected so that exactly ``n``
fit, then relaxed along the curves. Scale-invariant; lengths in the caller's units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from showc.shapes.polyline import (
    Polyline,
    clean,
    cumlen,
    curve_length,
    curve_projector,
    resample,
    turn_angles,
)
from showc.shapes.relax import relax


@dataclass(frozen=True)
class _Piece:
    points: np.ndarray  # (M, D) vertices, start to end
    cum: np.ndarray  # (M,) cumulative arc length
    pin_start: bool
    pin_end: bool
    ring: bool  # a closed curve with no pin at all

    @property
    def length(self) -> float:
        return float(self.cum[-1])


def _pieces(
    lines: list[Polyline], s0: float, corner_angle: float
) -> tuple[list[_Piece], np.ndarray]:
    """Split curves at pins (open ends, junctions, sharp corners no nearer than ~s0/2)."""
    cleaned = []
    for ln in lines:
        p = clean(ln.points, ln.closed)
        if len(p) >= 2:
            cleaned.append((p, ln.closed and len(p) >= 3))
    # candidate pins: (priority, line index, vertex index)
    cand_xyz, cand_pri, cand_line, cand_vert = [], [], [], []
    for li, (p, closed) in enumerate(cleaned):
        ang = turn_angles(p, closed) if len(p) >= 3 else np.zeros(len(p))
        idx = np.flatnonzero(ang > corner_angle)
        pri = ang[idx]
        if not closed:
            idx = np.concatenate([[0, len(p) - 1], idx])
            pri = np.concatenate([[10.0, 10.0], pri])
        cand_xyz.append(p[idx])
        cand_pri.append(pri)
        cand_line.append(np.full(len(idx), li))
        cand_vert.append(idx)
    if not cleaned:
        return [], np.zeros((0, 2))
    xyz = np.vstack(cand_xyz)
    pri = np.concatenate(cand_pri)
    line = np.concatenate(cand_line)
    vert = np.concatenate(cand_vert)
    accepted = np.zeros(len(xyz), dtype=bool)
    pin_xyz = []
    if len(xyz):
        # coincident candidates (a curve end shared by others) form one group; a group
        # of three or more curve ends is a junction and ranks above everything
        eps = 1e-9 * max(1.0, float(np.ptp(xyz, axis=0).max()))
        _, group, size = np.unique(
            np.round(xyz / eps).astype(np.int64), axis=0, return_inverse=True, return_counts=True
        )
        group = group.ravel()
        pri = pri + 10.0 * (size[group] >= 3)
        order = np.lexsort((np.arange(len(xyz)), -pri))
        # at most ~2 pins per spacing of curve fit, so only the best few are considered
        total = sum(float(cumlen(p)[-1]) for p, _ in cleaned)
        order = order[: int(4 * total / max(s0, 1e-300)) + 64]
        members: dict[int, list[int]] = {}
        for i in np.flatnonzero(size[group] > 1):
            members.setdefault(int(group[i]), []).append(int(i))
        tree = cKDTree(xyz)
        suppressed = np.zeros(len(xyz), dtype=bool)
        for i in order:
            if suppressed[i]:
                continue
            accepted[i] = True
            pin_xyz.append(xyz[i])
            suppressed[tree.query_ball_point(xyz[i], r=0.55 * s0)] = True
            for j in members.get(int(group[i]), ()):
                accepted[j] = True  # the same point on another curve is this pin too
    pins_by_line: dict[int, list[int]] = {}
    for i in np.flatnonzero(accepted):
        pins_by_line.setdefault(int(line[i]), []).append(int(vert[i]))
    pieces: list[_Piece] = []
    for li, (p, closed) in enumerate(cleaned):
        pv = sorted(set(pins_by_line.get(li, [])))
        if closed:
            if not pv:
                q = np.vstack([p, p[:1]])
                pieces.append(_Piece(q, cumlen(q), False, False, True))
                continue
            q = np.vstack([p[pv[0] :], p[: pv[0] + 1]])
            cuts = [v - pv[0] for v in pv] + [len(p)]
        else:
            q = p
            ends = [0, len(p) - 1]
            cuts = pv
            pin_first, pin_last = 0 in pv, (len(p) - 1) in pv
            cuts = sorted(set(cuts) | set(ends))
        for a, b in zip(cuts[:-1], cuts[1:], strict=False):
            seg = q[a : b + 1]
            if closed:
                ps, pe = True, True
            else:
                ps = a != 0 or pin_first
                pe = b != len(p) - 1 or pin_last
            pieces.append(_Piece(seg, cumlen(seg), ps, pe, False))
    pins = np.array(pin_xyz) if pin_xyz else np.zeros((0, cleaned[0][0].shape[1]))
    return pieces, pins


def _interior_counts(pieces: list[_Piece], s: float) -> np.ndarray:
    lengths = np.array([pc.length for pc in pieces])
    half = np.array([(pc.pin_start + pc.pin_end) / 2.0 for pc in pieces])
    ring = np.array([pc.ring for pc in pieces])
    k = np.rint(lengths / s - half).astype(np.int64)
    k = np.maximum(k, np.where(ring | (half == 0), 1, 0))
    return k


def sample_curves(
    lines: list[Polyline],
    n: int,
    *,
    corner_angle: float = np.radians(40.0),
    iterations: int = 60,
) -> np.ndarray:
    """Exactly ``n`` points (n, D) spread by arc length along ``lines``.

    Pins (open ends, junctions, corners sharper than ``corner_angle``) get a point
    each; the rest are spaced evenly by arc length between them. Then ``iterations``
    steps of repulsion along the curves (pins fixed) open up the points that sit close
    across a sharp tip or between neighbouring curves. Coincident or overlapping curves
    should be merged by the caller (see :func:`nearest_owner` to recover which source
    curve a point lies on). Falls back to farthest-point sampling when ``n`` is smaller
    than the number of pins needed.
    """
    lines = [ln for ln in lines if len(ln.points) >= 1]
    total = sum(curve_length(ln) for ln in lines)
    dim = lines[0].points.shape[1]
    if total <= 0:
        raise ValueError("curves have zero length")
    pts = None
    n_pins = 0
    s0 = total / n
    for _ in range(3):
        pieces, pins = _pieces(lines, s0, corner_angle)
        lengths = np.array([pc.length for pc in pieces])
        base = len(pins) + _interior_counts(pieces, np.inf).sum()
        if base > n:
            break
        # bisection on spacing s: count(s) = pins + sum k_i(s) is non-increasing in s
        lo, hi = total / (4.0 * n + 8.0), 2.0 * total + 1.0
        for _ in range(60):
            mid = np.sqrt(lo * hi)
            if len(pins) + _interior_counts(pieces, mid).sum() >= n:
                lo = mid
            else:
                hi = mid
        k = _interior_counts(pieces, lo)
        half = np.array([(pc.pin_start + pc.pin_end) / 2.0 for pc in pieces])
        minimum = _interior_counts(pieces, np.inf)
        excess = len(pins) + int(k.sum()) - n
        # remove excess points where the spacing after removal stays largest
        while excess > 0:
            can = k > minimum
            after = np.where(can, lengths / np.maximum(k - 1 + half, 1e-12), -np.inf)
            take = np.argsort(-after, kind="stable")[: min(excess, int(can.sum()))]
            k[take] -= 1
            excess -= len(take)
        new_s0 = float(np.median(lengths / np.maximum(k + half, 1e-12)))
        pts = _place_on_pieces(pieces, k, pins)
        n_pins = len(pins)
        if abs(new_s0 - s0) < 0.05 * s0:
            break
        s0 = new_s0
    if pts is None or len(pts) != n:
        dense = np.vstack([resample(ln.points, ln.closed, total / (20 * n + 50)) for ln in lines])
        idx = farthest_point_indices(dense, n)
        pts = dense[idx]
        n_pins = 0
    assert pts.shape == (n, dim)
    if iterations > 0 and n >= 3:
        fixed = np.zeros(n, dtype=bool)
        fixed[:n_pins] = True
        project, tangent = curve_projector(lines, min(total / n / 16.0, total / 2000.0))
        pts = relax(
            pts,
            project,
            total / n,
            tangent=tangent,
            iterations=iterations,
            target=0.95,
            fixed=fixed,
        )
    return pts


def _place_on_pieces(pieces: list[_Piece], k: np.ndarray, pins: np.ndarray) -> np.ndarray:
    out = [pins]
    for pc, kk in zip(pieces, k, strict=True):
        if kk <= 0:
            continue
        pa, pb = pc.pin_start, pc.pin_end
        denom = kk + (pa + pb) / 2.0
        j = np.arange(1, kk + 1, dtype=float)
        t = (j - (1 - pa) / 2.0) * pc.length / denom
        out.append(
            np.column_stack(
                [np.interp(t, pc.cum, pc.points[:, c]) for c in range(pc.points.shape[1])]
            )
        )
    return np.vstack(out)


def farthest_point_indices(candidates: np.ndarray, n: int, start: int = 0) -> np.ndarray:
    """Greedy farthest-point selection of ``n`` rows of ``candidates`` (M, D); O(n M)."""
    m = len(candidates)
    n = min(n, m)
    idx = np.empty(n, dtype=np.int64)
    idx[0] = start
    d = np.linalg.norm(candidates - candidates[start], axis=1)
    for i in range(1, n):
        j = int(np.argmax(d))
        idx[i] = j
        d = np.minimum(d, np.linalg.norm(candidates - candidates[j], axis=1))
    return idx
