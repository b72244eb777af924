"""How the preview looks and plays (no viser)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DEFAULT_SETTINGS", "PreviewSettings"]


@dataclass(frozen=True)
class PreviewSettings:
    """How the preview looks and plays.

    ``fps``: most scene updates per second while playing. ``drone_size``: rendered diameter
    of a drone's light in m (None: from the show's extent so drones stay visible from the
    audience camera, at most 0.6 x the formations' typical spacing so neighbours stay
    apart). ``warn_factor``: the amber margin is ``min_separation * warn_factor``.
    ``trail_seconds`` / ``trail_samples``: length of the optional trails in s and how many
    segments each has (fewer for big fleets, at most ``TRAIL_SEGMENT_BUDGET`` in all).
    ``stars``: faint stars in the sky. ``loop``: playback wraps at the end.
    ``open_at``: the show time s the preview opens at (None: the middle of the first
    formation's hold, :func:`showc.preview.timeline.opening_time`, so the first view shows
    the lit formation rather than drones in standby on the ground).
    """

    fps: float = 30.0
    drone_size: float | None = None
    warn_factor: float = 1.25
    trail_seconds: float = 3.0
    trail_samples: int = 12
    stars: int = 600
    loop: bool = True
    open_at: float | None = None


DEFAULT_SETTINGS = PreviewSettings()
