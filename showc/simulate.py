"""Fly a FlightPlan with the switched consensus + avoidance controller.

Every transition gets one shared time-scaling profile (``showc.references``); each drone
tracks its timed straight-line reference through a virtual leader (pinning) while the
consensus term couples the formation errors over a directed ring, and the avoidance term
switches on for pairs nearer than ``d`` (``showc.control``). Integration is exact for a
piecewise-constant command (q += v h + u h^2 / 2, v += u h).

The only Python loop is over time steps. Neighbours come from a Verlet list: pairs within
``d + skin`` found with a cKDTree, rebuilt only when some drone may have moved more than
half the skin since the last build (measured relative to the swarm's common shift, since
distances do not change when everyone translates together, and looking one step ahead),
so every pair that can come nearer than ``d`` during a step is in the list at its start.
A step is split into sub-steps whenever a listed pair could close more than half of its
remaining gap to ``rho_min`` within it, so the integrator does not step through the
barrier singularity; if a pair still reaches ``rho_min`` (or the sub-step cap binds) it
is reported as a ``barrier`` Finding.

Time grid: exported frames at k / export_rate (plus ``land`` when off that grid); steps
of at most ``timestep`` cut so that every frame and keyframe time is a step boundary.
Units: m, s, m/s, m/s^2. Arrays: positions (N, 3), trajectories (T, N, 3).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial import cKDTree

from showc.control import (
    Gains,
    Graph,
    PairState,
    closed_loop_margin,
    control,
    design_gains,
    directed_ring,
    pair_state,
    riccati_residual,
    row_norms2,
)
from showc.references import QUINTIC_PEAK_ACCEL, Profile, ReferenceSettings, plan_references
from showc.show import ControllerParams, Finding, FlightPlan, InputError, Limits


@dataclass(frozen=True)
class Flight:
    """A simulated show.

    ``times`` (T,) float64 s: exported frames 0, 1/export_rate, ..., plus ``land`` when it
    is not on that grid. ``positions`` (T, N, 3) float32 m at those times, the exported precision (straight lines
    in between). ``findings``: infeasible timing, unreached targets, barrier crossings,
    controller settings that cannot work. ``stats``: resolved gains (k1, k2, b, rho_min,
    d, delta, ...) and run figures (steps, substeps, avoidance fractions, min distance).
    """

    times: np.ndarray
    positions: np.ndarray
    findings: tuple[Finding, ...]
    stats: dict[str, float]


@dataclass(frozen=True)
class SimSettings:
    """Simulator settings beyond the show's ``controller:`` block.

    ``pinning`` virtual-leader gain g on every drone (so alpha of L + g I is g);
    ``ring_weight`` a_ij of the directed ring; ``sat_position`` (m) / ``sat_velocity`` (m/s) saturation of the
    error terms; ``skin`` (m) Verlet skin, or, when ``skin_steps`` > 0, chosen at each
    rebuild as ``skin_steps`` steps at the current relative speed, within ``skin_range`` (m)
    (hovering formations then keep a short list and never rebuild; fast transitions
    rebuild about every skin_steps / 2 steps); ``max_substeps`` per step; ``gap_fraction``
    the share of a pair's gap to rho_min it may close in one sub-step.
    """

    pinning: float = 1.0
    ring_weight: float = 1.0
    sat_position: float = 2.0
    sat_velocity: float = 2.0
    skin: float = 2.0
    skin_steps: float = 16.0
    skin_range: tuple[float, float] = (1.0, 3.0)
    max_substeps: int = 64
    gap_fraction: float = 0.5
    reference: ReferenceSettings = field(default_factory=ReferenceSettings)
    # Guards against shows that cannot fit a machine (a typo like land: 1e7 or timestep:
    # 1e-9): refused with a clear message before anything large is allocated. ``max_work``
    # bounds control steps x (drones + STEP_COST_DRONES): 1e9 is a few minutes (50,000 drones
    # fly 10 minutes at 0.05 s, 20,000 drones 27). Positions: 4 GiB is ~9 GB compile peak.
    max_steps: int = 100_000_000
    max_work: float = 1e9
    max_position_bytes: int = 4 << 30  # exported (T, N, 3) float32 positions


# --------------------------------------------------------------------------- time grid
def export_times(land: float, export_rate: float) -> np.ndarray:
    """Frames k / export_rate for k = 0..floor(land * rate), plus ``land`` if off-grid (s)."""
    if not (export_rate > 0 and math.isfinite(export_rate)):
        raise InputError(
            None, f"export_rate must be a positive number of frames per second, got {export_rate}"
        )
    frames = land * export_rate
    if not math.isfinite(frames) or frames > 1e9:
        raise InputError(
            None, f"land = {land:g} s at export_rate {export_rate:g} Hz is too many frames"
        )
    n = int(math.floor(frames + 1e-9))
    t = np.arange(n + 1, dtype=float) / export_rate
    t = t[t <= land + 1e-9]
    t[-1] = min(t[-1], land)
    if land - t[-1] > 1e-9:
        t = np.append(t, land)
    return t


def step_grid(breakpoints: np.ndarray, timestep: float) -> np.ndarray:
    """Step end times (S,) s: each interval between sorted breakpoints cut into equal steps
    no longer than ``timestep``, so every breakpoint is hit exactly."""
    bp = np.unique(np.asarray(breakpoints, dtype=float))
    if bp.size:
        bp = bp[np.concatenate([[True], np.diff(bp) > 1e-9])]
    ends = []
    for a, b in zip(bp[:-1], bp[1:], strict=True):  # loop over intervals (frames), not drones
        n = max(1, math.ceil((b - a) / timestep - 1e-9))
        ends.append(a + (b - a) * np.arange(1, n + 1) / n)
        ends[-1][-1] = b
    return np.concatenate(ends) if ends else np.zeros(0)


# --------------------------------------------------------------------------- spacing, gains
def keyframe_spacings(plan: FlightPlan) -> list[tuple[str, float]]:
    """(label, minimum pairwise distance in m) of every distinct keyframe of ``plan``."""
    out: list[tuple[str, float]] = []
    prev = None
    for k in range(len(plan.times)):
        p = plan.positions[k]
        if prev is not None and np.array_equal(prev, p):
            continue
        prev = p
        if len(p) < 2:
            out.append((plan.labels[k], math.inf))
            continue
        dist, _ = cKDTree(p).query(p, k=2)
        out.append((plan.labels[k], float(np.min(dist[:, 1]))))
    return out


def resolve_gains(
    plan: FlightPlan,
    limits: Limits,
    params: ControllerParams,
    settings: SimSettings = SimSettings(),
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


# --------------------------------------------------------------------------- stepping
def _half_range(v: np.ndarray) -> float:
    """Norm of the per-component half range of rows v (N, 3): every |v_i - c| <= it for
    c the mid-range, hence |v_i - v_j| <= 2 * it (m/s for velocities)."""
    if v.size == 0:
        return 0.0
    # Column by column: numpy's axis-0 reduction of a narrow (N, 3) array is ~8x slower.
    r2 = 0.0
    for c in range(v.shape[1]):  # three components
        col = v[:, c]
        r2 += (0.5 * (float(col.max()) - float(col.min()))) ** 2
    return math.sqrt(r2)


class _Stepper:
    """Mutable integration state for one run (internal; arrays are (N, 3))."""

    def __init__(
        self,
        q: np.ndarray,
        v: np.ndarray,
        graph: Graph,
        gains: Gains,
        skin: float,
        max_substeps: int,
        gap_fraction: float,
        skin_steps: float = 0.0,
        skin_range: tuple[float, float] = (0.5, 3.0),
        h: float = 0.05,
    ) -> None:
        self.q = np.array(q, dtype=float)
        self.v = np.array(v, dtype=float)
        self.n = len(self.q)
        self.graph = graph
        self.gains = gains
        self.skin = skin
        self.max_substeps = max_substeps
        self.gap_fraction = gap_fraction
        self.skin_min, self.skin_max = skin_range
        self.skin_steps = skin_steps
        self.h = h
        self.rebuilds = 0
        self.rebuild_cpu = 0.0
        self.skin_sum = 0.0
        self.pair_count = 0
        self.steps = 0
        self.substeps = 0
        self.active_steps = 0
        self.active_drone_steps = 0
        self.min_distance = math.inf
        self.crossings: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        self.capped: list[float] = []  # step start times where the sub-step cap bound
        self._t = 0.0
        self.a_bound = gains.max_acceleration if math.isfinite(gains.max_acceleration) else 0.0
        self.pairs = (np.zeros(0, np.int64), np.zeros(0, np.int64))
        self._rebuild()
        self.ps = self._pairs_now()

    def set_gains(self, gains: Gains) -> None:
        """Switch gains between steps (same d and rho_min: the neighbour list stays valid)."""
        self.gains = gains
        if math.isfinite(gains.max_acceleration):
            self.a_bound = gains.max_acceleration

    def _rebuild(self) -> None:
        c0 = _time.process_time()
        if self.n < 2 or not self.gains.avoidance:
            pairs = np.zeros((0, 2), dtype=np.int64)
        else:
            if self.skin_steps > 0:  # adaptive: about skin_steps steps at the current speed
                vrel = _half_range(self.v)
                self.skin = min(max(self.skin_steps * vrel * self.h, self.skin_min), self.skin_max)
            tree = cKDTree(self.q, balanced_tree=False, compact_nodes=False)
            pairs = tree.query_pairs(self.gains.d + self.skin, output_type="ndarray")
        self.pairs = (np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1]))
        self.q_build = self.q.copy()
        self.moved_bound = 0.0
        self.rebuilds += 1
        self.skin_sum += self.skin
        self.pair_count += len(pairs)
        self.rebuild_cpu += _time.process_time() - c0

    def _pairs_now(self) -> PairState | None:
        if self.pairs[0].size == 0:
            return None
        ps = pair_state(self.q, self.pairs)
        self.min_distance = min(self.min_distance, float(ps.rho.min()))
        return ps

    def _check_list(self, vrel: float, h: float) -> None:
        """Rebuild the list unless it still holds, at the end of the coming step of h s,
        every pair nearer than d + the pairs' possible closing during that step.

        Distances are translation invariant, so what counts is each drone's displacement
        since the build relative to a common shift c (the mid-range of all displacements):
        |dq_i - dq_j| <= 2 max_i |dq_i - c|. A formation climbing or translating together
        then never triggers a rebuild. The list stays valid while that bound, plus the
        coming step's relative motion (vrel h + a h^2 / 2 per drone), is within half the
        skin; so any pair that can come nearer than d during the step is listed at its
        start, where the sub-step rule sees it. A running bound spares the exact check
        until it could matter."""
        if not self.gains.avoidance or self.n < 2:
            return
        ahead = vrel * h + 0.5 * self.a_bound * h * h
        if self.moved_bound + ahead <= 0.5 * self.skin:
            self.moved_bound += ahead
            return
        dq = self.q - self.q_build
        for c in range(3):  # remove the common shift (mid-range), component by component
            col = dq[:, c]
            col -= 0.5 * (float(col.max()) + float(col.min()))
        moved = math.sqrt(float(np.max(row_norms2(dq))))
        if moved + ahead > 0.5 * self.skin:
            self._rebuild()
            self.ps = self._pairs_now()
            moved = 0.0
        self.moved_bound = moved + ahead

    def _substeps(self, h: float, vrel: float) -> int:
        """Sub-steps so that no listed pair closes more than ``gap_fraction`` of its gap
        to rho_min within one: worst closing = current closing speed + 2 a h (both drones
        accelerating at the bound a toward each other)."""
        ps = self.ps
        if ps is None:
            return 1
        gap = ps.rho - self.gains.rho_min
        grow = 2.0 * self.a_bound * h
        # Cheap screen: no pair closes faster than |v_i - v_j| <= 2 vrel.
        risky = np.flatnonzero(gap * self.gap_fraction < (2.0 * vrel + grow) * h)
        if risky.size == 0:
            return 1
        g = gap[risky]
        if np.any(g <= 0):
            g = np.maximum(g, 1e-9 * self.gains.rho_min)
        i, j = ps.i[risky], ps.j[risky]
        dv = np.take(self.v, i, axis=0) - np.take(self.v, j, axis=0)
        dq = ps.dq[risky]
        closing = -np.einsum("ij,ij->i", dq, dv)
        closing /= np.maximum(ps.rho[risky], 1e-12)
        worst = np.maximum(closing, 0.0) + grow
        need = math.ceil(float(np.max(worst * h / (self.gap_fraction * g))))
        if need > self.max_substeps:
            self.capped.append(self._t)
        return int(min(self.max_substeps, max(1, need)))

    def step(
        self,
        t: float,
        h: float,
        reference: Callable[[float, float], tuple[np.ndarray, np.ndarray, np.ndarray | None]],
    ) -> None:
        """Advance from t by h (s). ``reference(t, h)`` -> r, rv at t and ra over [t, t+h]."""
        self._t = t
        vrel = _half_range(self.v)  # bounds |v_i - c| for a common c: |v_i - v_j| <= 2 vrel
        self._check_list(vrel, h)
        nsub = self._substeps(h, vrel)
        hs = h / nsub
        self.steps += 1
        self.substeps += nsub - 1
        any_active = False
        for m in range(nsub):  # sub-steps of one time step (usually one)
            if m:
                self._check_list(_half_range(self.v), hs)
            r, rv, ra = reference(t, hs)
            u, active = control(self.q, self.v, r, rv, ra, self.graph, self.gains, self.ps)
            if not math.isfinite(self.gains.max_acceleration):
                self.a_bound = math.sqrt(float(np.max(row_norms2(u), initial=0.0)))
            self.q += self.v * hs
            u *= hs
            self.v += u
            u *= 0.5 * hs
            self.q += u
            t += hs
            na = int(np.count_nonzero(active))
            any_active |= na > 0
            self.active_drone_steps += na
            self.ps = self._pairs_now()
            if self.ps is not None:
                hit = self.ps.rho <= self.gains.rho_min
                if np.any(hit):
                    self.crossings.append(
                        (t, self.ps.i[hit].copy(), self.ps.j[hit].copy(), self.ps.rho[hit].copy())
                    )
        self.active_steps += int(any_active)


# --------------------------------------------------------------------------- references
class _PlanReference:
    """r_i(t), r_i'(t), r_i''(t) for a plan: lines with one profile per moving segment."""

    def __init__(self, plan: FlightPlan, profiles: dict[int, Profile]) -> None:
        self.plan = plan
        self.profiles = profiles
        self._k = -1
        self._D: np.ndarray | None = None
        self._zero = np.zeros((plan.n_drones, 3))

    def segment(self, t: float) -> int:
        k = int(np.searchsorted(self.plan.times, t, side="right")) - 1
        return min(max(k, 0), len(self.plan.times) - 2) if len(self.plan.times) > 1 else 0

    def __call__(self, t: float, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        plan = self.plan
        if len(plan.times) < 2:
            return plan.positions[0], self._zero, None
        k = self.segment(t)
        prof = self.profiles.get(k)
        if prof is None:  # hold (or a zero-length segment): sit on the later keyframe
            kk = k if t < plan.times[k + 1] else k + 1
            return plan.positions[kk], self._zero, None
        if k != self._k:
            self._k = k
            self._D = plan.positions[k + 1] - plan.positions[k]
        D = self._D
        assert D is not None
        s, sd, _ = prof.at(t)
        _, _, sdd = prof.at(t + 0.5 * h)
        return plan.positions[k] + D * s, D * sd, D * sdd


def _label(plan: FlightPlan, t: float) -> str:
    k = int(np.searchsorted(plan.times, t, side="left"))
    k = min(max(k, 1), len(plan.times) - 1)
    a, b = plan.labels[k - 1], plan.labels[k]
    return a if a == b else f"{a} -> {b}"


# --------------------------------------------------------------------------- simulate
STEP_COST_DRONES = 500
"""A control step's fixed cost (Python, neighbour bookkeeping) in drones' worth of work:
0.07 ms per step at 10 drones, +0.14 us per drone (README, simulator table)."""


def _check_size(land: float, frames: int, n: int, timestep: float, settings: SimSettings) -> None:
    """InputError, before anything is allocated, when the show costs more than ``settings``
    allow: work = (land / timestep + frames) control steps x (n + STEP_COST_DRONES) above
    ``max_work``, or exported positions (frames x n x 3 float32) above ``max_position_bytes``.
    The message says what to change (timestep, land, export_rate or the fleet)."""
    steps = land / timestep + frames  # every frame is also a step boundary
    work = steps * (n + STEP_COST_DRONES)
    if steps > settings.max_steps or work > settings.max_work:
        room = min(settings.max_work / (n + STEP_COST_DRONES), settings.max_steps) - frames
        need = land / room if room > 0 else math.inf
        fix = (
            f"raise timestep to at least {need:.2g} s, or shorten the show (land)"
            if need <= 0.5  # the show file's largest timestep
            else "shorten the show (land) or fly fewer drones"
            + (", and lower export_rate" if room <= 0 else "")
        )
        raise InputError(
            None,
            f"land = {land:g} s at timestep {timestep:g} s is {steps:,.0f} control steps for "
            f"{n:,} drone{'s' if n != 1 else ''}, over the budget of {settings.max_work:.2g} "
            f"(steps x (drones + {STEP_COST_DRONES}), a few minutes of computing): {fix}",
        )
    need_bytes = frames * n * 3 * 4
    if need_bytes > settings.max_position_bytes:
        raise InputError(
            None,
            f"{frames:,} frames x {n:,} drones needs {need_bytes / 2**30:.1f} GiB of positions "
            f"(at most {settings.max_position_bytes / 2**30:.0f} GiB): shorten the show "
            "(land) or lower export_rate",
        )


def simulate(
    plan: FlightPlan,
    *,
    limits: Limits,
    params: ControllerParams,
    timestep: float,
    export_rate: float,
    progress: Callable[[float], None] | None = None,
    settings: SimSettings = SimSettings(),
) -> Flight:
    """Fly ``plan`` (K keyframes, N drones) and export positions at ``export_rate`` Hz.

    ``timestep`` (s) is the longest control step; steps are cut so that every exported
    frame and keyframe time is hit exactly. ``progress(fraction)`` is called about every
    1 % of steps. Returns a ``Flight`` with positions (T, N, 3) float32 m (the state itself is
    integrated in float64; frames are stored at the precision the MCAP carries).
    """
    if not (timestep > 0 and math.isfinite(timestep)):
        raise InputError(None, f"timestep must be a positive number of seconds, got {timestep}")
    _check_plan(plan)
    wall0 = _time.perf_counter()
    n = plan.n_drones
    land = float(plan.times[-1])
    times = export_times(land, export_rate)
    _check_size(land, len(times), n, timestep, settings)
    graph = directed_ring(max(n, 1), settings.ring_weight)
    gains, findings, info = resolve_gains(plan, limits, params, settings, graph)
    refs, ref_findings = plan_references(plan, limits, settings.reference)
    findings.extend(ref_findings)
    profiles = {r.k: r.profile for r in refs}
    reference = _PlanReference(plan, profiles)
    # An infeasible transition is flown as designed (the verifier flags its speeds and
    # accelerations) rather than clipped into lagging drones that leave their
    # synchronised lines: its acceleration clip is raised above the reference's peak.
    seg_gains: dict[int, Gains] = {}
    for r in refs:
        if not r.feasible:
            x, g = plan.positions[r.k], plan.positions[r.k + 1]
            need = float(np.max(np.linalg.norm(g - x, axis=1))) * QUINTIC_PEAK_ACCEL
            need /= r.profile.duration**2
            seg_gains[r.k] = replace(
                gains, max_acceleration=max(gains.max_acceleration, 1.5 * need)
            )

    positions = np.empty((len(times), n, 3), dtype=np.float32)
    positions[0] = plan.positions[0]
    kf_times = np.asarray(plan.times, dtype=float)
    ends = step_grid(
        np.concatenate([times, kf_times[(kf_times > 0) & (kf_times <= land)]]), timestep
    )
    stepper = _Stepper(
        plan.positions[0],
        np.zeros((n, 3)),
        graph,
        gains,
        settings.skin,
        settings.max_substeps,
        settings.gap_fraction,
        settings.skin_steps,
        settings.skin_range,
        timestep,
    )
    # Frame / keyframe lookup by step index (both are breakpoints of the step grid).
    frame_of = dict(zip(_nearest(ends, times[1:]).tolist(), range(1, len(times)), strict=True))
    arrivals: dict[int, list[int]] = {}
    for k, si in zip(range(1, len(kf_times)), _nearest(ends, kf_times[1:]).tolist(), strict=True):
        arrivals.setdefault(si, []).append(k)
    arrival_findings: list[Finding] = []
    tol = limits.arrival_tolerance
    every = max(1, len(ends) // 100)
    t = 0.0
    loop0 = _time.perf_counter()
    cpu0 = _time.process_time()
    for s_idx, t_end in enumerate(ends):  # the only loop: over time steps
        if seg_gains:
            stepper.set_gains(seg_gains.get(reference.segment(t), gains))
        stepper.step(t, float(t_end) - t, reference)
        t = float(t_end)
        fi = frame_of.get(s_idx)
        if fi is not None:
            positions[fi] = stepper.q
        for k in arrivals.get(s_idx, ()):
            arrival_findings.extend(_arrival(plan, k, stepper.q, tol))
        if progress is not None and (s_idx % every == 0 or s_idx == len(ends) - 1):
            progress((s_idx + 1) / len(ends))
    loop_time = _time.perf_counter() - loop0
    loop_cpu = _time.process_time() - cpu0
    findings.extend(_crossing_findings(plan, stepper.crossings, gains.rho_min))
    if stepper.capped:
        t_cap = stepper.capped
        findings.append(
            Finding(
                check="barrier",
                message=(
                    f"the collision avoidance needed finer integration steps than allowed "
                    f"(more than {settings.max_substeps} per control step) {len(t_cap)} times "
                    f"to keep drones farther apart than {gains.rho_min:g} m (first at "
                    f"t = {t_cap[0]:.2f} s): the flight there is not resolved; give the "
                    "formations more spacing or use a shorter timestep"
                ),
                time=t_cap[0],
                end=t_cap[-1],
                limit=gains.rho_min,
                where=_label(plan, t_cap[0]),
            )
        )
    findings.extend(arrival_findings)
    wall = _time.perf_counter() - wall0
    steps = max(stepper.steps, 1)
    stats: dict[str, float] = {
        "k1": gains.k1,
        "k2": gains.k2,
        "b": gains.b,
        "rho_min": gains.rho_min,
        "d": gains.d,
        "delta": gains.delta,
        "pinning": gains.pinning,
        "ring_weight": settings.ring_weight,
        "sat_position": gains.sat_position,
        "sat_velocity": gains.sat_velocity,
        **info,
        "timestep": float(timestep),
        "steps": float(stepper.steps),
        "substeps": float(stepper.substeps),
        "neighbour_rebuilds": float(stepper.rebuilds),
        "skin": stepper.skin_sum / max(stepper.rebuilds, 1),
        "avoidance_active_fraction": stepper.active_steps / steps,
        "avoidance_drone_fraction": stepper.active_drone_steps
        / ((steps + stepper.substeps) * max(n, 1)),
        "min_distance": stepper.min_distance if math.isfinite(stepper.min_distance) else math.nan,
        "barrier_crossings": float(sum(len(c[1]) for c in stepper.crossings)),
        "substep_cap_hits": float(len(stepper.capped)),
        "nlp_profiles": float(sum(r.profile.kind == "nlp" for r in refs)),
        "wall_time": wall,
        "loop_time": loop_time,
        "loop_cpu_time": loop_cpu,
        "rebuild_cpu_time": stepper.rebuild_cpu,
        "setup_time": loop0 - wall0,
        "mean_pairs": stepper.pair_count / max(stepper.rebuilds, 1),
    }
    return Flight(times=times, positions=positions, findings=tuple(findings), stats=stats)


def _check_plan(plan: FlightPlan) -> None:
    t = np.asarray(plan.times, dtype=float)
    p = np.asarray(plan.positions)
    if t.ndim != 1 or t.size < 1 or p.ndim != 3 or p.shape[0] != t.size or p.shape[2] != 3:
        raise InputError(
            None, f"flight plan needs times (K,) and positions (K, N, 3), got {t.shape}, {p.shape}"
        )
    if t[0] != 0.0 or np.any(np.diff(t) < 0) or not np.all(np.isfinite(t)):
        raise InputError(None, "flight plan times must start at 0 and never decrease")
    if not np.all(np.isfinite(p)):
        raise InputError(None, "flight plan positions must be finite")


def _nearest(grid: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Index of the entry of sorted ``grid`` nearest to each of ``t``."""
    i = np.clip(np.searchsorted(grid, t), 1, max(len(grid) - 1, 1))
    left = grid[i - 1]
    right = grid[np.minimum(i, len(grid) - 1)]
    return np.where(np.abs(t - left) <= np.abs(right - t), i - 1, i)


def _arrival(plan: FlightPlan, k: int, q: np.ndarray, tol: float, cap: int = 10) -> list[Finding]:
    """'arrival' findings for drones farther than ``tol`` from keyframe k at its time."""
    left = np.linalg.norm(q - plan.positions[k], axis=1)
    bad = np.flatnonzero(left > tol)
    if bad.size == 0:
        return []
    t = float(plan.times[k])
    where = plan.labels[k]
    if k > 0 and not np.array_equal(plan.positions[k - 1], plan.positions[k]):
        where = f"{plan.labels[k - 1]} -> {plan.labels[k]}"
    order = bad[np.argsort(-left[bad], kind="stable")]
    out = [
        Finding(
            check="arrival",
            message=(
                f"drone {int(i)} is {left[i]:.2f} m from its target in '{plan.labels[k]}' "
                f"at t = {t:.2f} s (tolerance {tol:g} m)"
            ),
            time=t,
            drones=(int(i),),
            value=float(left[i]),
            limit=tol,
            where=where,
        )
        for i in order[:cap]
    ]
    if order.size > cap:
        rest = order[cap:]
        out.append(
            Finding(
                check="arrival",
                message=(
                    f"{rest.size} more drones miss their targets in '{plan.labels[k]}' at "
                    f"t = {t:.2f} s by up to {left[rest[0]]:.2f} m"
                ),
                time=t,
                drones=tuple(int(i) for i in np.sort(rest)),
                value=float(left[rest[0]]),
                limit=tol,
                where=where,
            )
        )
    return out


def _crossing_findings(plan: FlightPlan, crossings: list, rho_min: float) -> list[Finding]:
    """One 'barrier' finding per plan segment in which some pair reached rho_min."""
    by_where: dict[str, list] = {}
    for t, i, j, rho in crossings:
        by_where.setdefault(_label(plan, t), []).append((t, i, j, rho))
    out = []
    for where, items in by_where.items():
        t0 = items[0][0]
        t1 = items[-1][0]
        ids = np.unique(np.concatenate([np.concatenate([it[1], it[2]]) for it in items]))
        worst = float(min(float(it[3].min()) for it in items))
        out.append(
            Finding(
                check="barrier",
                message=(
                    f"{ids.size} drones came as close as the closest allowed distance "
                    f"{rho_min:g} m in {where} (closest {worst:.3f} m) between t = {t0:.2f} "
                    f"and {t1:.2f} s: the collision avoidance could not keep them apart"
                ),
                time=t0,
                end=t1,
                drones=tuple(int(x) for x in ids),
                value=worst,
                limit=rho_min,
                where=where,
            )
        )
    return out


# --------------------------------------------------------------------------- design setting
@dataclass(frozen=True)
class ConsensusRun:
    """Result of ``simulate_consensus``: ``times`` (S+1,) s, ``positions`` (S+1, N, 3) m,
    ``min_distance`` (S+1,) m (nearest pair at each time; inf for one drone),
    ``formation_error`` (S+1,) m (mean |(q_i - h_i) - mean_j (q_j - h_j)|), run stats."""

    times: np.ndarray
    positions: np.ndarray
    min_distance: np.ndarray
    formation_error: np.ndarray
    stats: dict[str, float]


def simulate_consensus(
    q0: np.ndarray,
    offsets: np.ndarray,
    graph: Graph,
    gains: Gains,
    *,
    duration: float,
    timestep: float,
    v0: np.ndarray | None = None,
    skin: float = 1.0,
) -> ConsensusRun:
    """The design paper's setting: leaderless consensus on constant offsets h (N, 3) from
    q0 (N, 3) (m), with (``gains.avoidance``) or without the switched avoidance term, for
    ``duration`` s in steps of at most ``timestep`` s. Same stepper as ``simulate`` (Verlet
    list, sub-steps); the reported pairwise distances are computed densely (O(N^2) per
    step), so this is for the design's handful of drones, not for shows."""
    n = len(q0)
    v0 = np.zeros((n, 3)) if v0 is None else v0
    h = np.asarray(offsets, dtype=float)
    zero = np.zeros((n, 3))
    stepper = _Stepper(q0, v0, graph, gains, skin, 64, 0.5)
    nsteps = max(1, math.ceil(duration / timestep - 1e-9))
    times = np.arange(nsteps + 1) * (duration / nsteps)
    pos = np.empty((nsteps + 1, n, 3))
    pos[0] = q0
    ref = lambda t, hs: (h, zero, None)  # noqa: E731
    wall = 0.0
    for s in range(nsteps):  # loop over time steps
        w0 = _time.perf_counter()
        stepper.step(float(times[s]), float(times[s + 1] - times[s]), ref)
        wall += _time.perf_counter() - w0
        pos[s + 1] = stepper.q
    md = np.full(nsteps + 1, math.inf)
    if n > 1:
        iu = np.triu_indices(n, 1)
        diff = pos[:, iu[0]] - pos[:, iu[1]]
        md = np.linalg.norm(diff, axis=2).min(axis=1)
    c = pos - h[None]
    err = np.linalg.norm(c - c.mean(axis=1, keepdims=True), axis=2).mean(axis=1)
    stats = {
        "seconds_per_step": wall / nsteps,
        "steps": float(nsteps),
        "substeps": float(stepper.substeps),
        "min_distance": float(md.min()),
    }
    return ConsensusRun(times, pos, md, err, stats)
