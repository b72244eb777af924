"""What the preview reads from a compiled show or a recording (no viser).

``Frames`` is the typed contract that replaces ``Any`` and attribute probing: a
``showc.pipeline.CompiledShow`` and a ``showc.export.Recording`` both satisfy it, as does
any object with these attributes. It is local to the preview until the shared
``showc.model.frames.Frames`` lands; the attributes are the same, so that one can
replace it. ``check_frames`` refuses arrays the preview cannot show with one clear line.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from showc.model import Finding, FlightPlan, InputError, Limits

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


class Frames(Protocol):
    """A show to preview.

    ``name`` the show's name; ``limits`` (``min_separation`` m colours the overlay);
    ``plan`` the keyframes with their labels (None: no formations to jump to); ``times``
    (T,) s strictly increasing; ``positions`` (T, N, 3) float32 m; ``colors`` (T, N, 4)
    RGBA or (T, N, 3) RGB uint8; ``report`` the verifier's report (None: not verified).
    Arrays are used in place, not copied.
    """

    @property
    def name(self) -> str: ...

    @property
    def limits(self) -> Limits: ...

    @property
    def plan(self) -> FlightPlan | None: ...

    @property
    def times(self) -> np.ndarray: ...

    @property
    def positions(self) -> np.ndarray: ...

    @property
    def colors(self) -> np.ndarray: ...

    @property
    def report(self) -> ReportLike | None: ...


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
