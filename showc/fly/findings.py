"""What a flight reports that the verifier cannot: barrier crossings, sub-step cap hits,
drones landed on a slot not theirs.

The verifier checks the recording (arrival at each formation keyframe, holds, landing on
a home slot) and reports every drone that misses, at the keyframe time; the simulator does
not report those a second time. What it adds: pairs that reached ``rho_min`` (the
controller's barrier), steps the integration could not resolve, and drones that landed
within the tolerance of a home slot other than their planned one (the verifier's ``land``
check measures the nearest slot, so it passes them).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from showc.model import Finding, FlightPlan

Crossing = tuple[float, np.ndarray, np.ndarray, np.ndarray]
"""(time s, drones i (M,), drones j (M,), their distances (M,) m) after a step."""


def segment_at(plan: FlightPlan, t: float) -> str:
    """Label of the plan segment that time ``t`` (s) falls in (its end counts as in it)."""
    k = int(np.searchsorted(plan.times, t, side="left"))
    k = min(max(k, 1), len(plan.times) - 1)
    return plan.segment_label(k - 1)


def barrier_findings(
    plan: FlightPlan,
    crossings: list[Crossing],
    capped: list[float],
    rho_min: float,
    max_substeps: int,
) -> list[Finding]:
    """One 'barrier' finding per plan segment in which some pair reached ``rho_min`` (m),
    then one for the step start times ``capped`` (s) where the sub-step cap bound."""
    by_where: dict[str, list[Crossing]] = {}
    for c in crossings:  # loop over the (few) steps with crossings
        by_where.setdefault(segment_at(plan, c[0]), []).append(c)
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
    if capped:
        out.append(
            Finding(
                check="barrier",
                message=(
                    f"the collision avoidance needed finer integration steps than allowed "
                    f"(more than {max_substeps} per control step) {len(capped)} times "
                    f"to keep drones farther apart than {rho_min:g} m (first at "
                    f"t = {capped[0]:.2f} s): the flight there is not resolved; give the "
                    "formations more spacing or use a shorter timestep"
                ),
                time=capped[0],
                end=capped[-1],
                limit=rho_min,
                where=segment_at(plan, capped[0]),
            )
        )
    return out


def landing_findings(plan: FlightPlan, q: np.ndarray, tol: float, cap: int = 10) -> list[Finding]:
    """'arrival' findings for drones at q (N, 3) m, the state at landing, that are farther
    than ``tol`` m from their planned slot (the last keyframe) yet within ``tol`` of another
    home slot (keyframe 0): landed on a slot not theirs, which the verifier's ``land`` check
    (nearest slot) passes. A drone off every slot is the verifier's to report, at the same
    time. The ``cap`` worst one by one, then one for the rest."""
    k = len(plan.times) - 1
    left = np.linalg.norm(q - plan.positions[k], axis=1)
    bad = np.flatnonzero(left > tol)
    if bad.size:
        near, _ = cKDTree(plan.positions[0]).query(q[bad])
        bad = bad[near <= tol]
    if bad.size == 0:
        return []
    t = float(plan.times[k])
    label = plan.labels[k]
    moved = k > 0 and not np.array_equal(plan.positions[k - 1], plan.positions[k])
    where = plan.segment_label(k - 1) if moved else label
    order = bad[np.argsort(-left[bad], kind="stable")]
    out = [
        Finding(
            check="arrival",
            message=(
                f"drone {int(i)} is {left[i]:.2f} m from its target in '{label}' "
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
                    f"{rest.size} more drones miss their targets in '{label}' at "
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
