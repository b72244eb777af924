"""Gains of the controller: the communication graph, the Riccati design, resolution.

The communication graph is a directed circulant graph (a directed ring by default)
stored as scipy.sparse matrices, so its Laplacian spectrum is known in closed form (an FFT
of one row) at any N. With pinning gain g on every drone the matrix of the linearised
closed loop is H = L + g I whose eigenvalues are lambda(L) + g, so ``alpha`` (smallest
real part) is exactly g; without a leader (the design's setting) it is the smallest real
part of the non-zero Laplacian eigenvalues.

Gains ``auto``: K = [k1 k2] = B^T P with P the stabilising solution of
A^T P + P A - 2 alpha P B B^T P + Q = 0 (scipy.linalg.solve_continuous_are with
R = 1 / (2 alpha)), hence A^T P + P A - 2 alpha P B B^T P = -Q < 0.

``resolve_gains`` turns a show's ``controller:`` block into ``Gains`` for a plan: derived
``rho_min`` and ``d``, the automatic design, and a planning Finding for every setting
that cannot work. The defaults of ``Gains`` are those of ``ControllerParams``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp

from showc.fly.settings import SimSettings
from showc.model import ControllerParams, Finding, FlightPlan, Limits
from showc.model.spacing import min_spacing

A_DI = np.array([[0.0, 1.0], [0.0, 0.0]])
B_DI = np.array([[0.0], [1.0]])
_DEFAULT = ControllerParams()  # the one source of the default gains (k1, k2, b, delta)


def _number(x: float | None) -> float:
    """A default gain of ``ControllerParams``: a number (only a show chooses ``auto``)."""
    if x is None:
        raise TypeError("ControllerParams' default k1 and k2 must be numbers")
    return x


# --------------------------------------------------------------------------- graph
@dataclass(frozen=True)
class Graph:
    """A directed communication graph on N drones.

    Drone ``dst[e]`` receives from ``src[e]`` with weight ``weight[e]`` (E edges).
    ``adjacency`` (N, N) csr: a_ij > 0 when i receives from j. ``laplacian`` = D - A (csr).
    ``gather`` (N, E) csr sums weighted edge terms into their receiving drone.
    ``eigenvalues`` (N,) complex Laplacian spectrum when known in closed form.
    ``offsets`` is set for circulant graphs, whose edge terms are computed with rolls.
    """

    n: int
    src: np.ndarray
    dst: np.ndarray
    weight: np.ndarray
    adjacency: sp.csr_matrix
    laplacian: sp.csr_matrix
    gather: sp.csr_matrix
    eigenvalues: np.ndarray
    offsets: tuple[int, ...] | None = None  # circulant: i receives from i - o (fast path)
    weight_value: float = 1.0  # the common edge weight of a circulant graph

    @property
    def alpha(self) -> float:
        """Smallest real part of the non-zero Laplacian eigenvalues (0 if there are none)."""
        lam = self.eigenvalues
        nz = lam[np.abs(lam) > 1e-9 * max(1.0, float(np.max(np.abs(lam), initial=0.0)))]
        return float(np.min(nz.real)) if nz.size else 0.0


def circulant_graph(n: int, offsets: tuple[int, ...] = (1,), weight: float = 1.0) -> Graph:
    """Directed circulant graph: drone i receives from (i - o) mod n for each offset o.

    ``offsets=(1,)`` is the directed ring (strongly connected for n >= 2). The Laplacian
    is circulant, so its eigenvalues are sum_o w (1 - exp(-2 pi i k o / n)), k = 0..n-1.
    """
    if n < 1:
        raise ValueError("a graph needs at least one drone")
    offs = sorted({int(o) % n for o in offsets} - {0}) if n > 1 else []
    ids = np.arange(n)
    dst = np.concatenate([ids for _ in offs]) if offs else np.zeros(0, np.int64)
    src = np.concatenate([(ids - o) % n for o in offs]) if offs else np.zeros(0, np.int64)
    w = np.full(dst.shape, float(weight))
    adj = sp.csr_matrix((w, (dst, src)), shape=(n, n))
    deg = np.asarray(adj.sum(axis=1)).ravel()
    lap = (sp.diags(deg) - adj).tocsr()
    gather = sp.csr_matrix((w, (dst, np.arange(dst.size))), shape=(n, max(dst.size, 0)))
    k = np.arange(n)
    lam = np.zeros(n, dtype=complex)
    for o in offs:  # a handful of offsets, vectorised over the n eigenvalues
        lam += weight * (1.0 - np.exp(-2j * np.pi * k * o / n))
    return Graph(
        n,
        src.astype(np.int64),
        dst.astype(np.int64),
        w,
        adj,
        lap,
        gather,
        lam,
        tuple(offs),
        float(weight),
    )


def directed_ring(n: int, weight: float = 1.0) -> Graph:
    """Drone i receives from drone i - 1 (mod n): alpha = w (1 - cos(2 pi / n))."""
    return circulant_graph(n, (1,), weight)


# --------------------------------------------------------------------------- gains
def design_gains(alpha: float, Q: np.ndarray | None = None) -> tuple[float, float, np.ndarray]:
    """k1, k2 and P (2, 2) from A^T P + P A - 2 alpha P B B^T P + Q = 0 (Q = I by default)."""
    if not alpha > 0.0:
        raise ValueError(f"alpha must be positive, got {alpha}")
    Q = np.eye(2) if Q is None else np.asarray(Q, dtype=float)
    P = scipy.linalg.solve_continuous_are(A_DI, B_DI, Q, np.array([[1.0 / (2.0 * alpha)]]))
    P = 0.5 * (P + P.T)
    K = (B_DI.T @ P).ravel()
    return float(K[0]), float(K[1]), P


def riccati_residual(P: np.ndarray, alpha: float) -> np.ndarray:
    """A^T P + P A - 2 alpha P B B^T P (2, 2); negative definite for a valid design."""
    return A_DI.T @ P + P @ A_DI - 2.0 * alpha * P @ B_DI @ B_DI.T @ P


def closed_loop_margin(k1: float, k2: float, eigenvalues: np.ndarray) -> float:
    """Largest real part of the roots of s^2 + lambda k2 s + lambda k1 over ``eigenvalues``.

    These are the poles of the linearised error dynamics, one pair per eigenvalue of the
    coupling matrix (L + g I with a leader). Negative means asymptotically stable.
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    p = lam * k2
    q = lam * k1
    disc = np.sqrt(p * p - 4.0 * q)
    r1 = (-p + disc) / 2.0
    r2 = (-p - disc) / 2.0
    return float(max(np.max(r1.real, initial=-np.inf), np.max(r2.real, initial=-np.inf)))


@dataclass(frozen=True)
class Gains:
    """Resolved controller settings (SI units).

    ``pinning`` is the virtual-leader gain g (0 for the design's leaderless consensus).
    ``sat_position`` (m) / ``sat_velocity`` (m/s) are the norm saturation levels of the
    consensus and pinning error terms (inf: none). ``max_acceleration`` (m/s^2) clips the
    total command (inf: none). Avoidance acts on pairs with rho_min < ... rho < d.
    The defaults of k1, k2, b and delta are ``ControllerParams``'; rho_min = 1 m and
    d = 3 m are the design paper's (a show derives both, ``resolve_gains``).
    """

    k1: float = _number(_DEFAULT.k1)
    k2: float = _number(_DEFAULT.k2)
    b: float = _DEFAULT.b
    rho_min: float = 1.0
    d: float = 3.0
    delta: float = _DEFAULT.delta
    pinning: float = 0.0
    sat_position: float = math.inf
    sat_velocity: float = math.inf
    max_acceleration: float = math.inf
    avoidance: bool = True


# --------------------------------------------------------------------------- resolution
def keyframe_spacings(plan: FlightPlan) -> list[tuple[str, float]]:
    """(label, minimum pairwise distance in m) of every distinct keyframe of ``plan``."""
    out: list[tuple[str, float]] = []
    prev = None
    for k in range(len(plan.times)):
        p = plan.positions[k]
        if prev is not None and np.array_equal(prev, p):
            continue
        prev = p
        out.append((plan.labels[k], min_spacing(p)))
    return out


def resolve_gains(
    plan: FlightPlan,
    limits: Limits,
    params: ControllerParams,
    settings: SimSettings = SimSettings(),  # noqa: B008 (frozen)
    graph: Graph | None = None,
) -> tuple[Gains, list[Finding], dict[str, float]]:
    """Gains for flying ``plan``: defaults derived, settings that cannot work reported.

    ``rho_min`` defaults to ``limits.min_separation``. ``d`` defaults to the midpoint
    between rho_min and spacing / sqrt(2) (the nominal separation the squared-distance
    assignment guarantees during synchronised straight-line transitions), or between
    rho_min and the spacing when that is too tight. A ``d`` set by the show at or above a
    keyframe's spacing would keep drones in a permanent push: reported, and flown with
    the derived ``d``. Auto ``k1``/``k2`` come from the Riccati design for the pinned ring.
    """
    findings: list[Finding] = []
    n = plan.n_drones
    graph = graph or directed_ring(max(n, 1), settings.ring_weight)
    rho_min = float(params.rho_min) if params.rho_min is not None else limits.min_separation
    spacings = keyframe_spacings(plan)
    worst_label, spacing = min(spacings, key=lambda s: s[1]) if spacings else ("", math.inf)
    if math.isinf(spacing):
        d_auto = rho_min * 2.0
    else:
        upper = spacing / math.sqrt(2.0)
        if upper <= rho_min * 1.02:
            upper = spacing
        d_auto = 0.5 * (rho_min + upper) if upper > rho_min else rho_min
    if spacing <= rho_min:
        findings.append(
            Finding(
                check="controller",
                message=(
                    f"{_point_name(worst_label)} has points only {spacing:.2f} m apart, not "
                    f"more than the closest allowed distance {rho_min:.2f} m: the collision "
                    "avoidance is switched off for the whole show"
                ),
                value=spacing,
                limit=rho_min,
                where=worst_label,
                planning=True,
            )
        )
    d = d_auto
    if params.d is not None:
        if params.d <= rho_min:
            findings.append(
                Finding(
                    check="controller",
                    message=(
                        f"controller d = {params.d:g} m (where the avoidance starts) is not "
                        f"above the closest allowed distance {rho_min:g} m: flying with "
                        f"d = {d_auto:.2f} m"
                    ),
                    value=float(params.d),
                    limit=rho_min,
                    planning=True,
                )
            )
        elif params.d >= spacing:
            bad = [lab for lab, s in spacings if s <= params.d]
            findings.append(
                Finding(
                    check="controller",
                    message=(
                        f"controller d = {params.d:g} m (where the avoidance starts) is not "
                        f"below the spacing of {', '.join(repr(b) for b in bad)} (closest "
                        f"points {spacing:.2f} m apart): drones would push each other "
                        f"all the time; flying with d = {d_auto:.2f} m"
                    ),
                    value=float(params.d),
                    limit=spacing,
                    where=worst_label,
                    planning=True,
                )
            )
        else:
            d = float(params.d)
    alpha = settings.pinning + (0.0 if settings.pinning > 0 else graph.alpha)
    riccati = math.nan
    if params.k1 is None or params.k2 is None:
        k1, k2, P = design_gains(alpha)
        auto = 1.0
        # The design's strict inequality A^T P + P A - 2 alpha P B B^T P < 0, checked.
        riccati = float(np.max(np.linalg.eigvalsh(riccati_residual(P, alpha))))
        if not riccati < 0.0:
            findings.append(
                Finding(
                    check="controller",
                    message=(
                        "the automatic gains fail their stability test (Riccati inequality: "
                        f"largest eigenvalue {riccati:.3g}, must be below 0)"
                    ),
                    value=riccati,
                    limit=0.0,
                    planning=True,
                )
            )
    else:
        k1, k2 = float(params.k1), float(params.k2)
        auto = 0.0
    margin = closed_loop_margin(k1, k2, graph.eigenvalues + settings.pinning)
    if margin >= 0.0:
        findings.append(
            Finding(
                check="controller",
                message=(
                    f"gains k1 = {k1:g}, k2 = {k2:g} do not stabilise the formation "
                    f"(closed-loop pole real part {margin:.3g}, must be below 0): use "
                    "k1: auto, k2: auto"
                ),
                value=margin,
                limit=0.0,
                planning=True,
            )
        )
    gains = Gains(
        k1=k1,
        k2=k2,
        b=float(params.b),
        rho_min=rho_min,
        d=d,
        delta=float(params.delta),
        pinning=settings.pinning,
        sat_position=settings.sat_position,
        sat_velocity=settings.sat_velocity,
        max_acceleration=limits.max_acceleration,
        avoidance=d > rho_min,
    )
    info = {
        "alpha": alpha,
        "auto_gains": auto,
        "riccati_max_eigenvalue": riccati,
        "stability_margin": margin,
        "spacing": spacing,
        "d_requested": float(params.d) if params.d is not None else math.nan,
    }
    return gains, findings, info


def _point_name(label: str) -> str:
    """A plan label in plain words: 'the home grid' or "formation 'ring'"."""
    return "the home grid" if label in ("home", "land") else f"formation {label!r}"
