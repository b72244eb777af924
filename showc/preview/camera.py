"""Where the preview looks from, and how big drones are drawn (maths without viser).

The audience stands south of the show (-y) looking north (+y), a little above the
ground; the whole volume fits the view. ``Camera`` holds that view and moves the
browsers' cameras (to the audience view, or up to a finding's drones).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from showc.model import FlightPlan
from showc.model.spacing import nearest_spacing

if TYPE_CHECKING:
    import viser

__all__ = [
    "Camera",
    "audience_camera",
    "default_drone_size",
    "formation_spacing",
    "nearest_spacing",
    "show_bounds",
]

FOV = math.radians(50.0)  # vertical field of view of the audience camera


def audience_camera(
    lo: np.ndarray, hi: np.ndarray, fov: float, aspect: float = 16 / 9
) -> tuple[np.ndarray, np.ndarray]:
    """Camera (position, look_at) in m south of the show (-y) looking north (+y).

    ``lo``/``hi`` (3,) bound the show; ``fov`` vertical field of view in radians. The
    whole volume fits the view with a margin, seen from a little above the ground.
    """
    center = (lo + hi) / 2.0
    extent = np.maximum(hi - lo, 1.0)
    half = max(extent[0] / aspect, extent[2]) / 2.0
    dist = 1.25 * half / math.tan(fov / 2.0) + extent[1] / 2.0
    look = np.array([center[0], center[1], max(center[2], 0.5 * hi[2])])
    eye = np.array([center[0], center[1] - dist, max(2.0, 0.35 * look[2])])
    return eye, look


def show_bounds(positions: np.ndarray, plan: FlightPlan | None) -> tuple[np.ndarray, np.ndarray]:
    """(3,), (3,) float64 min/max corner, m, over a sample of ``positions`` (T, N, 3) (about
    64 frames and the last) and the plan's keyframes."""
    step = max(1, len(positions) // 64)
    sample = np.asarray(positions[::step], dtype=np.float32).reshape(-1, 3)
    lo, hi = sample.min(axis=0), sample.max(axis=0)
    last = np.asarray(positions[-1], dtype=np.float32)
    lo, hi = np.minimum(lo, last.min(axis=0)), np.maximum(hi, last.max(axis=0))
    if plan is not None and len(plan.times):
        kp = np.asarray(plan.positions, dtype=np.float32).reshape(-1, 3)
        lo, hi = np.minimum(lo, kp.min(axis=0)), np.maximum(hi, kp.max(axis=0))
    return lo.astype(np.float64), hi.astype(np.float64)


def formation_spacing(plan: FlightPlan | None, positions: np.ndarray) -> float:
    """Smallest median nearest-neighbour distance over the formation keyframes, m.

    Uses the plan's keyframes between home and land (or the middle frame of ``positions``
    (T, N, 3) without a plan); inf for a single drone.
    """
    if plan is not None and len(plan.times) > 2:
        frames = [np.asarray(plan.positions[k]) for k in range(1, len(plan.times) - 1)]
    else:
        frames = [np.asarray(positions[len(positions) // 2])]
    if frames[0].shape[0] < 2:
        return math.inf
    return float(min(np.median(nearest_spacing(f)) for f in frames))


def default_drone_size(span: float, spacing: float) -> float:
    """Drone diameter, m: big enough to see from ``span`` m away, at most 0.6 x the
    formations' ``spacing`` m so that neighbours stay apart."""
    return round(min(max(0.5, span / 220.0), max(0.2, 0.6 * spacing)), 2)


def _xyz(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


class Camera:
    """The audience view of the box ``lo``..``hi`` (3,) m, applied to the server's cameras."""

    def __init__(self, server: viser.ViserServer, lo: np.ndarray, hi: np.ndarray) -> None:
        self.server = server
        self.fov = FOV
        self.eye, self.look = audience_camera(lo, hi, self.fov)
        self.span = float(np.linalg.norm(self.eye - self.look))  # m, eye to target

    def set_initial(self) -> None:
        """Cameras of browsers that connect from now on start in the audience view."""
        cam = self.server.initial_camera
        cam.fov = self.fov
        cam.far = float(max(1000.0, 20.0 * self.span))
        cam.near = float(max(0.05, self.span / 2000.0))
        cam.up = (0.0, 0.0, 1.0)
        cam.look_at = _xyz(self.look)
        cam.position = _xyz(self.eye)

    def audience_view(self) -> None:
        """Move every connected camera back to the audience view."""
        for client in self.server.get_clients().values():
            with client.atomic():
                client.camera.up_direction = (0.0, 0.0, 1.0)
                client.camera.position = _xyz(self.eye)
                client.camera.look_at = _xyz(self.look)

    def aim(self, target: np.ndarray, min_separation: float) -> None:
        """Turn every connected camera to ``target`` (3,) m, moving in to at most
        max(25, 12 x ``min_separation``) m from it along its current line of sight."""
        for client in self.server.get_clients().values():
            pos = np.asarray(client.camera.position, dtype=float)
            away = pos - target
            norm = float(np.linalg.norm(away)) or 1.0
            dist = min(norm, max(25.0, 12.0 * min_separation))
            with client.atomic():
                client.camera.look_at = _xyz(target)
                client.camera.position = _xyz(target + away / norm * dist)
