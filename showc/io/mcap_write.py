"""Write a show to a showc MCAP file (layout: :mod:`showc.io.contract`).

One of the two modules of showc that import ``foxglove`` (the other reads). The file is
byte-deterministic: single-threaded zstd, no wall clock, metadata and attachments in a
fixed order. It is written atomically (:func:`showc.io.atomic.atomic_path`).
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from showc.io import metadata
from showc.io.atomic import atomic_path
from showc.io.attachments import collect, media_type
from showc.io.contract import (
    CHUNK_SIZE,
    FLIGHTPLAN_MEDIA_TYPE,
    FRAME_ID,
    METADATA_NAME,
    PLAN_ATTACHMENT,
    POINT_DTYPE,
    POINT_FIELDS,
    POINT_STRIDE,
    SCENE_TOPIC,
    TIME_TOLERANCE_NS,
    TOPIC,
    grid_problem,
)
from showc.io.npz import plan_npz
from showc.io.outputs import Output, refuse_overwriting_inputs, show_inputs
from showc.model import FlightPlan, Show
from showc.model.errors import InputError
from showc.model.frames import FrameError, Frames, check_frames

if TYPE_CHECKING:
    from foxglove.messages import PackedElementField, SceneUpdate, Timestamp


class _Collect(logging.Handler):
    def __init__(self, out: list[str]) -> None:
        super().__init__(logging.WARNING)
        self.out = out

    def emit(self, record: logging.LogRecord) -> None:
        if len(self.out) < 10:
            self.out.append(record.getMessage())


@contextlib.contextmanager
def _writer_errors() -> Iterator[list[str]]:
    """Errors the foxglove SDK logs while writing (it logs a failed write per message, e.g.
    951 lines for a full disk, instead of raising): collected, not printed."""
    log = logging.getLogger("foxglove")
    errors: list[str] = []
    handler = _Collect(errors)
    propagate = log.propagate
    log.addHandler(handler)
    log.propagate = False
    try:
        yield errors
    finally:
        log.removeHandler(handler)
        log.propagate = propagate


def _time_ns(times: np.ndarray) -> np.ndarray:
    """Show times (T,) s -> (T,) int64 ns, strictly increasing."""
    ns = np.rint(times * 1e9).astype(np.int64)
    if ns.size > 1 and not np.all(np.diff(ns) > 0):
        raise FrameError("frame times must be strictly increasing (at 1 ns resolution)")
    return ns


def _point_fields() -> list[PackedElementField]:
    from foxglove.messages import PackedElementField
    from foxglove.messages import PackedElementFieldNumericType as T

    kinds = {"x": T.Float32, "y": T.Float32, "z": T.Float32}  # the colours: uint8
    return [
        PackedElementField(name=n, offset=o, type=kinds.get(n, T.Uint8)) for n, o in POINT_FIELDS
    ]


def _timestamp(ns: int) -> Timestamp:
    from foxglove.messages import Timestamp

    return Timestamp(sec=int(ns // 1_000_000_000), nsec=int(ns % 1_000_000_000))


def _scene_update(show: Show, plan: FlightPlan) -> SceneUpdate:
    """The small `/showc/scene` message: home-grid pad and formation labels."""
    from foxglove import messages as m

    home = np.asarray(plan.positions[0], dtype=np.float64)  # (N, 3) home slots, m
    lo, hi = home.min(axis=0), home.max(axis=0)
    margin = float(show.home.spacing)
    mid = (lo + hi) / 2.0
    ground = m.CubePrimitive(  # one flat pad under the whole home grid
        pose=m.Pose(position=m.Vector3(x=float(mid[0]), y=float(mid[1]), z=float(lo[2]) - 0.05)),
        size=m.Vector3(x=float(hi[0] - lo[0]) + margin, y=float(hi[1] - lo[1]) + margin, z=0.05),
        color=m.Color(r=0.35, g=0.35, b=0.4, a=0.5),
    )
    texts = []
    for f in show.formations:
        cx, cy, cz = (float(c) for c in f.center)
        texts.append(
            m.TextPrimitive(
                pose=m.Pose(position=m.Vector3(x=cx, y=cy, z=cz)),
                billboard=True,
                font_size=14.0,
                scale_invariant=True,
                color=m.Color(r=1.0, g=1.0, b=1.0, a=0.8),
                text=f"{f.name} @ {f.at:g} s",
            )
        )
    ts = _timestamp(0)
    entities = [
        m.SceneEntity(timestamp=ts, frame_id=FRAME_ID, id="home", cubes=[ground]),
        m.SceneEntity(timestamp=ts, frame_id=FRAME_ID, id="formations", texts=texts),
    ]
    return m.SceneUpdate(entities=entities)


def write_mcap(
    path: str | os.PathLike[str],
    compiled: Frames,
    *,
    scene: bool = True,
    compression_level: int = 0,
    progress: Callable[[float], None] | None = None,
) -> None:
    """Write ``compiled`` (a ``CompiledShow``, a ``Recording``, any ``Frames``) to MCAP.

    Writes ``.times (T,) s``, ``.positions (T, N, 3) m``, ``.colors (T, N, 4) uint8``,
    ``.plan``, ``.limits``, ``.name`` and the verdict of ``.report`` (None: "unknown");
    a compiled show adds its schedule, controller, show file and assets
    (:func:`showc.io.metadata.source_of`). ``scene`` adds the small ``/showc/scene``
    topic; ``compression_level`` is zstd's (0 = its default); ``progress`` is called with
    the fraction of frames written (about every 1 %, then 1.0).

    Raises ``ValueError`` (:class:`~showc.model.frames.FrameError`) for malformed frames or
    frames off the time grid (never a file that ``read_mcap`` refuses), ``InputError`` when
    the target cannot be written; on any error, Ctrl-C or SIGTERM no partial file is left
    and an existing ``path`` is untouched.
    """
    import foxglove
    from foxglove.channels import PointCloudChannel, SceneUpdateChannel
    from foxglove.mcap import MCAPCompression, MCAPWriteOptions
    from foxglove.messages import PointCloud, Pose, Quaternion, Vector3

    path = Path(path)
    source = metadata.source_of(compiled)
    if source.show is not None:  # `showc compile show.yaml -o show.yaml`
        refuse_overwriting_inputs([Output(str(path))], show_inputs(source.show))
    times, positions, colors = check_frames(compiled.times, compiled.positions, compiled.colors)
    positions = positions.astype(np.float32, copy=False)
    ns = _time_ns(times)
    grid_ns = np.rint(times * 1e9).astype(np.int64)
    problem = grid_problem(grid_ns, metadata.frame_rate(source, times), TIME_TOLERANCE_NS)
    if problem:  # never write a file that read_mcap refuses
        raise FrameError(problem)
    n = positions.shape[1]
    source_name, attachments = collect(source.show)
    show_file = dict(attachments).get(source_name) if source_name else None
    meta = metadata.encode(compiled, source, times, n, show_file)
    meta["source_file"] = source_name or ""
    meta["attachments"] = metadata.to_json([name for name, _ in attachments])
    plan_bytes = plan_npz(compiled.plan)
    scene_msg = _scene_update(source.show, compiled.plan) if scene and source.show else None
    options = MCAPWriteOptions(
        compression=MCAPCompression.Zstd,
        chunk_size=CHUNK_SIZE,
        compression_level=compression_level,
        compression_threads=0,  # single-threaded zstd: the same bytes on every machine
    )
    point_fields = _point_fields()
    identity = Pose(position=Vector3(x=0.0, y=0.0, z=0.0), orientation=Quaternion(w=1.0))
    frame = np.zeros(n, dtype=POINT_DTYPE)

    with atomic_path(path) as tmp, _writer_errors() as errors:
        try:
            ctx = foxglove.Context()
            writer = foxglove.open_mcap(
                tmp, allow_overwrite=True, context=ctx, writer_options=options
            )
            try:
                drones = PointCloudChannel(TOPIC, context=ctx)
                if scene_msg is not None:
                    SceneUpdateChannel(SCENE_TOPIC, context=ctx).log(scene_msg, log_time=0)
                every = max(1, times.shape[0] // 100)
                for k in range(times.shape[0]):
                    if progress is not None and k % every == 0:
                        progress(k / times.shape[0])
                    frame["p"] = positions[k]
                    frame["c"] = colors[k]
                    t = int(ns[k])
                    msg = PointCloud(
                        timestamp=_timestamp(t),
                        frame_id=FRAME_ID,
                        pose=identity,
                        point_stride=POINT_STRIDE,
                        fields=point_fields,
                        data=frame.tobytes(),
                    )
                    drones.log(msg, log_time=t)
                writer.write_metadata(METADATA_NAME, meta)
                for name, data in attachments:
                    writer.attach(
                        log_time=0, create_time=0, name=name, media_type=media_type(name), data=data
                    )
                writer.attach(
                    log_time=0,
                    create_time=0,
                    name=PLAN_ATTACHMENT,
                    media_type=FLIGHTPLAN_MEDIA_TYPE,
                    data=plan_bytes,
                )
            except BaseException:
                with contextlib.suppress(RuntimeError, OSError):  # already failing
                    writer.close()
                raise
            writer.close()
            if errors:  # the SDK logs a failed message write instead of raising
                raise RuntimeError(f"FoxgloveError: {errors[0]}")
        except (RuntimeError, OSError) as exc:  # disk full, file system gone...
            if isinstance(exc, RuntimeError) and "FoxgloveError" not in str(exc):
                raise  # not the writer's: e.g. from a progress callback
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            for logged in errors:  # the SDK's log names the OS error (No space left...)
                found = re.search(r'message: "([^"]+)"', logged)
                if found:
                    reason = found.group(1)
                    break
            raise InputError(str(path), f"cannot write the MCAP: {reason}") from None
    if progress is not None:
        progress(1.0)
