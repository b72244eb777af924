"""NPZ files: the deterministic writer, the bounded reader and the flight plan in both.

``write_npz`` exports a show's frames (and its plan) for NumPy users. An MCAP carries its
flight plan as an NPZ attachment (``showc/flightplan.npz``): :func:`plan_npz` writes it,
:func:`plan_from_npz` reads it back from an untrusted file with :func:`read_npz`, which
checks the sizes the zip directory states against a budget before anything is
decompressed and reads each member with that limit, so a deflate bomb or a header that
lies costs at most the budget.
"""

from __future__ import annotations

import io
import os
import zipfile
import zlib
from collections.abc import Mapping
from pathlib import Path
from typing import BinaryIO

import numpy as np

from showc.io.atomic import atomic_path
from showc.model import FlightPlan
from showc.model.errors import InputError
from showc.model.frames import Frames, check_frames

_NPZ_DATE = (1980, 1, 1, 0, 0, 0)  # fixed zip member date: deterministic NPZ files
_NPY_HEADER = 1024  # bytes a .npy header may take


def write_npz_stream(stream: BinaryIO, arrays: Mapping[str, np.ndarray]) -> None:
    """``arrays`` as a deterministic NPZ (deflated, fixed member dates, no pickles)."""
    with zipfile.ZipFile(stream, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key, value in arrays.items():
            info = zipfile.ZipInfo(f"{key}.npy", date_time=_NPZ_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            with zf.open(info, "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(value), allow_pickle=False)


def plan_arrays(plan: FlightPlan) -> dict[str, np.ndarray]:
    """The plan as arrays: ``times`` (K,) f8 s, ``positions`` (K, N, 3) f8 m, ``colors``
    (K, N, 4) u1 RGBA, ``labels`` (K,) unicode."""
    labels = [str(s) for s in plan.labels]
    return {
        "times": np.asarray(plan.times, dtype=np.float64),
        "positions": np.asarray(plan.positions, dtype=np.float64),
        "colors": np.asarray(plan.colors, dtype=np.uint8),
        "labels": np.array(labels, dtype=f"<U{max([1, *map(len, labels)])}"),
    }


def plan_npz(plan: FlightPlan) -> bytes:
    """The flight-plan attachment: :func:`plan_arrays` as deterministic NPZ bytes."""
    buf = io.BytesIO()
    write_npz_stream(buf, plan_arrays(plan))
    return buf.getvalue()


def write_npz(data: Frames, path: str | os.PathLike[str]) -> None:
    """Write ``times (T,) s, positions (T, N, 3) float32 m, colors (T, N, 4) uint8`` to NPZ.

    The plan's keyframes are added as ``plan_times``, ``plan_positions``, ``plan_colors``,
    ``plan_labels`` (:func:`plan_arrays`); ``name`` is a 0-d string. The file is
    deterministic (fixed member dates) and written atomically.
    """
    times, positions, colors = check_frames(data.times, data.positions, data.colors)
    arrays: dict[str, np.ndarray] = {
        "name": np.array(str(data.name)),
        "times": times,
        "positions": positions.astype(np.float32, copy=False),
        "colors": colors,
    }
    arrays.update({f"plan_{k}": v for k, v in plan_arrays(data.plan).items()})
    with atomic_path(Path(path)) as tmp, open(tmp, "wb") as f:
        write_npz_stream(f, arrays)


# --------------------------------------------------------------------------- bounded read


class NpzTooLarge(ValueError):
    """A member of an NPZ would decompress to more than it may: ``key``, ``size`` bytes."""

    def __init__(self, key: str, size: int, limit: int) -> None:
        self.key, self.size, self.limit = key, size, limit
        super().__init__(
            f"{key!r} decompresses to {size} bytes, more than the {limit} this file can "
            "need: refusing a compression bomb"
        )


def read_npz(data: bytes, limits: Mapping[str, int], *, budget: int) -> dict[str, np.ndarray]:
    """The arrays ``limits`` names (``{key: max bytes of key.npy}``) from the NPZ ``data``.

    Nothing is decompressed before the zip directory's sizes pass: each member at most its
    limit, all together at most ``budget`` bytes. Each member is then read with that limit
    (a header that understates a size cannot make it read more), parsed as a ``.npy``
    without pickles, and its stated shape must match its bytes. Raises ``ValueError`` with
    a one-line reason.
    """
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise ValueError(f"not an NPZ archive ({exc})") from None
    with zf:
        infos = {i.filename: i for i in zf.infolist()}
        total = 0
        for key, limit in limits.items():
            info = infos.get(f"{key}.npy")
            if info is None:
                raise ValueError(f"no {key!r} array")
            if info.compress_type not in (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED):
                raise ValueError(f"{key!r} is compressed with an unsupported method")
            total += info.file_size
            if info.file_size > limit or total > budget:
                raise NpzTooLarge(key, info.file_size, min(limit, budget - total + info.file_size))
        out = {}
        for key, limit in limits.items():
            try:
                with zf.open(f"{key}.npy") as member:
                    raw = member.read(limit + 1)
            except (zipfile.BadZipFile, zlib.error, OSError, EOFError, RuntimeError) as exc:
                raise ValueError(f"{key!r} cannot be read ({exc})") from None
            if len(raw) > limit:
                raise ValueError(f"{key!r} holds more bytes than its header states")
            out[key] = _npy(raw, key)
        return out


def _npy(raw: bytes, key: str) -> np.ndarray:
    """A ``.npy`` file's array from its bytes (a copy); its header must match its size."""
    buf = io.BytesIO(raw)
    fmt = np.lib.format
    try:
        version = fmt.read_magic(buf)
        if version == (1, 0):
            shape, fortran, dtype = fmt.read_array_header_1_0(buf)
        elif version == (2, 0):
            shape, fortran, dtype = fmt.read_array_header_2_0(buf)
        else:
            raise ValueError(f"unsupported .npy version {version}")
    except (ValueError, SyntaxError, TypeError, OverflowError) as exc:
        raise ValueError(f"{key!r} is not a .npy array ({exc})") from None
    if dtype.hasobject or dtype.itemsize == 0:
        raise ValueError(f"{key!r} has an unsupported array type {dtype}")
    count = 1
    for d in shape:
        count *= int(d)
    body = len(raw) - buf.tell()
    if count * dtype.itemsize != body:
        raise ValueError(f"{key!r} states shape {shape} but holds {body} bytes")
    flat = np.frombuffer(raw, dtype=dtype, offset=buf.tell(), count=count)
    if fortran:
        return flat.reshape(shape[::-1]).T.copy()
    return flat.reshape(shape).copy()


def plan_from_npz(
    data: bytes, n: int, frames: int, slack: int, budget: int, where: str
) -> FlightPlan:
    """The flight-plan attachment ``data`` of a file with ``n`` drones and ``frames`` frames:
    at most ``frames + slack`` keyframes, decompressed within ``budget`` bytes; else
    ``InputError(where, ...)``. Its shape against the frames is checked by the caller."""
    max_keyframes = frames + slack
    k = max_keyframes
    limits = {
        "times": k * 8 + _NPY_HEADER,  # (K,) float64
        "positions": k * n * 24 + _NPY_HEADER,  # (K, N, 3) float64
        "colors": k * n * 4 + _NPY_HEADER,  # (K, N, 4) uint8
        "labels": budget,
    }
    too_many = f"a file of {frames} frames has at most {max_keyframes} (frames + {slack})"
    try:
        z = read_npz(data, limits, budget=budget)
    except NpzTooLarge as exc:
        if exc.key == "times" and exc.size > limits["times"]:
            keyframes = (exc.size - 128) // 8
            raise InputError(
                where, f"flight plan has about {keyframes} keyframes; {too_many}"
            ) from None
        raise InputError(where, f"flight plan attachment: {exc}") from None
    except ValueError as exc:
        raise InputError(where, f"flight plan attachment: {exc}") from None
    kinds = {"times": "fiu", "positions": "fiu", "colors": "u", "labels": "US"}
    for key, allowed in kinds.items():
        if z[key].dtype.kind not in allowed:
            raise InputError(where, f"flight plan attachment: {key!r} has type {z[key].dtype}")
    if z["times"].ndim != 1 or z["times"].size > max_keyframes:
        raise InputError(where, f"flight plan has {z['times'].size} keyframes; {too_many}")
    return FlightPlan(
        times=z["times"].astype(np.float64),
        positions=z["positions"].astype(np.float64),
        colors=z["colors"],
        labels=tuple(str(s) for s in z["labels"].reshape(-1)),
    )
