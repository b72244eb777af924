"""What a command writes must never be what it reads.

``showc compile show.yaml -o show.yaml``, ``showc check x.mcap --junit x.mcap`` or
``showc export show.yaml --csv assets/`` (over an asset named ``drone_0000.csv``) would
destroy their own input. :func:`refuse_overwriting_inputs` is the one check, for the
CLI's outputs and for :func:`showc.io.mcap_write.write_mcap`'s target alike; it runs
before any work.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from showc.model import Show
from showc.model.errors import InputError

Inputs = Sequence[tuple[Path, str]]
"""The files a command reads, each with what it is ("the show file", "an asset of the
show", "the MCAP being read")."""

_CSV_NAME = re.compile(r"drone_\d{4,}\.csv")


@dataclass(frozen=True)
class Output:
    """A path a command writes: a ``file``, or a folder of ``drone_NNNN.csv`` files."""

    path: str
    csv_folder: bool = False


def show_inputs(show: Show) -> list[tuple[Path, str]]:
    """The show file (when it came from one) and every asset it uses."""
    files = [(show.path, "the show file")] if show.path is not None else []
    return files + [(Path(a), "an asset of the show") for a in show.assets]


def same_file(a: Path, b: Path) -> bool:
    """True when ``a`` and ``b`` name the same file (also through hard links, bind mounts)."""
    if a.resolve() == b.resolve():
        return True
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):
        return False


def refuse_overwriting_inputs(outputs: Sequence[Output], inputs: Inputs) -> None:
    """``InputError`` when a file written is one of the ``(input, description)``: the show
    file, an asset, an MCAP (for a CSV folder: an input ``drone_NNNN.csv`` in it)."""
    for out in outputs:
        target = Path(out.path)
        for src, what in inputs:
            src = Path(src)
            if out.csv_folder:
                hit = bool(_CSV_NAME.fullmatch(src.name)) and same_file(src.parent, target)
            else:
                hit = same_file(target, src)
            if hit:
                raise InputError(
                    out.path,
                    f"refusing to overwrite {src.name}, {what}, with this output; "
                    "give another path",
                )


def refuse_clashing_targets(files: dict[str, str | None], folders: dict[str, str | None]) -> None:
    """``InputError`` before anything is written when two outputs name the same path, or a
    file output (``{"--npz": path}``) names an existing folder; ``folders`` are the
    options that write into a folder (``--csv``, ``--extract``), which must not name an
    existing file. A command that checked
    each target only as it wrote it left the first outputs behind when a later one failed."""
    named = [(opt, p, False) for opt, p in files.items() if p] + [
        (opt, p, True) for opt, p in folders.items() if p
    ]
    for i, (opt, p, _) in enumerate(named):
        for other, q, _ in named[:i]:
            if Path(p).resolve() == Path(q).resolve():
                raise InputError(p, f"{other} and {opt} name the same path; give each its own")
    for opt, p, is_folder in named:
        if not is_folder and Path(p).is_dir():
            raise InputError(p, f"{opt} writes a file, and this is a folder")
        if is_folder and Path(p).exists() and not Path(p).is_dir():
            raise InputError(p, f"{opt} writes into a folder, and this is a file")
