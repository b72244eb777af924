"""What the preview reads from a compiled show or a recording (no viser).

``Frames`` is the shared contract (:class:`showc.model.frames.Frames`): a
``showc.pipeline.CompiledShow`` and a ``showc.io.Recording`` both satisfy it. The preview
also shows plain RGB colours, so ``check_frames`` here accepts (T, N, 3) or (T, N, 4) and
refuses what it cannot show with one clear line.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from showc.model import Finding, InputError
from showc.model.frames import Frames

__all__ = ["Frames", "ReportLike", "check_frames"]


class ReportLike(Protocol):
    """What the preview reads from a verification report (``showc.verify.Report``)."""

    @property
    def ok(self) -> bool:
        """True when every check passed."""
        ...

    @property
    def findings(self) -> Sequence[Finding]:
        """Every finding, errors and warnings."""
        ...

    @property
    def warnings(self) -> Sequence[Finding]:
        """What passes but deserves a look (listed after the errors)."""
        ...


def check_frames(
    times: np.ndarray, positions: np.ndarray, colors: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``times`` as (T,) float64 s, ``positions`` (T, N, 3) m and ``colors`` (T, N, 3|4)
    uint8 unchanged; InputError (one line) unless the shapes agree, there is at least one
    frame and one drone, and the times strictly increase."""
    t = np.asarray(times, dtype=np.float64)
    p, c = positions, colors
    if t.ndim != 1 or len(t) == 0:
        raise InputError(None, f"preview: times must be a non-empty (T,) array, got {t.shape}")
    if p.ndim != 3 or p.shape[0] != len(t) or p.shape[2] != 3:
        raise InputError(
            None, f"preview: positions must be (T, N, 3) with T={len(t)}, got {p.shape}"
        )
    if p.shape[1] == 0:
        raise InputError(None, "preview: the show has no drones")
    if c.ndim != 3 or c.shape[:2] != p.shape[:2] or c.shape[2] not in (3, 4):
        raise InputError(
            None, f"preview: colors must be (T, N, 4) matching positions, got {c.shape}"
        )
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        raise InputError(None, "preview: times must be strictly increasing")
    return t, p, c
