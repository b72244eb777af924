"""What ``verify`` refuses before it checks anything: a malformed flight plan, frames off a
uniform time grid, a NaN / zero / negative limit.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from showc.model import FlightPlan, InputError, Limits


def check_plan(plan: FlightPlan, times: np.ndarray) -> None:
    """InputError unless ``plan`` is a well-formed schedule for the trajectory at ``times``:
    K >= 2 keyframes, finite, times never decreasing from the first frame to the last (the
    home grid at the start, ``land`` at the last frame), so no check can be skipped by a
    plan that stops early (e.g. a tampered MCAP)."""
    kt = np.asarray(plan.times, dtype=np.float64)
    kp = np.asarray(plan.positions)
    if kt.ndim != 1 or kt.size < 2 or kp.ndim != 3 or kp.shape[0] != kt.size or kp.shape[2] != 3:
        raise InputError(
            None,
            f"flight plan needs times (K >= 2,) and positions (K, N, 3), got {kt.shape}, "
            f"{kp.shape}",
        )
    if len(plan.labels) != kt.size:
        raise InputError(None, f"flight plan has {len(plan.labels)} labels for {kt.size} keyframes")
    if not (np.all(np.isfinite(kt)) and np.all(np.isfinite(kp))):
        raise InputError(None, "flight plan times and positions must be finite")
    if np.any(np.diff(kt) < 0):
        raise InputError(None, "flight plan times must never decrease")
    eps = 1e-6 * max(1.0, abs(float(times[-1])))
    if abs(kt[0] - times[0]) > eps or abs(kt[-1] - times[-1]) > eps:
        raise InputError(
            None,
            f"flight plan spans {kt[0]:g}-{kt[-1]:g} s but the trajectory {times[0]:g}-"
            f"{times[-1]:g} s: the plan must run from take-off to land",
        )


def _check_grid(times: np.ndarray) -> None:
    """InputError unless ``times`` (T,) s is a uniform grid ``t_0 + k h`` with at most a
    shorter last frame (``land`` off the grid): the time grid of docs/ARCHITECTURE.md.

    Acceleration is a second difference of the frames; on a straight-line path it is
    concentrated at the corners, and its value depends on the spacing of the frames there
    (the same path reads 79 m/s^2 at 10 Hz and 1.3 m/s^2 with the hover frames dropped), so
    it is only meaningful at the rate the show was exported at. Tolerance: 1e-6 of a step
    or 2 ns, whichever is larger (MCAP stores nanoseconds)."""
    T = len(times)
    if T < 3:
        return
    h = (times[T - 2] - times[0]) / (T - 2)
    tol = max(1e-6 * h, 2e-9)
    k = np.arange(T - 1)
    off = np.abs(times[:-1] - (times[0] + k * h))
    bad = int(np.argmax(off))
    if off[bad] > tol:
        raise InputError(
            None,
            f"frame times must be on a uniform grid (every {h:.6g} s from {times[0]:.6g} s, "
            f"only the last frame may be closer): frame {bad} is at {times[bad]:.9g} s, "
            f"expected {times[0] + bad * h:.9g} s",
        )
    if times[-1] - times[-2] > h + tol:
        raise InputError(
            None,
            f"frame times must be on a uniform grid (every {h:.6g} s): the last frame is "
            f"{times[-1] - times[-2]:.6g} s after the one before, more than a step",
        )


def _check_limits(limits: Limits) -> None:
    """InputError for a NaN, zero or negative limit: a comparison with NaN is never a violation,
    so such a limit would silently switch its check off."""
    for f in dataclasses.fields(Limits):
        v = getattr(limits, f.name)
        if f.name == "geofence" or (f.name == "max_flight_time" and v is None):
            continue
        if not (isinstance(v, int | float) and not isinstance(v, bool) and v > 0):
            raise InputError(None, f"limits.{f.name} must be a number > 0, got {v!r}")
