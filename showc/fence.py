"""Moved to ``showc.verify.polygon`` (exact plane geometry against a polygon geofence);
this module keeps the old import path working."""

from showc.verify.polygon import (
    excess,
    inside,
    point_seg_dist,
    seg_seg_dist,
    segment_excess,
    work,
)

__all__ = ["excess", "inside", "point_seg_dist", "seg_seg_dist", "segment_excess", "work"]
