"""Moving formations: a formation's ``motion:`` as a plan Movement, its keyframes, and the
findings when the motion breaks a speed or acceleration limit or squeezes the drones.

The plan samples a movement with keyframes every ``MOTION_STEP`` s or less (labelled with
the formation's name), so the verifier's arrival check holds every drone to the moving
formation along the whole motion, also for a recording read back from MCAP; the flight
follows the Movement itself (continuous, with its velocity and acceleration fed forward).
"""

from __future__ import annotations

import math

import numpy as np

from showc.model import Finding, FlightPlan, Formation, Show
from showc.model.plan import Movement, movement_positions, movement_state
from showc.model.spacing import min_spacing

MOTION_STEP = 0.5  # s, longest gap between the keyframes that sample a movement
SAMPLES = 200  # time samples of a movement for its peak speed and acceleration


def movement(
    f: Formation, k0: int, base: np.ndarray, moving: np.ndarray
) -> tuple[Movement, np.ndarray]:
    """The Movement of formation ``f`` whose hold starts at keyframe ``k0`` with positions
    ``base`` (N, 3) (``moving`` (N,) bool: the formation's drones), and its keyframe times."""
    mo = f.motion
    assert mo is not None
    steps = max(1, math.ceil(f.hold / MOTION_STEP - 1e-9))
    times = f.at + f.hold * np.arange(steps + 1) / steps
    times[-1] = f.end
    pts = base[moving]
    pivot = (
        np.asarray(mo.pivot, dtype=float)
        if mo.pivot is not None
        else 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    )
    axis = np.asarray(mo.axis, dtype=float)
    m = Movement(
        k0=k0,
        k1=k0 + steps,
        t0=f.at,
        t1=f.end,
        base=base,
        moving=moving,
        pivot=pivot,
        axis=axis / np.linalg.norm(axis),
        degrees=mo.degrees,
        offset=np.asarray(mo.offset, dtype=float),
        scale=mo.scale,
        ease=mo.ease,
    )
    return m, times


def keyframes(m: Movement, times: np.ndarray) -> list[np.ndarray]:
    """Positions (N, 3) at each keyframe time of the movement."""
    return [movement_positions(m, float(t)) for t in times]


def motion_findings(show: Show, plan: FlightPlan) -> list[Finding]:
    """A Finding per movement whose nominal motion breaks a speed or acceleration limit
    (the drone and time of the worst excess) or whose scaling brings the formation's
    drones nearer than ``min_separation``. Vectorised over drones; loops over samples."""
    lim = show.limits
    out = []
    by_t0 = {f.at: f for f in show.formations}
    for m in plan.movements:
        f = by_t0.get(m.t0)
        name = f.name if f is not None else plan.labels[m.k0]
        where = f"{f.motion.where}: " if f is not None and f.motion and f.motion.where else ""
        worst: tuple[float, str, int, float, float] = (0.0, "", -1, 0.0, 0.0)
        for t in np.linspace(m.t0, m.t1, SAMPLES + 1):
            _, v, a = movement_state(m, float(t))
            need = {
                "max_speed_xy": np.hypot(v[:, 0], v[:, 1]),
                "max_speed_up": np.maximum(v[:, 2], 0.0),
                "max_speed_down": np.maximum(-v[:, 2], 0.0),
                "max_acceleration": np.linalg.norm(a, axis=1),
            }
            for c, val in need.items():
                r = val / float(getattr(lim, c))
                i = int(np.argmax(r))
                if r[i] > worst[0]:
                    worst = (float(r[i]), c, i, float(t), float(val[i]))
        ratio, check, i, t, value = worst
        if ratio > 1.0 + 1e-6:
            unit = "m/s^2" if check == "max_acceleration" else "m/s"
            slower = ratio if check != "max_acceleration" else math.sqrt(ratio)
            out.append(
                Finding(
                    check=check,
                    message=(
                        f"{where}formation {name!r} moves too fast: drone {i} needs "
                        f"{value:.2f} {unit} at t={t:.2f} s, over {check} "
                        f"{getattr(lim, check):g} {unit}; make the motion {slower:.2f}x "
                        f"smaller or the hold {slower:.2f}x longer"
                    ),
                    time=m.t0,
                    end=m.t1,
                    drones=(i,),
                    value=value,
                    limit=float(getattr(lim, check)),
                    where=name,
                    planning=True,
                )
            )
        if m.scale < 1.0 and np.count_nonzero(m.moving) > 1:
            low = min_spacing(m.base[m.moving]) * m.scale
            if low < lim.min_separation:
                out.append(
                    Finding(
                        check="min_separation",
                        message=(
                            f"{where}formation {name!r} shrinks to {m.scale:g}x: its drones "
                            f"come {low:.2f} m apart, under min_separation "
                            f"{lim.min_separation:g} m; scale it less or make it larger"
                        ),
                        time=m.t0,
                        end=m.t1,
                        value=low,
                        limit=lim.min_separation,
                        where=name,
                        planning=True,
                    )
                )
    return out
