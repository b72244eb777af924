"""Skybrush CSV exports: a folder or ZIP of per-drone ``Time_msec,x,y,z,Red,Green,Blue``.

Each file (``NAME.csv``, one per drone, sorted by name) is the drone's samples: time in
ms, position in Skybrush's show axes (NWU, as in a ``.skyc``; mapped to showc's ENU), and
colour 0..255. Between samples the drone flies straight and its colour fades linearly.
The same bounds as a ``.skyc`` apply before anything is parsed: file count (5,000 drones),
sizes, ZIP ratios; rows must be finite with times strictly increasing.
"""

from __future__ import annotations

import io
import os
import zipfile
from pathlib import Path

import numpy as np

from showc.io.skyc_read import (
    MAX_FILE,
    MAX_MEMBER_BYTES,
    MAX_RATIO,
    MAX_TOTAL_BYTES,
    Flown,
    SkycFormatError,
    share_pieces,
)
from showc.io.skyc_write import MAX_DRONES
from showc.model.errors import InputError
from showc.model.limits import Limits
from showc.verify.bezier import elevate

HEADER = ["time_msec", "x", "y", "z", "red", "green", "blue"]


def _files(p: Path) -> list[tuple[str, bytes]]:
    if p.is_dir():
        names = sorted(q for q in p.iterdir() if q.suffix.lower() == ".csv" and q.is_file())
        if len(names) > MAX_DRONES:
            raise InputError(str(p), f"{len(names)} CSV files, more than {MAX_DRONES} drones")
        total = 0
        out = []
        for q in names:
            size = q.stat().st_size
            total += size
            if size > MAX_MEMBER_BYTES or total > MAX_TOTAL_BYTES:
                raise InputError(str(q), "CSV files larger than showc reads")
            out.append((q.name, q.read_bytes()))
        return out
    if p.stat().st_size > MAX_FILE:
        raise InputError(str(p), "larger than showc reads")
    if not zipfile.is_zipfile(p):
        raise InputError(str(p), "not a ZIP archive or a folder of Skybrush CSV files")
    try:
        zf = zipfile.ZipFile(p)
        infos = [i for i in zf.infolist() if i.filename.lower().endswith(".csv") and not i.is_dir()]
    except (zipfile.BadZipFile, OSError, ValueError) as e:
        raise InputError(str(p), f"damaged ZIP archive ({e})") from None
    if len(infos) > MAX_DRONES:
        raise InputError(str(p), f"{len(infos)} CSV files, more than {MAX_DRONES} drones")
    total = sum(i.file_size for i in infos)
    if total > MAX_TOTAL_BYTES:
        raise InputError(str(p), f"{total} bytes uncompressed, more than {MAX_TOTAL_BYTES}")
    out = []
    for i in sorted(infos, key=lambda i: i.filename):
        if i.file_size > 1 << 20 and i.file_size > MAX_RATIO * max(i.compress_size, 1):
            raise InputError(str(p), f"{i.filename}: compressed beyond {MAX_RATIO}:1, a zip bomb")
        try:
            with zf.open(i) as f:
                data = f.read(i.file_size + 1)
        except (zipfile.BadZipFile, OSError, ValueError, NotImplementedError) as e:
            raise InputError(str(p), f"{i.filename}: cannot be read ({e})") from None
        if len(data) > i.file_size:
            raise InputError(str(p), f"{i.filename}: longer than its header says")
        out.append((i.filename.rsplit("/", 1)[-1], data))
    return out


def _parse(name: str, data: bytes, where: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    text = data.decode("utf-8-sig", errors="replace")
    head, _, body = text.partition("\n")
    cols = [c.strip().lower() for c in head.strip().split(",")]
    if cols[:7] != HEADER:
        raise InputError(f"{where}/{name}", "header should be Time_msec,x,y,z,Red,Green,Blue")
    try:
        a = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2, usecols=range(7))
    except ValueError as e:
        raise InputError(f"{where}/{name}", f"not numbers ({str(e).splitlines()[0]})") from None
    if a.shape[0] == 0:
        raise InputError(f"{where}/{name}", "no rows")
    if not np.isfinite(a).all():
        r = int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0])
        raise InputError(f"{where}/{name}:{r + 2}", "NaN or infinity")
    t = a[:, 0] / 1000.0
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        r = int(bad[0]) + 1
        raise InputError(
            f"{where}/{name}:{r + 2}",
            f"time does not increase ({a[r, 0]:g} ms after {a[r - 1, 0]:g} ms)",
        )
    return t, a[:, 1:4], np.clip(a[:, 4:7], 0, 255)


def read_skybrush_csv(path: str | os.PathLike[str]) -> Flown:
    """The show of a Skybrush CSV export (folder or ZIP): straight segments between samples,
    showc's default limits (the format states none)."""
    p = Path(path)
    files = _files(p)
    if not files:
        raise InputError(str(p), "no .csv files")
    per, lights, names = [], [], []
    for name, data in files:
        t, x, c = _parse(name, data, str(p))
        if len(t) == 1:
            t, x, c = np.r_[t, t + 1.0], np.r_[x, x], np.r_[c, c]
        segs = elevate(np.stack([x[:-1], x[1:]], axis=1))
        per.append((t, segs))
        rows = np.concatenate([t[:-1, None], t[1:, None], c[:-1], c[1:]], axis=1)
        lights.append(rows)
        names.append(name.rsplit(".", 1)[0])
    try:
        pieces = share_pieces(per)
    except SkycFormatError as e:  # too many pieces to check
        raise InputError(str(p), str(e)) from None
    return Flown(p.name, pieces, lights, Limits(), [], names, {})


__all__ = ["read_skybrush_csv"]
