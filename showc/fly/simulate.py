"""Fly a FlightPlan with the switched consensus + avoidance controller.

Every transition gets one shared time-scaling profile (``showc.fly.references``); each
drone tracks its timed straight-line reference through a virtual leader (pinning) while
the consensus term couples the formation errors over a directed ring, and the avoidance
term switches on for pairs nearer than ``d`` (``showc.fly.control``, gains from
``showc.fly.gains``). ``showc.fly.stepper`` integrates with Verlet neighbour lists and
barrier-aware sub-steps; the only Python loop here is over time steps.

Time grid: exported frames at k / export_rate (plus ``land`` when off that grid); steps
of at most ``timestep`` cut so that every frame and keyframe time is a step boundary.
What the flight shows is reported as Findings (``showc.fly.findings``); whether the
recorded trajectory meets the limits and the schedule is the verifier's to say.
Units: m, s, m/s, m/s^2. Arrays: positions (N, 3), trajectories (T, N, 3).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from showc.fly.disturbances import Disturbances
from showc.fly.disturbed import DisturbedStepper
from showc.fly.findings import barrier_findings, landing_findings
from showc.fly.gains import Gains, directed_ring, resolve_gains
from showc.fly.profiles import QUINTIC_PEAK_ACCEL
from showc.fly.references import PlanReference, TransitionReference, plan_references
from showc.fly.settings import SimSettings
from showc.fly.stepper import Stepper
from showc.fly.trial import Trial, trial_of
from showc.model import ControllerParams, Finding, FlightPlan, InputError, Limits
from showc.model.budget import check_size

__all__ = ["Flight", "SimSettings", "export_times", "simulate", "step_grid"]


@dataclass(frozen=True)
class Flight:
    """A simulated show.

    ``times`` (T,) float64 s: exported frames 0, 1/export_rate, ..., plus ``land`` when it
    is not on that grid. ``positions`` (T, N, 3) float32 m at those times, the exported
    precision (straight lines in between). ``findings``: infeasible timing, barrier
    crossings, controller settings that cannot work, drones landed on a home slot not
    theirs (arrivals, holds and landing are the verifier's checks of the recording).
    ``stats``: resolved gains (k1, k2, b, rho_min, d, delta, ...) and run figures (steps,
    substeps, avoidance fractions, min distance). ``trial``: what a disturbed flight
    measured of itself (None in the perfect world).
    """

    times: np.ndarray
    positions: np.ndarray
    findings: tuple[Finding, ...]
    stats: dict[str, float]
    trial: Trial | None = None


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


# --------------------------------------------------------------------------- simulate
_check_size = check_size  # the one budget check, shared with the parser (showc.model.budget)


def simulate(
    plan: FlightPlan,
    *,
    limits: Limits,
    params: ControllerParams,
    timestep: float,
    export_rate: float,
    progress: Callable[[float], None] | None = None,
    settings: SimSettings = SimSettings(),  # noqa: B008 (frozen)
    disturbances: Disturbances | None = None,
    references: tuple[list[TransitionReference], list[Finding]] | None = None,
) -> Flight:
    """Fly ``plan`` (K keyframes, N drones) and export positions at ``export_rate`` Hz.

    ``timestep`` (s) is the longest control step; steps are cut so that every exported
    frame and keyframe time is hit exactly. ``progress(fraction)`` is called about every
    1 % of steps. Returns a ``Flight`` with positions (T, N, 3) float32 m (the state itself is
    integrated in float64; frames are stored at the precision the MCAP carries).
    ``disturbances`` (None: the perfect world) flies the plan in wind, with sensor errors,
    lossy links and faults (``showc.fly.disturbed``); ``Flight.trial`` then holds what the
    flight measured of itself (``Trial``). ``references``: ``plan_references(plan, limits,
    settings.reference)`` computed once for many flights of one plan (a campaign).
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
    refs, ref_findings = references or plan_references(plan, limits, settings.reference)
    findings.extend(ref_findings)
    reference = PlanReference(plan, {r.k: r.profile for r in refs})
    seg_gains = _infeasible_gains(plan, refs, gains)

    positions = np.empty((len(times), n, 3), dtype=np.float32)
    positions[0] = plan.positions[0]
    kf_times = np.asarray(plan.times, dtype=float)
    ends = step_grid(
        np.concatenate([times, kf_times[(kf_times > 0) & (kf_times <= land)]]), timestep
    )
    args = (settings.skin, settings.max_substeps, settings.gap_fraction, settings.skin_steps)
    if disturbances is None:
        stepper = Stepper(
            plan.positions[0], np.zeros((n, 3)), graph, gains, *args, settings.skin_range, timestep
        )
    else:
        stepper = DisturbedStepper(
            plan.positions[0],
            np.zeros((n, 3)),
            graph,
            gains,
            *args,
            settings.skin_range,
            timestep,
            dist=disturbances,
            home=np.asarray(plan.positions[-1], dtype=float),
            land=land,
            near=disturbances.near_miss * limits.min_separation,
            min_separation=limits.min_separation,
            plan=plan,
        )
        kf_step = {int(i): k for k, i in enumerate(_nearest(ends, kf_times)) if k > 0}
    # Frame lookup by step index (frames are breakpoints of the step grid).
    frame_of = dict(zip(_nearest(ends, times[1:]).tolist(), range(1, len(times)), strict=True))
    every = max(1, len(ends) // 100)
    t = 0.0
    loop0 = _time.perf_counter()
    cpu0 = _time.process_time()
    for s_idx, t_end in enumerate(ends):  # the only loop: over time steps
        if seg_gains:
            stepper.set_gains(seg_gains.get(reference.segment(t), gains))
        if disturbances is not None:
            stepper.segment = reference.segment(t)
        stepper.step(t, float(t_end) - t, reference)
        t = float(t_end)
        if disturbances is not None and s_idx in kf_step:
            k = kf_step[s_idx]
            stepper.formation_error(k, plan.positions[k])
        fi = frame_of.get(s_idx)
        if fi is not None:
            positions[fi] = stepper.q
        if progress is not None and (s_idx % every == 0 or s_idx == len(ends) - 1):
            progress((s_idx + 1) / len(ends))
    loop_time = _time.perf_counter() - loop0
    loop_cpu = _time.process_time() - cpu0
    findings.extend(
        barrier_findings(
            plan, stepper.crossings, stepper.capped, gains.rho_min, settings.max_substeps
        )
    )
    if len(kf_times) > 1:  # the last step ends at land: the state is the landing
        findings.extend(landing_findings(plan, stepper.q, limits.arrival_tolerance))
    stats: dict[str, float] = {
        **_gain_stats(gains, settings),
        **info,
        "timestep": float(timestep),
        **_run_stats(stepper, n),
        "nlp_profiles": float(sum(r.profile.kind == "nlp" for r in refs)),
        "wall_time": _time.perf_counter() - wall0,
        "loop_time": loop_time,
        "loop_cpu_time": loop_cpu,
        "rebuild_cpu_time": stepper.rebuild_cpu,
        "setup_time": loop0 - wall0,
        "mean_pairs": stepper.pair_count / max(stepper.rebuilds, 1),
    }
    trial = trial_of(stepper, plan) if isinstance(stepper, DisturbedStepper) else None
    return Flight(
        times=times, positions=positions, findings=tuple(findings), stats=stats, trial=trial
    )


def _infeasible_gains(
    plan: FlightPlan, refs: list[TransitionReference], gains: Gains
) -> dict[int, Gains]:
    """Gains per infeasible segment k. Such a transition is flown as designed (the verifier
    flags its speeds and accelerations) rather than clipped into lagging drones that leave
    their synchronised lines: its acceleration clip is raised above the reference's peak."""
    out: dict[int, Gains] = {}
    for r in refs:  # loop over transitions
        if not r.feasible:
            x, g = plan.positions[r.k], plan.positions[r.k + 1]
            need = float(np.max(np.linalg.norm(g - x, axis=1))) * QUINTIC_PEAK_ACCEL
            need /= r.profile.duration**2
            out[r.k] = replace(gains, max_acceleration=max(gains.max_acceleration, 1.5 * need))
    return out


def _gain_stats(gains: Gains, settings: SimSettings) -> dict[str, float]:
    return {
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
    }


def _run_stats(stepper: Stepper, n: int) -> dict[str, float]:
    steps = max(stepper.steps, 1)
    md = stepper.min_distance
    return {
        "steps": float(stepper.steps),
        "substeps": float(stepper.substeps),
        "neighbour_rebuilds": float(stepper.rebuilds),
        "skin": stepper.skin_sum / max(stepper.rebuilds, 1),
        "avoidance_active_fraction": stepper.active_steps / steps,
        "avoidance_drone_fraction": stepper.active_drone_steps
        / ((steps + stepper.substeps) * max(n, 1)),
        "min_distance": md if math.isfinite(md) else math.nan,
        "barrier_crossings": float(sum(len(c[1]) for c in stepper.crossings)),
        "substep_cap_hits": float(len(stepper.capped)),
    }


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
