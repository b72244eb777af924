"""Evenly spaced point sets on curves, surfaces, regions and volumes.

Pure functions over numpy arrays; lengths in the caller's units (sampling happens in
the shape's local frame, before placement, and every method here is scale-invariant).

- :func:`sample_curves`: exactly ``n`` points along a network of polylines, by arc
  length, with a point pinned on every open end, junction and sharp corner.
- :func:`lattice_2d` / :func:`lattice_3d`: a hexagonal (2D) or face-centred cubic
  (3D) lattice inside a region, its spacing bisected so that exactly ``n`` points fit.
- :func:`relax`: repulsion between nearest neighbours, each step projected back onto
  the geometry (used for surfaces and as a polish), keeping the best iterate.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree


def nn_distances(points: np.ndarray) -> np.ndarray:
    """Nearest-neighbour distance of each point, (N,) float64 (inf for a single point)."""
    points = np.asarray(points, dtype=float)
    if len(points) < 2:
        return np.full(len(points), np.inf)
    d, _ = cKDTree(points).query(points, k=2)
    return d[:, 1]


def min_spacing(points: np.ndarray) -> float:
    """Minimum pairwise distance of ``points`` (N, D) (inf when N < 2)."""
    d = nn_distances(points)
    return float(d.min()) if len(d) else float("inf")


def evenness(points: np.ndarray) -> float:
    """(minimum nearest-neighbour distance) / (mean nearest-neighbour distance); 1 is perfect."""
    d = nn_distances(points)
    if len(d) < 2 or not np.isfinite(d).all() or d.mean() == 0:
        return 1.0
    return float(d.min() / d.mean())


# ----------------------------------------------------------------------------- curves


@dataclass(frozen=True)
class Polyline:
    """A flattened curve: ``points`` (M, 2|3), ``closed`` (last joins first), ``owner`` id."""

    points: np.ndarray
    closed: bool = False
    owner: int = 0


def _turn_angles(p: np.ndarray, closed: bool) -> np.ndarray:
    """Turning angle (rad) at each vertex of a polyline (0 at open ends)."""
    if closed:
        prev = np.roll(p, 1, axis=0)
        nxt = np.roll(p, -1, axis=0)
    else:
        prev = np.vstack([p[:1], p[:-1]])
        nxt = np.vstack([p[1:], p[-1:]])
    a = p - prev
    b = nxt - p
    na = np.linalg.norm(a, axis=1)
    nb = np.linalg.norm(b, axis=1)
    ok = (na > 0) & (nb > 0)
    cos = np.ones(len(p))
    cos[ok] = np.einsum("ij,ij->i", a[ok], b[ok]) / (na[ok] * nb[ok])
    ang = np.arccos(np.clip(cos, -1.0, 1.0))
    if not closed:
        ang[0] = ang[-1] = 0.0
    return ang


def _clean(p: np.ndarray, closed: bool) -> np.ndarray:
    """Drop repeated vertices (and a closing duplicate of the first vertex)."""
    p = np.asarray(p, dtype=float)
    if len(p) == 0:
        return p
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 0
    p = p[keep]
    if closed and len(p) > 1 and np.array_equal(p[0], p[-1]):
        p = p[:-1]
    return p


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


def curve_length(line: Polyline) -> float:
    """Arc length of a polyline, including the closing segment of a closed one."""
    p = _clean(line.points, line.closed)
    if len(p) < 2:
        return 0.0
    if line.closed:
        p = np.vstack([p, p[:1]])
    return float(_cumlen(p)[-1])


def _cumlen(p: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])


def _pieces(
    lines: list[Polyline], s0: float, corner_angle: float
) -> tuple[list[_Piece], np.ndarray]:
    """Split curves at pins (open ends, junctions, sharp corners no nearer than ~s0/2)."""
    cleaned = []
    for ln in lines:
        p = _clean(ln.points, ln.closed)
        if len(p) >= 2:
            cleaned.append((p, ln.closed and len(p) >= 3))
    # candidate pins: (priority, line index, vertex index)
    cand_xyz, cand_pri, cand_line, cand_vert = [], [], [], []
    for li, (p, closed) in enumerate(cleaned):
        ang = _turn_angles(p, closed) if len(p) >= 3 else np.zeros(len(p))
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
        total = sum(float(_cumlen(p)[-1]) for p, _ in cleaned)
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
                pieces.append(_Piece(q, _cumlen(q), False, False, True))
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
            pieces.append(_Piece(seg, _cumlen(seg), ps, pe, False))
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
        dense = np.vstack([_resample(ln.points, ln.closed, total / (20 * n + 50)) for ln in lines])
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


def curve_projector(
    lines: list[Polyline], step: float
) -> tuple[Callable[[np.ndarray], np.ndarray], Callable[[np.ndarray, np.ndarray], np.ndarray]]:
    """``(project, tangent)`` for the polylines: ``project(points (P, D))`` maps each
    point to the closest point of the curve segments next to its nearest curve vertex
    (so the result lies exactly on a curve); ``tangent(points, moves)`` keeps the moves'
    component along the curve.

    The curves are resampled every ``step`` (original vertices kept).
    """
    dense, tangent_v, has_next = [], [], []
    for ln in lines:
        q = _resample(ln.points, ln.closed, step)
        if len(q) < 2:
            continue
        t = np.gradient(q, axis=0)
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-300)
        nxt = np.ones(len(q), dtype=bool)
        nxt[-1] = False
        dense.append(q)
        tangent_v.append(t)
        has_next.append(nxt)
    d = np.vstack(dense)
    tg = np.vstack(tangent_v)
    nx = np.concatenate(has_next)
    pv = np.concatenate([[False], nx[:-1]])  # vertex i has a segment (i-1, i)
    tree = cKDTree(d)

    def _closest(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        ab = b - a
        t = np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
        return a + np.clip(t, 0.0, 1.0)[:, None] * ab

    def project(p: np.ndarray) -> np.ndarray:
        _, i = tree.query(p)
        c1 = np.where(nx[i][:, None], _closest(p, d[i], d[np.minimum(i + 1, len(d) - 1)]), d[i])
        c0 = np.where(pv[i][:, None], _closest(p, d[np.maximum(i - 1, 0)], d[i]), d[i])
        e1 = np.linalg.norm(p - c1, axis=1)
        e0 = np.linalg.norm(p - c0, axis=1)
        return np.where((e0 < e1)[:, None], c0, c1)

    def tangent(p: np.ndarray, move: np.ndarray) -> np.ndarray:
        _, i = tree.query(p)
        return np.einsum("ij,ij->i", move, tg[i])[:, None] * tg[i]

    return project, tangent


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


def _resample(p: np.ndarray, closed: bool, step: float) -> np.ndarray:
    """Points along a polyline every ``step`` (or closer), including its vertices' span."""
    p = _clean(p, closed)
    if closed and len(p) >= 2:
        p = np.vstack([p, p[:1]])
    if len(p) < 2:
        return p
    cum = _cumlen(p)
    m = max(2, int(np.ceil(cum[-1] / step)) + 1)
    # uniform in arc length, plus every original vertex (so corners are not cut)
    t = np.union1d(np.linspace(0.0, cum[-1], m), cum)
    return np.column_stack([np.interp(t, cum, p[:, c]) for c in range(p.shape[1])])


def nearest_owner(points: np.ndarray, lines: list[Polyline]) -> np.ndarray:
    """``owner`` (n,) of the curve in ``lines`` nearest each point (n, D); ties go to the
    last curve in the list (the topmost in drawing order)."""
    total = sum(curve_length(ln) for ln in lines)
    step = max(total / 200000.0, 1e-12)
    dense, own = [], []
    for order, ln in enumerate(lines):
        q = _resample(ln.points, ln.closed, step)
        dense.append(q)
        own.append(np.full(len(q), order))
    dense_a = np.vstack(dense)
    own_a = np.concatenate(own)
    k = min(8, len(dense_a))
    d, i = cKDTree(dense_a).query(points, k=k)
    d = d.reshape(len(points), k)
    i = i.reshape(len(points), k)
    tie = d <= d[:, :1] + 2 * step
    ranked = np.where(tie, own_a[i], -1)
    best = ranked.max(axis=1)
    return np.array([ln.owner for ln in lines], dtype=np.int64)[best]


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


# ----------------------------------------------------------------------------- lattices


def hex_lattice(
    bounds: tuple[float, float, float, float], a: float, phase: float = 0.0
) -> np.ndarray:
    """Hexagonal lattice of spacing ``a`` covering ``bounds = (xmin, ymin, xmax, ymax)``, (M, 2)."""
    xmin, ymin, xmax, ymax = bounds
    dy = a * np.sqrt(3.0) / 2.0
    cx, cy = (xmin + xmax) / 2.0, (ymin + ymax) / 2.0
    nx = int(np.ceil((xmax - xmin) / (2 * a))) + 2
    ny = int(np.ceil((ymax - ymin) / (2 * dy))) + 2
    i, j = np.meshgrid(np.arange(-nx, nx + 1), np.arange(-ny, ny + 1))
    x = cx + (i + 0.5 * (j % 2) + phase) * a
    y = cy + j * dy
    pts = np.column_stack([x.ravel(), y.ravel()])
    keep = (
        (pts[:, 0] >= xmin - a)
        & (pts[:, 0] <= xmax + a)
        & (pts[:, 1] >= ymin - a)
        & (pts[:, 1] <= ymax + a)
    )
    return pts[keep]


def fcc_lattice(lo: np.ndarray, hi: np.ndarray, a: float) -> np.ndarray:
    """Face-centred cubic lattice with nearest-neighbour distance ``a`` covering [lo, hi], (M, 3)."""
    c = a * np.sqrt(2.0)  # cube edge
    mid = (lo + hi) / 2.0
    half = (hi - lo) / 2.0
    n = np.ceil(half / c).astype(int) + 1
    g = np.stack(np.meshgrid(*[np.arange(-k, k + 1) for k in n], indexing="ij"), axis=-1).reshape(
        -1, 3
    )
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    pts = (g[:, None, :] + basis[None, :, :]).reshape(-1, 3) * c + mid
    keep = np.all((pts >= lo - a) & (pts <= hi + a), axis=1)
    return pts[keep]


def lattice_fit(
    make: Callable[[float], np.ndarray],
    inside: Callable[[np.ndarray], np.ndarray],
    n: int,
    a0: float,
    *,
    boundary_distance: Callable[[np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """The lattice ``make(a)`` restricted to ``inside``, with the largest spacing ``a`` that
    keeps at least ``n`` points, trimmed to exactly ``n``.

    ``make(a)`` returns (M, D) lattice points of spacing ``a``; ``inside(points)`` a boolean
    mask. Extra points are dropped where they matter least: those with the fewest lattice
    neighbours, then nearest the boundary (``boundary_distance``), i.e. along the rim.
    Raises ValueError when no spacing fits ``n`` points (the region is empty).
    """

    def count(a: float) -> tuple[int, np.ndarray]:
        p = make(a)
        p = p[inside(p)]
        return len(p), p

    lo, hi = a0, a0
    c, p = count(lo)
    tries = 0
    while c < n:
        hi = lo
        lo /= 1.5
        c, p = count(lo)
        tries += 1
        if tries > 40 or len(make(lo)) > 50 * n + 10**6:
            raise ValueError("region too small or empty")
    if hi == lo:
        hi = lo * 1.5
        while count(hi)[0] >= n and hi < 1e3 * a0:
            lo, hi = hi, hi * 1.5
    best_a, best_p = lo, p
    for _ in range(24):
        mid = np.sqrt(lo * hi)
        c, q = count(mid)
        if c >= n:
            lo, best_a, best_p = mid, mid, q
        else:
            hi = mid
        if hi / lo < 1.0 + 1e-4:
            break
    excess = len(best_p) - n
    if excess > 0:
        d = cKDTree(best_p).query_ball_point(best_p, r=best_a * 1.01, return_length=True)
        # candidates for removal: the points with the fewest neighbours (on the rim)
        pool = np.argsort(d, kind="stable")[: min(len(best_p), 4 * excess + 64)]
        bd = np.zeros(len(pool))
        if boundary_distance is not None:
            bd = np.asarray(boundary_distance(best_p[pool]), dtype=float)
        order = pool[np.lexsort((bd, d[pool]))]  # fewest neighbours, then nearest the rim
        keep = np.ones(len(best_p), dtype=bool)
        keep[order[:excess]] = False
        best_p = best_p[keep]
    return best_p


# ----------------------------------------------------------------------------- relaxation


def relax(
    points: np.ndarray,
    project: Callable[[np.ndarray], np.ndarray],
    spacing: float,
    *,
    iterations: int = 40,
    target: float = 0.9,
    omega: float = 0.8,
    neighbours: int = 8,
    fixed: np.ndarray | None = None,
    tangent: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    keep_best: bool = True,
) -> np.ndarray:
    """Spread ``points`` (N, D) apart on the geometry; returns the best iterate (N, D).

    Position-based separation: every pair among each point's ``neighbours`` nearest
    that is closer than ``target * spacing`` is pushed apart by half the overlap (a
    Jacobi step scaled by ``omega``), then ``project`` (points (N, D) -> points on the
    geometry) puts them back on the shape. ``spacing`` is the ideal spacing for N
    points (m). ``fixed`` (N,) bool marks points that never move. The iterate with the
    largest minimum nearest-neighbour distance is returned (ties: best evenness).
    """
    p = np.asarray(points, dtype=float).copy()
    n = len(p)
    if n < 3:
        return p
    k = min(neighbours, n - 1)
    want = target * spacing
    best, best_score = p, (-1.0, -1.0)
    ids = np.arange(n)[:, None]
    for it in range(iterations + 1):
        d, j = cKDTree(p).query(p, k=k + 1)
        d, j = d[:, 1:], j[:, 1:]
        # d[:, 0] is each point's nearest-neighbour distance: score this iterate
        if keep_best:
            nn = d[:, 0]
            sc = (round(float(nn.min()), 12), float(nn.min() / nn.mean()) if nn.mean() > 0 else 0.0)
            if sc > best_score:
                best, best_score = p, sc
        over = np.clip(want - d, 0.0, None)
        if it == iterations or not over.any():
            break
        diff = p[:, None, :] - p[j]
        same = d < 1e-9 * spacing
        if same.any():
            # split coincident points along a direction fixed by the pair's ids
            a = np.minimum(ids, j)[same]
            b = np.maximum(ids, j)[same]
            sign = np.where(ids < j, 1.0, -1.0)[same]
            dirs = np.sin(np.outer(a * 12.9898 + b * 78.233, np.arange(1, p.shape[1] + 1)))
            diff[same] = sign[:, None] * dirs
            d = np.where(same, np.linalg.norm(diff, axis=2), d)
        unit = diff / np.maximum(d, 1e-12 * spacing)[..., None]
        move = 0.5 * omega * np.einsum("nk,nkd->nd", over, unit)
        if tangent is not None:
            move = tangent(p, move)
        if fixed is not None:
            move[fixed] = 0.0
        p = project(p + move)
        if fixed is not None:
            p[fixed] = points[fixed]
    return best.copy() if keep_best else p
