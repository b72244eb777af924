"""Time and frame maths of the preview (no viser): where the show is at a time.

Positions between exported frames are the straight segment between them (the time-grid
contract in docs/ARCHITECTURE.md), so scrubbing and slow motion are smooth; colours are
those of the latest frame at or before the time, alpha folded in as brightness.
"""

from __future__ import annotations

import numpy as np

from showc.model import Finding, FlightPlan

__all__ = [
    "finding_time",
    "formation_label",
    "formation_names",
    "formation_time",
    "frame_at",
    "frame_index",
    "led_rgb",
    "opening_time",
    "trail_times",
]


def frame_index(times: np.ndarray, t: float) -> int:
    """Index of the latest frame of ``times`` (T,) s at or before ``t`` s, clamped to 0..T-1."""
    k = int(np.searchsorted(times, t, side="right")) - 1
    return min(max(k, 0), len(times) - 1)


def frame_at(
    times: np.ndarray, positions: np.ndarray, colors: np.ndarray, t: float
) -> tuple[np.ndarray, np.ndarray, int]:
    """The show at time ``t`` s.

    ``times`` (T,) s increasing, ``positions`` (T, N, 3) m, ``colors`` (T, N, 4) or
    (T, N, 3) uint8. Returns positions (N, 3) float32 on the straight segment between the
    frames around ``t`` (exactly the frame when ``t`` is a frame time; clamped to the
    show), RGB colours (N, 3) uint8 of the latest frame at or before ``t`` with alpha
    folded in as brightness, and that frame's index.
    """
    n_frames = len(times)
    t = float(min(max(t, times[0]), times[-1]))
    k = frame_index(times, t)
    if k == n_frames - 1 or t <= times[k]:
        pos = np.asarray(positions[k], dtype=np.float32)
    else:
        w = np.float32((t - times[k]) / (times[k + 1] - times[k]))
        p0 = np.asarray(positions[k], dtype=np.float32)
        p1 = np.asarray(positions[k + 1], dtype=np.float32)
        pos = p0 + w * (p1 - p0)
    return pos, led_rgb(colors[k]), k


def led_rgb(colors: np.ndarray) -> np.ndarray:
    """(N, 4) RGBA (or (N, 3) RGB) uint8 -> (N, 3) uint8 RGB with alpha as brightness."""
    colors = np.asarray(colors)
    if colors.shape[-1] == 3:
        return np.ascontiguousarray(colors, dtype=np.uint8)
    rgb, alpha = colors[:, :3], colors[:, 3]
    if np.all(alpha == 255):
        return np.ascontiguousarray(rgb, dtype=np.uint8)
    scaled = (rgb.astype(np.uint16) * alpha[:, None].astype(np.uint16) + 127) // 255
    return scaled.astype(np.uint8)


def trail_times(times: np.ndarray, t: float, seconds: float, segments: int) -> np.ndarray:
    """(S,) sample times s of a trail ``seconds`` long ending at ``t``, newest first.

    ``segments`` + 1 evenly spaced samples, those before the show's start dropped (a
    trail needs S >= 2 samples to draw anything).
    """
    ts = t - np.linspace(0.0, seconds, segments + 1)
    return ts[ts >= times[0]]


def formation_label(plan: FlightPlan | None, t: float) -> str:
    """What the show is doing at ``t`` s: a keyframe label, or ``"a -> b"`` in a transition."""
    if plan is None or len(plan.times) == 0:
        return ""
    times = np.asarray(plan.times, dtype=float)
    k = int(np.searchsorted(times, t, side="right")) - 1
    if k < 0:
        return plan.labels[0]
    if k >= len(times) - 1 or t <= times[k]:
        return plan.labels[min(k, len(times) - 1)]
    if np.array_equal(plan.positions[k], plan.positions[k + 1]):
        return plan.labels[k]  # a hold, whatever the next keyframe is called
    return plan.segment_label(k)


def formation_names(plan: FlightPlan | None) -> tuple[str, ...]:
    """Keyframe labels in show order, each once (none without a plan)."""
    if plan is None:
        return ()
    return tuple(dict.fromkeys(plan.labels))


def formation_time(plan: FlightPlan | None, name: str) -> float:
    """Time of the first keyframe labelled ``name``, s (KeyError if none)."""
    if plan is not None:
        for t, label in zip(plan.times, plan.labels, strict=False):
            if label == name:
                return float(t)
    raise KeyError(name)


def finding_time(f: Finding) -> float | None:
    """Where to look at a finding, s: mid-interval if ``end`` is known, else ``time``."""
    if f.time is None:
        return None
    if f.end is not None and f.end >= f.time:
        return 0.5 * (f.time + f.end)
    return float(f.time)


def opening_time(plan: FlightPlan | None, times: np.ndarray) -> float:
    """Where the preview opens, s: a moment the show is visible.

    The middle of the first formation's hold (two consecutive keyframes at the same
    positions, after the first keyframe: the home grid, lit only in standby), else the
    first formation keyframe (the second keyframe), else the first frame of ``times``
    (T,) s. Clamped to the frames.
    """
    t0, t1 = float(times[0]), float(times[-1])
    if plan is None or len(plan.times) < 3:
        return t0
    kt = np.asarray(plan.times, dtype=np.float64)
    at = float(kt[1])
    for k in range(1, len(kt) - 2):  # keyframes, not drones: a show has a few dozen
        if kt[k + 1] > kt[k] and np.array_equal(plan.positions[k], plan.positions[k + 1]):
            at = 0.5 * float(kt[k] + kt[k + 1])
            break
    return min(max(at, t0), t1)
