"""A flown show (``.skyc`` or Skybrush CSV) as frames with a report proven on its curves.

The frames (``Recording``: for the preview, the exporters and the sampled checks) are the
curves evaluated on a uniform grid; the report is :func:`showc.verify.verify` of those
frames with every check the curves decide replaced by its certified value on the curves
themselves (``showc.verify.curves``): ``min_separation``, the speeds, ``max_acceleration``
and ``max_altitude``. The sampled frames still decide ``finite``, ``ground``, ``geofence``
and ``max_flight_time``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable

import numpy as np

from showc.io.recording import Recording
from showc.io.skyc_lights import colors_of_fleet
from showc.io.skyc_read import Flown
from showc.model import FlightPlan
from showc.model.limits import Limits
from showc.verify import Report, verify
from showc.verify.bezier import sample
from showc.verify.curves import check_curves

RATE = 10.0  # frames per second sampled from the curves
MAX_SAMPLES = 40_000_000  # frames x drones
CURVE_CHECKS = (
    "min_separation",
    "max_speed_xy",
    "max_speed_up",
    "max_speed_down",
    "max_acceleration",
    "max_altitude",
)


def sample_times(end: float, n_drones: int) -> np.ndarray:
    """A uniform grid 0, h, ..., end (h = 1/10 s, coarser when frames x drones would pass
    ``MAX_SAMPLES``), with a last frame at ``end`` when it is off the grid."""
    end = max(end, 0.0)
    rate = RATE
    if (end * rate + 2) * n_drones > MAX_SAMPLES:
        rate = max((MAX_SAMPLES / n_drones - 2) / max(end, 1e-9), 1e-3)
    n = math.floor(end * rate + 1e-9)
    t = np.arange(n + 1) / rate
    if end - t[-1] > 1e-9:
        t = np.append(t, end)
    return t


def frames_of(flown: Flown) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times (T,), positions (T, N, 3) float32, colors (T, N, 4) uint8) of ``flown``."""
    pieces = flown.pieces
    N = pieces.n_drones
    times = sample_times(float(pieces.times[-1]), N)
    pos = np.empty((len(times), N, 3), dtype=np.float32)
    step = max(1, 1_000_000 // N)
    for a in range(0, len(times), step):
        pos[a : a + step] = sample(pieces, times[a : a + step])
    cols = np.empty((len(times), N, 4), dtype=np.uint8)
    cols[..., 3] = 255
    cols[..., :3] = colors_of_fleet(flown.lights, times)
    return times, pos, cols


def _plan(flown: Flown, times: np.ndarray, pos: np.ndarray, cols: np.ndarray) -> FlightPlan:
    """Keyframes at the start, every cue and the end (what the preview labels)."""
    end = float(times[-1])
    marks = [(0.0, "start")] + [(t, n) for n, t in flown.cues if 0.0 < t < end] + [(end, "end")]
    ks = np.clip(np.searchsorted(times, [t for t, _ in marks]), 0, len(times) - 1)
    return FlightPlan(
        times=np.array([t for t, _ in marks]),
        positions=pos[ks].astype(np.float64),
        colors=cols[ks],
        labels=tuple(n for _, n in marks),
    )


def check_flown(flown: Flown, limits: Limits | None = None) -> tuple[Recording, Report]:
    """(frames, report) of ``flown`` against ``limits`` (default: the file's own)."""
    limits = limits if limits is not None else flown.limits
    times, pos, cols = frames_of(flown)
    plan = _plan(flown, times, pos, cols)
    sampled = verify(times, pos, limits=limits, plan=None, name=flown.name)
    curves = check_curves(flown.pieces, limits, home_z=0.0)
    checks = tuple(curves.checks.get(c.name, c) for c in sampled.checks)
    kept = tuple(f for f in sampled.findings if f.check not in CURVE_CHECKS)
    extra = dict(sampled.extra)
    extra["curves"] = {**curves.stats, "pieces": len(flown.pieces.times) - 1}
    report = dataclasses.replace(
        sampled, checks=checks, findings=tuple(curves.findings) + kept, extra=extra
    )
    rec = Recording(
        name=flown.name,
        limits=limits,
        plan=plan,
        times=times,
        positions=pos,
        colors=cols,
        metadata={"frame_rate": str(1.0 / (times[1] - times[0])) if len(times) > 1 else "null"},
        report=report,
    )
    return rec, report


def curves_pass(limits: Limits) -> Callable[[str], bool]:
    """A judge for :func:`showc.io.skyc_write.write_skyc`: True when the curves of a
    just-written ``show.json`` text pass every check against ``limits``, exactly as
    ``showc check OUT.skyc`` will check them (curves a fit made overshoot a speed near
    its limit between frames are refitted)."""
    from showc.io.skyc_read import flown_from_json

    def judge(text: str) -> bool:
        _rec, report = check_flown(flown_from_json(json.loads(text)), limits)
        return bool(report.ok)

    return judge


__all__ = ["CURVE_CHECKS", "check_flown", "curves_pass", "frames_of", "sample_times"]
