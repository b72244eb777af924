"""Exactly ``n`` points along curves, spaced at least as wide as farthest-point sampling.

:func:`best_on_curves` packs points every ``s`` of arc length (longest curve first),
dropping those closer than ``0.9 s`` to a point already placed, so double strokes,
hatching and detail smaller than the spacing do not crowd, and refills the holes left;
``s`` is bisected so that exactly ``n`` fit. When greedy farthest-point sampling (FPS,
:mod:`showc.shapes.fps`) of the same curves spaces them wider, FPS polished by
relaxation along the curves is used instead. No point is pinned to a corner or an end
the spacing cannot afford. Costs grow with the candidates (``CANDIDATES_PER_POINT * n``,
at most ``MAX_CANDIDATES``) and the curves' vertices, nothing else.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from showc.shapes.fps import farthest_point_indices
from showc.shapes.polyline import Polyline, curve_length, curve_projector, resample
from showc.shapes.quality import nn_distances
from showc.shapes.relax import relax, relax_along

CANDIDATES_PER_POINT = 24


MAX_CANDIDATES = 600_000


def _budget(n: int) -> int:
    return int(min(CANDIDATES_PER_POINT * n + 400, MAX_CANDIDATES))


def _start(cand: np.ndarray) -> int:
    """A deterministic extremal start: the candidate farthest from the centroid."""
    return int(np.argmax(np.linalg.norm(cand - cand.mean(axis=0), axis=1)))


def best_fps(cand: np.ndarray, n: int) -> np.ndarray:
    """FPS pick (n, D) of ``cand`` (M, D); for small ``n``, whose spacing depends most on
    the first pick, the best of several extremal starts."""
    from showc.shapes.quality import min_spacing

    starts = [_start(cand)]
    if n <= 200:
        starts += [0, *np.argmin(cand, axis=0).tolist(), *np.argmax(cand, axis=0).tolist()]
    best, score = None, -1.0
    for s in dict.fromkeys(int(i) for i in starts):
        p = cand[farthest_point_indices(cand, n, s)]
        sc = float(min_spacing(p))
        if sc > score:
            best, score = p, sc
    return best


def curve_step(lines: list[Polyline], n: int) -> float:
    """Candidate step along ``lines`` for ``n`` points: ``total / budget``, finer where
    the curves pack an area densely (hatching: the spacing is then bounded by the area,
    not the length), never more than ``MAX_CANDIDATES`` candidates."""
    total = sum(curve_length(ln) for ln in lines)
    pts = np.vstack([ln.points for ln in lines])
    span = np.ptp(pts, axis=0)
    dim = pts.shape[1]
    # the widest spacing n points can have in the curves' bounding box (a hexagonal or
    # cubic packing of it)
    box = float(np.prod(np.maximum(span, float(span.max()) * 1e-6)))
    s_box = (box / n) ** (1.0 / dim) * 1.2
    return max(min(total / _budget(n), s_box / 8.0), total / MAX_CANDIDATES)


def curve_candidates(lines: list[Polyline], n: int) -> np.ndarray:
    """Points (M, D) every ``total / budget`` along ``lines`` (their vertices included
    only when there are few enough)."""
    total = sum(curve_length(ln) for ln in lines)
    if total <= 0:
        raise ValueError("curves have zero length")
    step = curve_step(lines, n)
    out = []
    for ln in lines:
        q = resample(ln.points, ln.closed, step)
        out.append(q)
    c = np.vstack(out)
    if len(c) > 2 * MAX_CANDIDATES:  # many vertices: keep an even subset
        c = c[np.linspace(0, len(c) - 1, 2 * MAX_CANDIDATES).astype(np.int64)]
    return c


def _polish(
    pts: np.ndarray,
    project: Callable[[np.ndarray], np.ndarray],
    tangent: Callable[[np.ndarray, np.ndarray], np.ndarray] | None,
    iterations: int,
) -> np.ndarray:
    if iterations <= 0 or len(pts) < 3:
        return pts
    nn = nn_distances(pts)
    spacing = float(nn.mean())
    if not spacing > 0:
        return pts
    pts = relax(pts, project, spacing, iterations=iterations, target=1.0, tangent=tangent)
    nn = nn_distances(pts)
    return relax(
        pts, project, float(nn.mean()), iterations=iterations // 2, target=0.9, tangent=tangent
    )


def spread_on_curves(lines: list[Polyline], n: int, *, iterations: int = 40) -> np.ndarray:
    """Exactly ``n`` points (n, D) along ``lines``, spaced at least as far apart as
    farthest-point sampling of the curves."""
    cand = curve_candidates(lines, n)
    if len(cand) < n:
        raise ValueError("not enough candidate points")
    pts = best_fps(cand, n)
    project, tangent = curve_projector(lines, curve_step(lines, n))
    if iterations <= 0 or n < 3:
        return pts
    dim = pts.shape[1]

    def direction(p: np.ndarray) -> np.ndarray:
        e = np.eye(dim)[None, :, :].repeat(len(p), axis=0)
        # tangent() keeps the along-curve part of a move: apply it to a unit basis vector
        # and keep the longest image, normalised (the curve's unit tangent up to sign)
        best = np.zeros_like(p)
        for a in range(dim):
            v = tangent(p, e[:, a, :])
            longer = np.linalg.norm(v, axis=1) > np.linalg.norm(best, axis=1)
            best[longer] = v[longer]
        return best / np.maximum(np.linalg.norm(best, axis=1, keepdims=True), 1e-300)

    spacing = float(nn_distances(pts).mean())
    return relax_along(pts, project, direction, spacing, iterations=iterations)


def _greedy_keep(points: np.ndarray, radius: float) -> np.ndarray:
    """Greedy packing in index order: a point is kept unless an earlier kept point lies
    closer than ``radius``. Returns the kept mask (M,).

    Points sharing a grid cell of diagonal ``radius`` with an earlier point are dropped
    first (they would conflict), so every survivor has a bounded number of conflicts
    and the pair query stays linear in M however the points cluster. Python work only
    on the points that have a conflict."""
    from scipy.spatial import cKDTree

    m = len(points)
    kept = np.zeros(m, dtype=bool)
    if m < 2:
        kept[:] = True
        return kept
    cell = radius / (np.sqrt(points.shape[1]) * 1.0001)
    q = np.floor((points - points.min(axis=0)) / cell).astype(np.int64)
    _, first = np.unique(q, axis=0, return_index=True)
    first = np.sort(first)
    sub = points[first]
    pairs = cKDTree(sub).query_pairs(radius, output_type="ndarray")
    if len(pairs) == 0:
        kept[first] = True
        return kept
    pairs = np.sort(pairs, axis=1)
    order = np.argsort(pairs[:, 0], kind="stable")
    a, b = pairs[order, 0], pairs[order, 1]
    starts = np.searchsorted(a, np.arange(len(sub) + 1))
    removed = np.zeros(len(sub), dtype=bool)
    for i in np.unique(a):
        if removed[i]:
            continue
        removed[b[starts[i] : starts[i + 1]]] = True
    kept[first[~removed]] = True
    return kept


def _arc_points(lines: list[tuple[np.ndarray, np.ndarray, bool]], s: float) -> np.ndarray:
    """Points every ~``s`` of arc length on each (points, cum, closed) curve, longest
    curve first; a curve shorter than ``s`` gets its middle point (or none if closed and
    under half a spacing)."""
    out = []
    for p, cum, closed in lines:
        length = float(cum[-1])
        if closed:
            k = int(np.floor(length / s + 0.5))
            if k == 0:
                continue
            t = np.arange(k) * (length / k)
        else:
            k = int(np.floor(length / s + 1e-9))
            t = np.linspace(0.0, length, k + 1) if k >= 1 else np.array([length / 2.0])
        out.append(np.column_stack([np.interp(t, cum, p[:, c]) for c in range(p.shape[1])]))
    return np.vstack(out) if out else np.zeros((0, lines[0][0].shape[1]))


def _packing(
    arcs: list[tuple[np.ndarray, np.ndarray, bool]],
    dense: np.ndarray,
    step: float,
    s: float,
    beta: float,
) -> np.ndarray:
    from scipy.spatial import cKDTree

    first = _arc_points(arcs, s)
    first = first[_greedy_keep(first, beta * s)]
    # hole filling looks at the dense sampling thinned to ~s/4 apart along the curves,
    # so that each candidate has a bounded number of conflicts
    free = dense[:: max(1, int(0.25 * s / step))]
    if len(first):
        gap, _ = cKDTree(first).query(free)
        free = free[gap >= beta * s]
    if len(free):
        free = free[_greedy_keep(free, beta * s)]
        first = np.vstack([first, free])
    return first


def pack_on_curves(lines: list[Polyline], n: int, *, beta: float = 0.9) -> np.ndarray | None:
    """Exactly ``n`` points (n, D) along ``lines``, or None when no packing fits.

    Points every ``s`` of arc length along each curve (longest first), dropping any that
    come closer than ``beta * s`` to a point already placed (double strokes, hatching,
    details smaller than ``s``), then filling the holes left with points of a dense
    sampling ``beta * s`` clear of all others. ``s`` is the largest spacing that still
    gives ``n`` points; the surplus is removed where points are closest.
    """
    from scipy.spatial import cKDTree

    from showc.shapes.polyline import clean, cumlen, turn_angles

    arcs = []
    for ln in lines:
        p = clean(ln.points, ln.closed)
        if len(p) < 2:
            continue
        closed = ln.closed and len(p) >= 3
        if closed:
            # start at the sharpest corner, so that a corner gets a point
            first = int(np.argmax(turn_angles(p, True)))
            p = np.roll(p, -first, axis=0)
            p = np.vstack([p, p[:1]])
        arcs.append((p, cumlen(p), closed))
    if not arcs:
        return None
    arcs.sort(key=lambda a: -float(a[1][-1]))
    total = sum(float(a[1][-1]) for a in arcs)
    dense = curve_candidates(lines, n)
    step = curve_step(lines, n)
    lo, hi = total / (4.0 * n + 8.0), 2.0 * total / max(n - 1, 1) + 1e-300
    best = None
    if len(_packing(arcs, dense, step, lo, beta)) < n:
        return None
    for _ in range(22):
        mid = np.sqrt(lo * hi)
        got = _packing(arcs, dense, step, mid, beta)
        if len(got) >= n:
            lo, best = mid, got
        else:
            hi = mid
        if hi / lo < 1.003:
            break
    if best is None:
        best = _packing(arcs, dense, step, lo, beta)
    pts = best
    while len(pts) > n:
        d, j = cKDTree(pts).query(pts, k=2)
        excess = len(pts) - n
        # drop the closer point of the closest pairs, one per pair
        order = np.argsort(d[:, 1], kind="stable")
        drop = np.zeros(len(pts), dtype=bool)
        taken = np.zeros(len(pts), dtype=bool)
        for i in order:
            if excess == 0:
                break
            if taken[i] or taken[j[i, 1]]:
                continue
            drop[i] = True
            taken[i] = taken[j[i, 1]] = True
            excess -= 1
            if d[i, 1] > 1.5 * d[order[0], 1]:
                break
        pts = pts[~drop]
    return pts


def best_on_curves(lines: list[Polyline], n: int) -> np.ndarray:
    """Exactly ``n`` points (n, D) on ``lines``: the arc-length packing
    (:func:`pack_on_curves`) unless farthest-point sampling of the same curves spaces
    them wider, then farthest-point sampling polished by relaxation
    (:func:`spread_on_curves`)."""
    from showc.shapes.quality import min_spacing

    cand = curve_candidates(lines, n)
    if len(cand) < n:
        raise ValueError("not enough candidate points")
    if n < 3:
        return best_fps(cand, n)
    fps_min = float(min_spacing(best_fps(cand, n)))
    packed = pack_on_curves(lines, n)
    if packed is not None and len(packed) == n and float(min_spacing(packed)) >= fps_min:
        return packed
    return spread_on_curves(lines, n)
