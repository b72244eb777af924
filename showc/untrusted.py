"""Files that come from someone else: moved to :mod:`showc.io` (old import path kept).

Safe extraction of an MCAP's attachments is :mod:`showc.io.attachments`, the bounded NPZ
reader :func:`showc.io.npz.read_npz`.
"""

from __future__ import annotations

from showc.io.attachments import (
    ASSET_SUFFIXES,
    MAX_DEPTH,
    MAX_NAME_BYTES,
    SHOW_SUFFIXES,
    extract_files,
    name_problem,
)
from showc.io.npz import NpzTooLarge, read_npz

__all__ = [
    "ASSET_SUFFIXES",
    "MAX_DEPTH",
    "MAX_NAME_BYTES",
    "SHOW_SUFFIXES",
    "NpzTooLarge",
    "extract_files",
    "name_problem",
    "read_npz",
]
