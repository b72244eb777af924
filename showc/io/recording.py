"""A show read back from a showc MCAP file (:func:`showc.io.mcap_read.read_mcap`)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from showc.model import FlightPlan
from showc.model.findings import Finding
from showc.model.frames import Verdict
from showc.model.limits import Limits


@dataclass(frozen=True)
class Recording:
    """A show read back from a showc MCAP file; satisfies :class:`showc.model.frames.Frames`.

    ``times`` (T,) float64 s (from the log times, exact to 1 ns); ``positions`` (T, N, 3)
    float32 m; ``colors`` (T, N, 4) uint8 RGBA; ``limits`` the file's own (validated);
    ``plan`` its embedded flight plan; ``metadata`` the ``showc`` metadata record
    (strings, JSON-encoded values); ``attachments`` the show file and its assets by name
    relative to the show's folder; ``findings`` the problems found while planning (from
    the metadata). ``report`` is None until someone verifies it
    (:func:`showc.checking.check` does).
    """

    name: str
    limits: Limits
    plan: FlightPlan
    times: np.ndarray
    positions: np.ndarray
    colors: np.ndarray
    metadata: dict[str, str] = field(default_factory=dict)
    attachments: dict[str, bytes] = field(default_factory=dict)
    report: Verdict | None = None
    findings: tuple[Finding, ...] = ()  # problems found while planning (metadata)

    @property
    def n_drones(self) -> int:
        return int(self.positions.shape[1])

    @property
    def source_name(self) -> str | None:
        """Attachment name of the show file, if the file carries it."""
        name = self.metadata.get("source_file", "")
        return name or None

    @property
    def frame_rate(self) -> float | None:
        """Frames per second the file states (frame k is at k / rate), None if unstated."""
        try:
            rate = json.loads(self.metadata.get("frame_rate", "null"))
        except ValueError:
            return None
        return float(rate) if isinstance(rate, int | float) and not isinstance(rate, bool) else None
