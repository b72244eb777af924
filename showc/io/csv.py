"""One CSV per drone (``drone_0000.csv``...): ``t_ms,x,y,z,r,g,b``, formatted with numpy.

The decimal text of a whole batch of drones is built at once as a byte matrix
(:func:`_decimal_chars`), never value by value in Python.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from showc.io.atomic import staging_dir
from showc.model.errors import InputError
from showc.model.frames import FrameArrays, check_frames

_PAD = 0  # filler byte of the fixed-width text matrix, removed before writing
_CSV_BATCH_BYTES = 64 << 20  # text built per batch of drones


def _decimal_chars(v: np.ndarray, decimals: int) -> np.ndarray:
    """Fixed-point text of integers ``v`` (any shape S) scaled by 10**-decimals.

    Returns uint8 (W, *S), character-major: ASCII digits with an optional '-' and '.', left-padded with
    ``_PAD`` bytes (no leading zeros, no negative zero). Vectorised: no per-value Python.
    """
    v = np.asarray(v)
    a = np.abs(v)
    top = int(a.max(initial=0))
    a = np.ascontiguousarray(a, dtype=np.int32 if top < 2**31 else np.int64)
    n_int = max(1, len(str(top // 10**decimals)))  # integer digits of the widest value
    n_dig = n_int + decimals
    dot = 1 if decimals else 0
    width = 1 + n_dig + dot  # sign slot, integer digits, '.', decimals
    chars = np.empty((width, *v.shape), dtype=np.uint8)
    chars[0] = _PAD
    if dot:
        chars[1 + n_int] = ord(".")
    n_lead = np.zeros(v.shape, dtype=np.int8)  # leading zeros of the integer part
    q = a
    for k in range(n_dig):  # least significant digit first
        j = n_dig - 1 - k  # this digit's place from the left, 0-based
        col = width - 1 - k if k < decimals else width - 1 - k - dot
        lead = q == 0 if j < n_int - 1 else None  # q == a // 10**k: nothing left here
        q, digit = np.divmod(q, 10)
        chars[col] = digit + 48
        if lead is not None:
            chars[col][lead] = _PAD
            n_lead += lead
    neg = v < 0
    if neg.any():
        idx = np.nonzero(neg)
        # The sign goes just left of the first significant digit (column n_lead).
        chars[(n_lead[idx].astype(np.intp), *idx)] = ord("-")
    return chars


def _csv_rows(shape: tuple[int, int], fields: list[np.ndarray]) -> np.ndarray:
    """CSV text as uint8 (B, T, W) from character-major fields, each (w, B or 1, T)."""
    width = sum(f.shape[0] + 1 for f in fields)
    rows = np.empty((width, *shape), dtype=np.uint8)  # character-major while filling
    at = 0
    for f in fields:
        w = f.shape[0]
        rows[at : at + w] = f
        rows[at + w] = ord(",")
        at += w + 1
    rows[-1] = ord("\n")
    return rows.transpose(1, 2, 0)


def write_csv(data: FrameArrays, directory: str | os.PathLike[str]) -> list[Path]:
    """Write one CSV per drone into ``directory`` (created if needed); return the paths.

    ``data`` has ``times (T,) s``, ``positions (T, N, 3) m`` and ``colors (T, N, 4)``
    uint8 (a compiled show, a recording...). Files are ``drone_0000.csv``... with
    the header ``t_ms,x,y,z,r,g,b``: time in integer ms, position in m rounded to the mm
    (three decimals), colour 0-255 (alpha is not written). The text is built with numpy
    for a batch of drones at once; all files go to a staging folder inside ``directory``
    first (:func:`showc.io.atomic.staging_dir`) and are moved in only once every one is
    written, so an error, Ctrl-C or SIGTERM while writing leaves no partial CSV (existing
    files of the same names stay as they were).
    """
    times, positions, colors = check_frames(data.times, data.positions, data.colors)
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(str(directory), f"cannot create folder: {exc.strerror or exc}") from None
    t_ms = np.rint(times * 1000.0).astype(np.int64)
    t, n = positions.shape[:2]
    width = max(4, len(str(n - 1)))
    out = [directory / f"drone_{i:0{width}d}.csv" for i in range(n)]
    header = b"t_ms,x,y,z,r,g,b\n"
    t_chars = _decimal_chars(t_ms, 0)  # (w, T): the same time column in every file
    batch = max(1, _CSV_BATCH_BYTES // max(1, 80 * t))
    with staging_dir(directory) as tmpdir:
        for b0 in range(0, n, batch):  # batches of drones; each batch is formatted at once
            b1 = min(n, b0 + batch)
            pos = positions[:, b0:b1, :].transpose(1, 2, 0)  # (B, 3, T)
            mm = np.rint(pos.astype(np.float64) * 1000.0).astype(np.int64)
            rgb = np.ascontiguousarray(colors[:, b0:b1, :3].transpose(1, 2, 0))  # (B, 3, T)
            fields = [t_chars[:, None, :]]
            fields += [_decimal_chars(mm[:, c], 3) for c in range(3)]
            fields += [_decimal_chars(rgb[:, c], 0) for c in range(3)]
            text = np.ascontiguousarray(_csv_rows((b1 - b0, t), fields)).reshape(b1 - b0, -1)
            for i in range(b0, b1):  # one file per drone: this loop only writes files
                row = text[i - b0]
                (tmpdir / out[i].name).write_bytes(header + row[row != _PAD].tobytes())
        for target in out:
            os.replace(tmpdir / target.name, target)
    return out
