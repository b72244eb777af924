"""Export a compiled show: moved to :mod:`showc.io` (this module keeps the old import path).

MCAP writing is :mod:`showc.io.mcap_write`, reading :mod:`showc.io.mcap_read` (the file
layout: :mod:`showc.io.contract`, its metadata: :mod:`showc.io.metadata`), CSV
:mod:`showc.io.csv`, NPZ :mod:`showc.io.npz`, attachments :mod:`showc.io.attachments`.
"""

from __future__ import annotations

from showc.io.attachments import extract_attachments
from showc.io.contract import (
    CHUNK_SIZE,
    FLIGHTPLAN_MEDIA_TYPE,
    FORMAT_VERSION,
    FRAME_ID,
    MCAP_MAGIC,
    METADATA_NAME,
    PLAN_ATTACHMENT,
    POINT_STRIDE,
    SCENE_TOPIC,
    TOPIC,
)
from showc.io.csv import write_csv
from showc.io.mcap_read import ReadLimits, read_mcap
from showc.io.mcap_write import write_mcap
from showc.io.npz import write_npz
from showc.io.recording import Recording

__all__ = [
    "CHUNK_SIZE",
    "FLIGHTPLAN_MEDIA_TYPE",
    "FORMAT_VERSION",
    "FRAME_ID",
    "MCAP_MAGIC",
    "METADATA_NAME",
    "PLAN_ATTACHMENT",
    "POINT_STRIDE",
    "SCENE_TOPIC",
    "TOPIC",
    "ReadLimits",
    "Recording",
    "extract_attachments",
    "read_mcap",
    "write_csv",
    "write_mcap",
    "write_npz",
]
