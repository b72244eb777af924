"""What ``verify`` refuses before it checks anything: a malformed flight plan, frames off a
uniform time grid, a NaN / zero / negative limit.
"""

from __future__ import annotations

import numpy as np

from showc.model import InputError, Limits
from showc.model.frames import check_plan
from showc.model.limits import validate_limits

__all__ = ["_check_grid", "_check_limits", "check_plan"]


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
    so such a limit would silently switch its check off (the one validator, showc.model.limits)."""
    validate_limits(limits)
