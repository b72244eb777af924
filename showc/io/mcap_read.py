"""Read a showc MCAP file back (layout: :mod:`showc.io.contract`), trusting nothing in it.

One of the two modules of showc that import ``mcap`` / ``mcap_protobuf`` (the other
writes). An MCAP may come from anyone: every cost is bounded before the work starts
(:class:`ReadLimits`): the metadata's counts before allocating, the chunks' decompressed
sizes before decompressing, the flight plan's NPZ before inflating. Every byte is covered
by a CRC, the frames must lie on the time grid, the limits and the flight plan are
validated as strictly as a show file's.
"""

from __future__ import annotations

import os
import stat
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

import numpy as np

from showc.io import metadata
from showc.io.contract import (
    FLIGHTPLAN_MEDIA_TYPE,
    FORMAT,
    FORMAT_VERSION,
    FRAME_OVERHEAD,
    MCAP_MAGIC,
    METADATA_NAME,
    PLAN_ATTACHMENT,
    POINT_DTYPE,
    POINT_FIELDS,
    POINT_STRIDE,
    TIME_TOLERANCE_NS,
    TOPIC,
    grid_problem,
)
from showc.io.npz import plan_from_npz
from showc.io.recording import Recording
from showc.model.errors import InputError
from showc.model.frames import check_plan

if TYPE_CHECKING:
    from mcap.summary import Summary


@dataclass(frozen=True)
class ReadLimits:
    """What reading one MCAP may cost, checked before the work starts (an MCAP may come
    from anyone, and a few kB of zstd or deflate can claim gigabytes).

    ``max_drones`` as in a show file (``parse.MAX_DRONES``); ``max_frames`` the longest
    show (``land`` <= 1e5 s) at the highest export rate (100 Hz); ``max_frame_bytes`` the
    frames' positions, T x N x 12 bytes, the simulator's own cap
    (``SimSettings.max_position_bytes``), so whatever showc writes it reads back.
    ``max_expansion``: everything decompressed (chunks, flight plan) at most this many
    times the file's size plus ``expansion_allowance`` bytes (simulated shows expand
    2-4x; synthetic frames held bit-identical about 100x). ``max_formations``: what a
    1 MiB show file can hold (>= 35 bytes each).
    ``keyframe_slack``: the flight plan may have at most frames + this many keyframes
    (the verifier works per keyframe: more keyframes than frames would cost more than
    the frames; the slack leaves room for a few formations closer together than a frame
    interval at a very low export rate). ``time_tolerance_ns``: how far a frame may lie
    from its time ``k / frame_rate``.
    """

    max_drones: int = 50_000
    max_frames: int = 10_000_001
    max_frame_bytes: int = 16 << 30
    max_expansion: float = 256.0
    expansion_allowance: int = 1 << 20
    max_formations: int = 30_000
    keyframe_slack: int = 64
    time_tolerance_ns: int = TIME_TOLERANCE_NS


def read_mcap(path: str | os.PathLike[str], limits: ReadLimits = ReadLimits()) -> Recording:
    """Read a showc MCAP file back into a :class:`Recording`.

    Raises ``InputError(path, message)`` with a one-line reason for a missing, empty,
    truncated, corrupted or non-showc file, one that is not a regular file (a FIFO would
    block, a device never end), one whose frames are not at the frame rate its metadata
    states, and one that would cost more than ``limits`` allow.
    """
    p = Path(path)
    where = str(p)
    try:
        f = _open_regular(p, where)
        with f:
            return _read(f, where, limits)
    except InputError:
        raise
    except FileNotFoundError:
        raise InputError(where, "no such file") from None
    except IsADirectoryError:
        raise InputError(where, "is a directory, not an MCAP file") from None
    except OSError as exc:
        raise InputError(where, f"cannot read: {exc.strerror or exc}") from None
    except MemoryError:
        raise InputError(where, "too large to read into this machine's memory") from None
    except Exception as exc:  # noqa: BLE001 - damaged files make the readers raise anything
        reason = str(exc).splitlines()[0] if str(exc) else ""
        raise InputError(
            where,
            f"corrupted MCAP file ({type(exc).__name__}{': ' + reason if reason else ''})",
        ) from None


def _not_regular(mode: int) -> str | None:
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return "is a directory, not an MCAP file"
    if stat.S_ISFIFO(mode):
        return "is a FIFO (named pipe), not an MCAP file: give a regular file"
    if stat.S_ISSOCK(mode):
        return "is a socket, not an MCAP file: give a regular file"
    return "is a device, not an MCAP file: give a regular file"


def _open_regular(p: Path, where: str) -> BinaryIO:
    """``p`` opened for reading, refused unless a regular file: checked before opening
    (opening a FIFO blocks) and again on the open file, opened without blocking."""
    problem = _not_regular(os.stat(p).st_mode)
    if problem:
        raise InputError(where, problem)
    fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    try:
        problem = _not_regular(os.fstat(fd).st_mode)
        if problem:
            raise InputError(where, problem)
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def _crc32(f: BinaryIO, start: int, stop: int) -> int:
    """CRC-32 of bytes [start, stop) of ``f``, read in 4 MiB blocks."""
    f.seek(start)
    crc, left = 0, stop - start
    while left > 0:
        block = f.read(min(left, 4 << 20))
        if not block:
            break
        crc = zlib.crc32(block, crc)
        left -= len(block)
    return crc


def _check_crcs(f: BinaryIO, size: int, where: str) -> int:
    """Check the footer, the summary CRC and the data section (its records and its CRC);
    return the number of chunk records in the data section.

    The mcap package parses the records (``Footer``, ``DataEnd``, ``StreamReader``) and
    checks the data-section CRC in its linear pass, but it never checks the footer's
    summary CRC (its seeking reader reads the summary unchecked), so that one is computed
    here. With the chunk CRCs the reader checks, every byte of the file is covered.
    """
    from mcap.data_stream import ReadDataStream
    from mcap.opcode import Opcode
    from mcap.reader import FOOTER_SIZE
    from mcap.records import Chunk, DataEnd, Footer
    from mcap.stream_reader import CRCValidationError, StreamReader

    footer_at = size - len(MCAP_MAGIC) - FOOTER_SIZE
    if footer_at < len(MCAP_MAGIC):
        raise InputError(where, "truncated MCAP file (too short for a footer)")
    f.seek(footer_at)
    stream = ReadDataStream(f)
    if stream.read1() != Opcode.FOOTER or stream.read8() != FOOTER_SIZE - 9:
        raise InputError(where, "corrupted MCAP file (bad footer record)")
    footer = Footer.read(stream)
    if footer.summary_start > footer_at:
        raise InputError(where, "corrupted MCAP file (bad footer record)")
    crc = footer.summary_crc
    if footer.summary_start and crc and _crc32(f, footer.summary_start, size - 12) != crc:
        raise InputError(where, "corrupted MCAP file (summary section CRC mismatch)")
    f.seek(0)
    chunks = 0
    records = StreamReader(f, emit_chunks=True, validate_crcs=True, record_size_limit=size)
    try:
        for record in records.records:
            if isinstance(record, DataEnd):
                return chunks
            chunks += isinstance(record, Chunk)
    except CRCValidationError:
        raise InputError(where, "corrupted MCAP file (data section CRC mismatch)") from None
    raise InputError(where, "corrupted MCAP file (no data section end record)")


def _check_chunks(
    f: BinaryIO, summary: Summary, chunks: int, budget: tuple[int, str], where: str
) -> int:
    """Bytes all chunks decompress to, checked before any is: at most ``budget`` (bytes,
    what bounds them), each
    chunk's zstd frame no larger than its index states (zstd trusts the frame, not the
    index), compression zstd or none; every chunk in the file indexed. Returns the total."""
    import zstandard
    from mcap.data_stream import ReadDataStream
    from mcap.opcode import Opcode
    from mcap.records import Chunk

    indexes = summary.chunk_indexes
    if chunks != len(indexes):
        raise InputError(where, f"summary indexes {len(indexes)} chunks, the file holds {chunks}")
    total = 0
    for ci in indexes:
        if ci.compression not in ("zstd", ""):
            raise InputError(where, f"chunks compressed with {ci.compression!r}; showc reads zstd")
        total += ci.uncompressed_size
    if total > budget[0]:
        raise InputError(
            where,
            f"chunks decompress to {total} bytes, more than the {budget[0]} this file can "
            f"need ({budget[1]}): refusing a compression bomb",
        )
    for ci in indexes:
        f.seek(ci.chunk_start_offset)
        rec = ReadDataStream(f)
        if rec.read1() != Opcode.CHUNK:
            raise InputError(where, "corrupted MCAP file (a chunk index points at no chunk)")
        rec.read8()  # record length
        chunk = Chunk.read(rec)  # the compressed bytes: at most the file's size
        size = chunk.uncompressed_size
        if size != ci.uncompressed_size or chunk.compression != ci.compression:
            raise InputError(where, "corrupted MCAP file (a chunk disagrees with its index)")
        if chunk.compression == "zstd":
            content = zstandard.frame_content_size(chunk.data[:18])
            if content > size:  # -1 when unknown: zstd then stops at the stated size
                raise InputError(
                    where, f"a chunk decompresses to {content} bytes, its index states {size}"
                )
    return total


def _read(f: BinaryIO, where: str, limits: ReadLimits) -> Recording:
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    head = f.read(len(MCAP_MAGIC))
    if not head:
        raise InputError(where, "empty file, not an MCAP file")
    if head != MCAP_MAGIC:
        raise InputError(where, "not an MCAP file (bad magic bytes)")
    size = f.seek(0, os.SEEK_END)
    f.seek(size - len(MCAP_MAGIC))
    if size < 2 * len(MCAP_MAGIC) or f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
        raise InputError(where, "truncated MCAP file (no footer: the write did not finish)")
    n_chunks = _check_crcs(f, size, where)
    f.seek(0)

    reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
    summary = reader.get_summary()
    if summary is None:
        raise InputError(where, "MCAP file has no summary section")
    meta = next((m.metadata for m in reader.iter_metadata() if m.name == METADATA_NAME), None)
    if meta is None or meta.get("format") != FORMAT:
        raise InputError(where, f"not a showc MCAP file (no '{METADATA_NAME}' metadata record)")
    version = metadata.count(meta, "format_version", where)
    if version > FORMAT_VERSION:
        raise InputError(
            where,
            f"written by a newer showc (format {version}; this showc reads up to {FORMAT_VERSION})",
        )
    n = metadata.count(meta, "drones", where)
    frames = metadata.count(meta, "frames", where)
    if n < 1 or frames < 1:
        raise InputError(where, f"metadata announces {n} drones and {frames} frames")
    if (
        n > limits.max_drones
        or frames > limits.max_frames
        or frames * n * 12 > limits.max_frame_bytes
    ):
        raise InputError(
            where,
            f"the metadata announces {frames} frames of {n} drones; showc reads at most "
            f"{limits.max_drones} drones, {limits.max_frames} frames and "
            f"{limits.max_frame_bytes >> 30} GiB of positions",
        )
    rate = metadata.stated_rate(meta, frames, where)
    n_formations = metadata.formation_count(meta, limits.max_formations, where)
    stats = summary.statistics
    if stats is not None and stats.channel_message_counts:  # before allocating (T, N, 3)
        ids = [i for i, ch in summary.channels.items() if ch.topic == TOPIC]
        count = sum(stats.channel_message_counts.get(i, 0) for i in ids)
        if count != frames:
            raise InputError(where, f"{count} frames on {TOPIC}, the metadata announces {frames}")
    budget = int(limits.max_expansion * size) + limits.expansion_allowance
    scene = limits.expansion_allowance + 512 * n_formations + len(meta.get("formations", ""))
    needed = frames * (n * POINT_STRIDE + FRAME_OVERHEAD) + scene
    bound = (
        (needed, f"its {frames} frames of {n} drones")
        if needed <= budget
        else (budget, f"{limits.max_expansion:g}x its size")
    )
    unpacked = _check_chunks(f, summary, n_chunks, bound, where)

    attachments: dict[str, bytes] = {}
    plan_npz = None
    for a in reader.iter_attachments():
        if a.media_type == FLIGHTPLAN_MEDIA_TYPE:
            plan_npz = a.data
        else:
            attachments[a.name] = bytes(a.data)
    if plan_npz is None:
        raise InputError(where, f"showc MCAP file lacks its flight plan ({PLAN_ATTACHMENT})")
    plan = plan_from_npz(
        plan_npz, n, frames, limits.keyframe_slack, max(0, budget - unpacked), where
    )

    times_ns = np.empty(frames, dtype=np.int64)
    positions = np.empty((frames, n, 3), dtype=np.float32)
    colors = np.empty((frames, n, 4), dtype=np.uint8)
    expected = list(POINT_FIELDS)
    k = 0
    for _schema, _channel, message, msg in reader.iter_decoded_messages(
        topics=[TOPIC], log_time_order=True
    ):
        if k >= frames:
            raise InputError(where, f"more than the {frames} frames the metadata announces")
        layout = [(fl.name, fl.offset) for fl in msg.fields]
        if layout != expected or msg.point_stride != POINT_STRIDE:
            raise InputError(where, f"frame {k} has an unexpected point layout {layout}")
        if len(msg.data) != n * POINT_STRIDE:
            raise InputError(
                where, f"frame {k} has {len(msg.data) // POINT_STRIDE} points, not {n}"
            )
        pts = np.frombuffer(msg.data, dtype=POINT_DTYPE)
        positions[k] = pts["p"]
        colors[k] = pts["c"]
        times_ns[k] = message.log_time
        k += 1
    if k != frames:
        raise InputError(where, f"{k} frames on {TOPIC}, the metadata announces {frames}")
    if times_ns[0] < 0 or np.any(np.diff(times_ns) <= 0):
        bad = int(np.argmax(np.diff(times_ns) <= 0)) + 1 if frames > 1 else 0
        raise InputError(
            where, f"frame {bad} at {times_ns[bad] / 1e9:g} s: frame times must strictly increase"
        )
    problem = grid_problem(times_ns, rate, limits.time_tolerance_ns)
    if problem:
        raise InputError(where, problem)

    recorded = metadata.limits_of(meta, where)
    planning = metadata.findings_of(meta, where)
    try:  # a plan that stops early would let `check` skip the schedule
        check_plan(plan, times_ns / 1e9)
        if plan.positions.shape[1] != n or plan.colors.shape != (*plan.positions.shape[:2], 4):
            raise InputError(None, f"flight plan is not for {n} drones")
    except InputError as exc:
        raise InputError(where, f"{exc.message} (flight plan attachment)") from None
    return Recording(
        name=meta.get("name", ""),
        limits=recorded,
        plan=plan,
        times=times_ns / 1e9,
        positions=positions,
        colors=colors,
        metadata=dict(meta),
        attachments=attachments,
        findings=planning,
    )
