"""``verify``: validate the inputs, run every check family, assemble the ``Report``."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from showc.model import Finding, FlightPlan, InputError, Limits
from showc.verify.explain import _finding_key
from showc.verify.geofence import _geofence
from showc.verify.kinematics import _kinematics
from showc.verify.plan import _check_grid, _check_limits, check_plan
from showc.verify.records import _CHECKS, Check, Report, Series, VerifyOptions, _with_where
from showc.verify.schedule import _flight_time, _schedule, _windows
from showc.verify.separation import _separation

#: m: a coordinate farther than this from the origin (10,000 km; every show length is at most
#: MAX_EXTENT = 100 km) fails the ``finite`` check like NaN does, and is clipped for the others.
FAR = 1e7


def verify(
    times: np.ndarray,
    positions: np.ndarray,
    *,
    limits: Limits,
    plan: FlightPlan | None,
    findings: Sequence[Finding] = (),
    name: str = "",
    options: VerifyOptions = VerifyOptions(),  # noqa: B008 - frozen dataclass
) -> Report:
    """Check the continuous-time trajectory through ``positions`` against ``limits``.

    ``times`` (T,) float s, strictly increasing and on a uniform grid ``t_0 + k h`` (only
    the last frame may come sooner: ``land`` off the grid), the time grid of the export;
    ``positions`` (T, N, 3) float32/float64 m (between frames drones move on straight
    segments). ``plan`` gives the schedule (None skips arrival/hold/land). ``findings``
    from earlier stages count as failures. Raises ``InputError`` on malformed arrays and
    on frames off a uniform grid: acceleration (a second difference of the frames) would
    depend on how the frames are spaced, so it is bounded only at the exported rate.
    """
    times = np.asarray(times, dtype=np.float64)
    positions = np.asarray(positions)
    if positions.dtype not in (np.float32, np.float64):
        positions = positions.astype(np.float64)
    if positions.ndim != 3 or positions.shape[2] != 3:
        raise InputError(None, f"positions must have shape (T, N, 3), got {positions.shape}")
    if times.ndim != 1 or len(times) != positions.shape[0]:
        raise InputError(None, f"times must have shape ({positions.shape[0]},), got {times.shape}")
    if len(times) < 1 or positions.shape[1] < 1:
        raise InputError(None, "nothing to check: no frames or no drones")
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise InputError(None, "times must be finite and strictly increasing")
    _check_grid(times)
    if plan is not None and plan.positions.shape[1] != positions.shape[1]:
        raise InputError(
            None, f"plan has {plan.positions.shape[1]} drones, trajectory has {positions.shape[1]}"
        )
    if plan is not None:
        check_plan(plan, times)
    _check_limits(limits)

    windows = _windows(plan, times)
    home_z = float(np.min(plan.positions[0, :, 2])) if plan is not None else 0.0
    T, N = positions.shape[:2]
    horizon = options.horizon if options.horizon is not None else 2.0 * limits.min_separation
    horizon = max(horizon, limits.min_separation)

    out: list[Finding] = []
    checks: dict[str, Check] = {}

    finite = np.ones(positions.shape[1], dtype=bool)
    near = np.ones(positions.shape[1], dtype=bool)
    for f0 in range(0, positions.shape[0], 256):
        # a sum over frames is NaN/inf exactly when a term is (float64: no overflow)
        tot = positions[f0 : f0 + 256].sum(axis=0, dtype=np.float64)
        finite &= np.isfinite(tot).all(axis=1)
        # |x| <= FAR (NaN compares False: counted above, not here)
        near &= ~(np.abs(positions[f0 : f0 + 256]) > FAR).any(axis=(0, 2))
    far = np.flatnonzero(finite & ~near)
    bad = np.flatnonzero(~(finite & near))
    checks["finite"] = Check(
        "finite",
        bad.size == 0,
        float(bad.size),
        0.0,
        "drones",
        "max",
        tuple(int(i) for i in bad[:10]),
        None,
        int(bad.size),
    )
    if bad.size:
        out.append(
            Finding(
                "finite",
                f"{bad.size} drone(s) have NaN/inf positions"
                + (f" or coordinates beyond {FAR:g} m ({far.size})" if far.size else ""),
                drones=tuple(int(i) for i in bad),
                value=float(bad.size),
                limit=0.0,
            )
        )
    # Non-finite positions fail above; replace them so the remaining checks still run.
    # Coordinates beyond FAR are clipped to it: a float32 square of 3e38 overflows, which made
    # every separation epoch one frame long and a 4-drone check run for minutes.
    if bad.size:
        positions = np.nan_to_num(positions, nan=0.0, posinf=1e9, neginf=-1e9)
        if far.size:
            np.clip(positions, -FAR, FAR, out=positions)

    sep = _separation(times, positions, limits.min_separation, horizon, options)
    checks["min_separation"] = sep.check
    out += sep.findings

    kin = _kinematics(times, positions, limits, home_z, options)
    for c in kin.checks:
        checks[c.name] = c
    out += kin.findings

    if limits.geofence is not None:
        c, fs = _geofence(times, positions, limits.geofence, home_z, options)
        checks["geofence"] = c
        out += fs
    else:
        checks["geofence"] = Check("geofence", True, None, None, "m", "max", skipped=True)

    if plan is not None:
        for c, fs in _schedule(
            times, positions, plan, limits.arrival_tolerance, options.max_findings
        ):
            checks[c.name] = c
            out += fs
    else:
        for nm in ("arrival", "hold", "land"):
            checks[nm] = Check(nm, True, None, limits.arrival_tolerance, "m", "max", skipped=True)

    if limits.max_flight_time is not None:
        c, fs = _flight_time(
            times,
            positions,
            limits.max_flight_time,
            home_z,
            limits.arrival_tolerance,
            options.max_findings,
        )
        checks["max_flight_time"] = c
        out += fs
    else:
        checks["max_flight_time"] = Check(
            "max_flight_time", True, None, None, "s", "max", skipped=True
        )

    # Place our findings in their formation/transition window.
    out = [_with_where(f, windows) for f in out]
    # Findings from earlier stages: failures under their own names.
    extra = list(findings)
    for f in extra:
        if f.severity == "warning":  # reported, never a failure
            continue
        c = checks.get(f.check)
        if c is None:
            unit, sense = _CHECKS.get(f.check, ("", "max"))
            checks[f.check] = Check(
                f.check, False, f.value, f.limit, unit, sense, tuple(f.drones), f.time, 1
            )
        else:
            checks[f.check] = Check(
                c.name,
                False,
                c.value if c.value is not None else f.value,
                c.limit if c.limit is not None else f.limit,
                c.unit,
                c.sense,
                c.drones or tuple(f.drones),
                c.time if c.time is not None else f.time,
                c.count + 1,
                c.exact,
                False,
            )
    order = list(_CHECKS) + [k for k in checks if k not in _CHECKS]
    # "... and K more" (no time) goes after the violations of its check that are listed
    ordered = sorted(out, key=lambda f: (_finding_key(f)[0], f.time is None, _finding_key(f)))
    all_findings = tuple(ordered) + tuple(extra)

    series = Series(
        times=times,
        min_separation=sep.series,
        pairs=sep.pairs,
        speed_xy=kin.series["speed_xy"],
        speed_up=kin.series["speed_up"],
        speed_down=kin.series["speed_down"],
        acceleration=kin.series["acceleration"],
        altitude=kin.series["altitude"],
        horizon=horizon,
    )
    return Report(
        checks=tuple(checks[k] for k in order if k in checks),
        findings=all_findings,
        series=series,
        windows=windows,
        limits=limits,
        n_drones=N,
        name=name,
        extra={"separation_stats": sep.stats},
    )
