"""The showc MCAP contract (format version ``FORMAT_VERSION``): names, layout, limits.

- topic ``/drones``: one ``foxglove.PointCloud`` (protobuf, schema from ``foxglove-sdk``)
  per exported frame; point i is drone i in every frame; fields ``x, y, z`` float32 at byte
  offsets 0, 4, 8 and ``red, green, blue, alpha`` uint8 at 12..15 (stride 16);
  ``frame_id`` ``world``; log time = publish time = message timestamp = show time in ns
  from 0. Frame k is at k / frame_rate, the last one optionally earlier (at ``land``).
- topic ``/showc/scene`` (small, for Foxglove users): one ``foxglove.SceneUpdate`` at t = 0
  with the home-grid ground pad and one text label per formation.
- metadata record ``showc`` (:mod:`showc.io.metadata`): every value a string (JSON for
  numbers, lists and objects).
- attachments: the show file and every asset it uses, named relative to the show's folder
  (:mod:`showc.io.attachments`), plus ``showc/flightplan.npz`` (media type
  ``FLIGHTPLAN_MEDIA_TYPE``), the keyframes of the flight plan as a deterministic NPZ.

Chunks are zstd-compressed; nothing in the file depends on the wall clock, so the same
compiled show gives a byte-identical file.
"""

from __future__ import annotations

import math

import numpy as np

FORMAT_VERSION = 1
FORMAT = "showc-mcap"  # metadata "format"
TOPIC = "/drones"
SCENE_TOPIC = "/showc/scene"
FRAME_ID = "world"
METADATA_NAME = "showc"
PLAN_ATTACHMENT = "showc/flightplan.npz"
FLIGHTPLAN_MEDIA_TYPE = "application/vnd.showc.flightplan+npz"
POINT_STRIDE = 16  # bytes per drone: 3 x float32 + 4 x uint8
POINT_FIELDS = (("x", 0), ("y", 4), ("z", 8), ("red", 12), ("green", 13), ("blue", 14))
POINT_FIELDS += (("alpha", 15),)
POINT_DTYPE = np.dtype({"names": ["p", "c"], "formats": [("<f4", (3,)), ("u1", (4,))]})
assert POINT_DTYPE.itemsize == POINT_STRIDE
CHUNK_SIZE = 8 * 1024 * 1024  # uncompressed bytes per chunk: room for long zstd matches
MCAP_MAGIC = b"\x89MCAP0\r\n"
FRAME_OVERHEAD = 1024  # bytes per /drones message besides its points (record, protobuf)
TIME_TOLERANCE_NS = 1_000  # how far a frame may lie from its time k / frame_rate


def grid_problem(times_ns: np.ndarray, rate: float | None, tol: int) -> str | None:
    """Why ``times_ns`` (T,) int64 ns is not the simulator's time grid, or None: frame k at
    k / rate (within ``tol`` ns), the last one optionally earlier (at ``land``). The
    acceleration check reads the frames, so it would depend on how they are spaced."""
    if times_ns.size < 2:
        return None
    if rate is None or not 0 < rate < math.inf:
        return f"{times_ns.size} frames need a frame rate, got {rate!r}"
    grid = np.rint(np.arange(times_ns.size, dtype=np.float64) / rate * 1e9)
    off = np.abs(times_ns[:-1] - grid[:-1]) > tol
    if not off.any() and times_ns[-1] <= grid[-1] + tol:
        return None
    k = int(np.argmax(off)) if off.any() else times_ns.size - 1
    return (
        f"frame {k} is at {times_ns[k] / 1e9:.9g} s, off the {rate:g} Hz grid "
        f"({grid[k] / 1e9:.9g} s): frames must be k / frame_rate (plus a final frame at "
        "land), or acceleration would depend on how they are spaced"
    )
