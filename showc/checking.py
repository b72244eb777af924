"""``check(path)``: a show file or an MCAP, loaded and verified in one pass down.

A show file (``.yaml``) is compiled (:func:`showc.pipeline.compile_show`, which verifies
what it flies); an MCAP (``.mcap``) is read back (:func:`showc.io.mcap_read.read_mcap`)
and verified against the limits in its own metadata, from the frames it actually holds,
with the planning findings it recorded. A show made to fly (a Skybrush ``.skyc``, or a
Skybrush CSV export: folder or ``.zip``) is read without trusting it and proven on its
Bézier curves (:func:`showc.io.skyc_check.check_flown`), with the limits of its own
``settings.validation`` or those ``--limits FILE.yaml`` sets. Either way the result is
:class:`Frames` with its ``report`` set, and the report. ``showc check`` and ``showc preview`` are this call.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from showc.io.outputs import Inputs
    from showc.io.recording import Recording
    from showc.model.frames import Frames
    from showc.pipeline import CompiledShow, Progress
    from showc.verify import Report


def is_mcap(path: str | os.PathLike[str]) -> bool:
    """True for a compiled show (``.mcap``), False for a show file."""
    return Path(path).suffix.lower() == ".mcap"


def is_flown(path: str | os.PathLike[str]) -> bool:
    """True for a show made to fly: a Skybrush ``.skyc``, or a Skybrush CSV export (a
    folder, or a ``.zip`` of per-drone CSV files)."""
    p = Path(path)
    return p.suffix.lower() in (".skyc", ".zip") or p.is_dir()


def check_flown_file(
    path: str | os.PathLike[str],
    *,
    limits_file: str | os.PathLike[str] | None = None,
    on_inputs: Callable[[Inputs], None] | None = None,
) -> tuple[Frames, Report]:
    """``(frames, report)`` of a ``.skyc`` or Skybrush CSV export, proven on its curves
    (:func:`showc.io.skyc_check.check_flown`) against the file's own limits, or those
    ``limits_file`` (a show's ``limits:`` keys) sets."""
    if on_inputs is not None:
        on_inputs([(Path(path), "the show being read")])
    from showc.io.skyc_check import check_flown

    if Path(path).suffix.lower() == ".skyc":
        from showc.io.skyc_read import read_skyc

        flown = read_skyc(path)
    else:
        from showc.io.skybrush_csv import read_skybrush_csv

        flown = read_skybrush_csv(path)
    limits = flown.limits
    if limits_file is not None:
        from showc.parse.limits_file import override

        limits = override(limits, limits_file)
    return check_flown(flown, limits)


def compile_file(
    path: str | os.PathLike[str],
    *,
    progress: Progress | None = None,
    on_inputs: Callable[[Inputs], None] | None = None,
) -> CompiledShow:
    """Compile the show file ``path``. The file is parsed and validated first (before the
    heavier stages are imported); ``on_inputs`` is then called with the show file and its
    assets, before any costly work (the CLI refuses outputs that would overwrite them).
    ``progress(stage, fraction)`` as in :func:`showc.pipeline.compile_show`."""
    from showc.parse import load_show

    wall0, cpu0 = time.perf_counter(), time.process_time()
    show = load_show(path)
    wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    if on_inputs is not None:
        from showc.io.outputs import show_inputs

        on_inputs(show_inputs(show))
    from showc.pipeline import StageTime, compile_show, peak_rss_mb

    parse = StageTime("parse", wall, cpu, peak_rss_mb())
    compiled = compile_show(show, progress=progress)
    return replace(compiled, stages=(parse, *compiled.stages))


def read_recording(
    path: str | os.PathLike[str], *, on_inputs: Callable[[Inputs], None] | None = None
) -> Recording:
    """The MCAP ``path`` read back, unverified; ``on_inputs`` called first with it."""
    if on_inputs is not None:
        on_inputs([(Path(path), "the MCAP being read")])
    from showc.io.mcap_read import read_mcap

    return read_mcap(path)


def check(
    path: str | os.PathLike[str],
    *,
    progress: Progress | None = None,
    on_inputs: Callable[[Inputs], None] | None = None,
    limits_file: str | os.PathLike[str] | None = None,
) -> tuple[Frames, Report]:
    """``(frames, report)`` for the show file, MCAP, ``.skyc`` or Skybrush CSV ``path``
    (see the module; ``limits_file`` overrides the limits of the last two).

    ``frames`` is the ``CompiledShow`` or the ``Recording`` (with ``report`` set);
    ``report`` its :class:`showc.verify.Report` (``report.ok``: every limit holds).
    ``on_inputs`` is called with the files the check reads before any costly work;
    ``progress(stage, fraction)`` reports a compile's stages. Raises ``InputError`` for an
    invalid show file or a damaged, hostile or foreign MCAP.
    """
    if is_flown(path):
        return check_flown_file(path, limits_file=limits_file, on_inputs=on_inputs)
    if limits_file is not None:
        from showc.model import ShowcError

        raise ShowcError("--limits applies to a .skyc or a Skybrush CSV export only")
    if not is_mcap(path):
        compiled = compile_file(path, progress=progress, on_inputs=on_inputs)
        return compiled, compiled.report
    rec = read_recording(path, on_inputs=on_inputs)
    from showc.verify import verify

    report = verify(
        rec.times,
        rec.positions,
        limits=rec.limits,
        plan=rec.plan,
        findings=rec.findings,
        name=rec.name,
    )
    return replace(rec, report=report), report


load_and_check = check

__all__ = [
    "check",
    "check_flown_file",
    "compile_file",
    "is_flown",
    "is_mcap",
    "load_and_check",
    "read_recording",
]
