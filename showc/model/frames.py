"""What verify, export and preview read from a show: the ``Frames`` contract.

A compiled show (``showc.pipeline.CompiledShow``) and a show read back from an MCAP
(``showc.io.recording.Recording``) both satisfy :class:`Frames`: the sampled trajectory
with its lights, the flight plan it follows, the limits it must keep and, once verified,
its report. :func:`check_frames` is the one validator of the frame arrays and
:func:`check_plan` of a plan against them; both raise :class:`FrameError`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from showc.model.errors import InputError
from showc.model.limits import Limits

if TYPE_CHECKING:
    from showc.model.plan import FlightPlan


class Verdict(Protocol):
    """What the exporters read from a verification report (``showc.verify.Report``)."""

    @property
    def ok(self) -> bool:
        """True when every limit holds."""
        ...

    @property
    def closest_approach(self) -> Mapping[str, Any]:
        """``{distance m, time s, drones [i, j], ...}`` of the closest pair (None if unknown)."""
        ...


class FrameArrays(Protocol):
    """The sampled trajectory: ``times`` (T,) float64 s, strictly increasing from >= 0;
    ``positions`` (T, N, 3) float32 m (x east, y north, z up); ``colors`` (T, N, 4) uint8
    RGBA (what the CSV writer needs)."""

    @property
    def times(self) -> np.ndarray: ...

    @property
    def positions(self) -> np.ndarray: ...

    @property
    def colors(self) -> np.ndarray: ...


class Frames(FrameArrays, Protocol):
    """A show as sampled frames (:class:`FrameArrays`) with the ``plan`` (keyframes) they
    follow, the ``limits`` they must keep, the show's ``name`` and its ``report`` (None
    until verified)."""

    @property
    def name(self) -> str: ...

    @property
    def limits(self) -> Limits: ...

    @property
    def plan(self) -> FlightPlan: ...

    @property
    def report(self) -> Verdict | None: ...


class FrameError(InputError, ValueError):
    """Malformed frame or plan arrays: an ``InputError`` (one line, exit 2 from the CLI)
    that is also a ``ValueError`` for Python callers."""

    def __init__(self, message: str) -> None:
        super().__init__(None, message)


def check_frames(
    times: Any, positions: Any, colors: Any = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """``(times, positions, colors)`` validated, or :class:`FrameError` naming the problem.

    ``times`` (T,) with T >= 1, finite, starting at or after 0 s, strictly increasing:
    returned as float64 s. ``positions`` (T, N, 3) with N >= 1, m: returned as float32 or
    float64 as given (any other type as float64); their values are not checked (a NaN is
    a finding of the verifier, not malformed input). ``colors`` None, or (T, N, 4) uint8
    RGBA returned as it is.
    """
    times = np.asarray(times, dtype=np.float64)
    positions = np.asarray(positions)
    if times.ndim != 1 or times.size == 0:
        raise FrameError(f"times must have shape (T,) with T >= 1, got {times.shape}")
    t = times.shape[0]
    if positions.ndim != 3 or positions.shape[0] != t or positions.shape[2] != 3:
        raise FrameError(f"positions must have shape ({t}, N, 3), got {positions.shape}")
    n = positions.shape[1]
    if n < 1:
        raise FrameError("nothing to show: no drones")
    if positions.dtype not in (np.float32, np.float64):
        positions = positions.astype(np.float64)
    if colors is not None:
        colors = np.asarray(colors)
        if colors.shape != (t, n, 4) or colors.dtype != np.uint8:
            raise FrameError(
                f"colors must be uint8 of shape ({t}, {n}, 4), got {colors.dtype} {colors.shape}"
            )
    if not np.all(np.isfinite(times)) or times[0] < 0:
        raise FrameError("times must be finite and start at or after 0")
    if t > 1 and not np.all(np.diff(times) > 0):
        raise FrameError("frame times must be strictly increasing")
    return times, positions, colors


def check_plan(plan: FlightPlan, times: np.ndarray) -> None:
    """:class:`FrameError` unless ``plan`` is a well-formed schedule for frames at
    ``times`` (T,) s: K >= 2 keyframes, finite, times never decreasing, spanning the frames
    (the home grid at the first, ``land`` at the last), ``positions`` (K, N, 3) m and one
    label per keyframe; so no check can be skipped by a plan that stops early (e.g. a
    tampered MCAP)."""
    kt = np.asarray(plan.times, dtype=np.float64)
    kp = np.asarray(plan.positions)
    if kt.ndim != 1 or kt.size < 2 or kp.ndim != 3 or kp.shape[0] != kt.size or kp.shape[2] != 3:
        raise FrameError(
            f"flight plan needs times (K >= 2,) and positions (K, N, 3), got {kt.shape}, {kp.shape}"
        )
    if len(plan.labels) != kt.size:
        raise FrameError(f"flight plan has {len(plan.labels)} labels for {kt.size} keyframes")
    if not (np.all(np.isfinite(kt)) and np.all(np.isfinite(kp))):
        raise FrameError("flight plan times and positions must be finite")
    if np.any(np.diff(kt) < 0):
        raise FrameError("flight plan times must never decrease")
    eps = 1e-6 * max(1.0, abs(float(times[-1])))
    if abs(kt[0] - times[0]) > eps or abs(kt[-1] - times[-1]) > eps:
        raise FrameError(
            f"flight plan spans {kt[0]:g}-{kt[-1]:g} s but the trajectory {times[0]:g}-"
            f"{times[-1]:g} s: the plan must run from take-off to land"
        )


__all__ = ["FrameArrays", "FrameError", "Frames", "Verdict", "check_frames", "check_plan"]
