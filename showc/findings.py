"""Causes first: which findings explain which (moved to :mod:`showc.model.causes`).

The grouping is pure record logic that the report renderers, the CLI and the preview
share, so it lives at the model layer; this module keeps the old import path.
"""

from showc.model.causes import (
    TIMING,
    Cause,
    by_check,
    explains,
    group_by_cause,
    printable,
    transition_ends,
    windows_of,
)

__all__ = [
    "TIMING",
    "Cause",
    "by_check",
    "explains",
    "group_by_cause",
    "printable",
    "transition_ends",
    "windows_of",
]
