"""Parking: where the drones a formation leaves out wait, and which drones take part.

Every formation of K < N drones gets a goal set of N points: its K targets and N - K
parking goals, so the home -> ... -> home chain stays a square assignment, optimal on
squared distance and certified (``showc.assign``), and synchronised straight lines keep
the matching's separation guarantee for parked drones too.

- ``air`` parking: a fixed lattice of N slots (``spacing`` m apart in ``plane`` around
  ``center``); a formation uses the N - K slots nearest the centre. The default area sits
  behind every formation (north, +y, away from an audience watching xz shapes from the
  south), as high as the lowest formation target (at least 10 m above the home grid, so
  parking is mostly a horizontal move), ``AIR_SPACING * min_separation`` apart.
- ``ground`` parking: home slots. The K targets first pick their K drones (a rectangular
  assignment K x N, certified); the others stay on their slot when grounded, or land on
  the nearest free slots (another certified assignment) as soon as they are not needed.
"""

from __future__ import annotations

import math

import numpy as np

from showc.assign import Assignment, assign
from showc.model import Parking, Show

AIR_SPACING = 1.25 * math.sqrt(2.0) * 1.05
"""Default parking-lattice spacing as a multiple of ``min_separation``: a little more than
the spacing a formation needs to be flown into (``FLIGHT_SPACING``)."""

PARKED_RGBA = (0, 0, 0, 255)  # LEDs off: parked drones are dark
PARK_GAP = 20.0  # m between the formations' bounding box and the default parking area
PARK_HEIGHT = 10.0  # m above the home grid, default parking height


def air_slots(show: Show, parking: Parking, formations_pts: list[np.ndarray]) -> np.ndarray:
    """The N parking slots (N, 3) m, nearest the centre first (ties by row-major order)."""
    n = show.drones
    spacing = parking.spacing or AIR_SPACING * show.limits.min_separation
    cols = max(1, math.ceil(math.sqrt(n)))
    r, c = np.divmod(np.arange(cols * cols), cols)
    uv = np.stack([c - (cols - 1) / 2.0, r - (cols - 1) / 2.0], axis=1) * spacing
    order = np.lexsort((np.arange(len(uv)), np.round(np.hypot(uv[:, 0], uv[:, 1]), 9)))
    uv = uv[order[:n]]
    axes = {"xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}[parking.plane]
    slots = np.zeros((n, 3))
    slots[:, axes[0]] = uv[:, 0]
    slots[:, axes[1]] = uv[:, 1]
    if parking.center is not None:
        centre = np.asarray(parking.center, dtype=float)
    else:
        home = np.asarray(show.home.origin, dtype=float)
        pts = np.concatenate([home[None], *formations_pts])
        half = 0.5 * (cols - 1) * spacing
        low = float(np.min([q[:, 2].min() for q in formations_pts])) if formations_pts else 0.0
        centre = np.array(
            [home[0], float(pts[:, 1].max()) + PARK_GAP + half, max(low, home[2] + PARK_HEIGHT)]
        )
        if parking.plane != "xy":  # a vertical wall: its bottom row PARK_HEIGHT up
            centre[2] += half
    return slots + centre


def goals_for(
    current: np.ndarray,
    targets: np.ndarray,
    parking: Parking,
    air: np.ndarray | None,
    home: np.ndarray,
    slot_of: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, list[Assignment]]:
    """The N goals (N, 3) of a formation of K = len(targets) drones: targets first, then
    N - K parking goals; and ``goal_slot`` (N,) int64, the home slot of each ground
    parking goal (-1 elsewhere). ``slot_of`` (N,) is the home slot each drone sits on
    (-1: airborne). Also returns the helper assignments (each certified)."""
    n, k = len(current), len(targets)
    goal_slot = np.full(n, -1, dtype=np.int64)
    if k == n:
        return targets, goal_slot, []
    if parking.mode == "air":
        assert air is not None
        return np.concatenate([targets, air[: n - k]]), goal_slot, []
    pick = assign(targets, current)  # each target picks a distinct drone (K x N)
    chosen = np.zeros(n, dtype=bool)
    chosen[pick.perm] = True
    grounded_out = ~chosen & (slot_of >= 0)
    flying_out = np.flatnonzero(~chosen & (slot_of < 0))
    slots = list(slot_of[grounded_out])
    helpers = [pick]
    if flying_out.size:
        taken = np.zeros(n, dtype=bool)
        taken[slot_of[grounded_out]] = True
        free = np.flatnonzero(~taken)
        land = assign(current[flying_out], home[free])  # nearest free slots (certified)
        helpers.append(land)
        slots += list(free[land.perm])
    slots_arr = np.asarray(slots, dtype=np.int64)
    goal_slot[k:] = slots_arr
    return np.concatenate([targets, home[slots_arr]]), goal_slot, helpers
