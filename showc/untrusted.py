"""Files that come from someone else: extracting an MCAP's attachments and reading its NPZ.

An MCAP names its attachments itself, so ``showc export --extract DIR`` must not trust the
names: ``.git/config`` would make the next ``git status`` in DIR run the file's commands,
``conftest.py`` would run under pytest, ``../x`` or a symbolic link would write outside DIR.
:func:`extract_files` writes only plain files named like a show and its assets (rules in
:func:`name_problem`), never over an existing file and never through a symbolic link, and
checks every name and target before it writes anything.

:func:`read_npz` reads the arrays of an NPZ (a zip archive) held in memory without trusting
its headers: the sizes the zip directory states are checked against a budget before
anything is decompressed, and each member is read with that limit, so a deflate bomb or a
header that lies costs at most the budget.
"""

from __future__ import annotations

import contextlib
import io
import os
import stat
import zipfile
import zlib
from collections.abc import Mapping
from pathlib import Path, PurePosixPath

import numpy as np

from showc.show import InputError

SHOW_SUFFIXES = (".yaml", ".yml")
# What a show reads: SVG drawings and the mesh formats of showc.shapes.mesh.FORMATS.
ASSET_SUFFIXES = (".svg", ".stl", ".obj", ".ply", ".glb", ".gltf", ".off", ".3mf", ".dae")
MAX_NAME_BYTES = 255  # one path component (the usual file-system limit)
MAX_DEPTH = 32  # folders in one attachment name


def name_problem(name: object, *, show_file: str | None, extra: tuple[str, ...] = ()) -> str | None:
    """Why the attachment ``name`` must not be extracted, or None when it may.

    Allowed: a relative POSIX path of non-empty components, none of them ``.``/``..`` or
    starting with ``.`` (no hidden files or folders such as ``.git``), only printable
    characters (no NUL, control characters, lone surrogates or invisible formatting), no
    backslash or colon; the file itself is ``show_file`` (a top-level .yaml/.yml), an asset
    showc reads (``ASSET_SUFFIXES``), or one of the exact names in ``extra``.
    """
    if not isinstance(name, str) or not name:
        return "empty attachment name"
    if not name.isprintable():
        return "the name holds control or invisible characters"
    if "\\" in name or ":" in name:
        return "the name holds a backslash or colon"
    if name.startswith("/"):
        return "the name is an absolute path"
    parts = name.split("/")
    if any(p in ("", ".", "..") for p in parts):
        return "the name has an empty, '.' or '..' component (it could leave the folder)"
    if any(p.startswith(".") for p in parts):
        return "the name has a hidden ('.') file or folder (such as .git) that tools act on"
    if len(parts) > MAX_DEPTH or any(len(p.encode("utf-8")) > MAX_NAME_BYTES for p in parts):
        return "the name is too long or too deep"
    if name in extra:
        return None
    suffix = PurePosixPath(name).suffix.lower()
    if suffix in SHOW_SUFFIXES:
        return None if name == show_file and len(parts) == 1 else "a YAML file that is not the show"
    if suffix not in ASSET_SUFFIXES:
        return f"not a show file or an asset showc reads ({', '.join(ASSET_SUFFIXES)})"
    return None


def _check_targets(root: Path, names: list[str]) -> None:
    """InputError unless every name can be created under ``root`` as a new plain file
    whose folders are real folders (no symbolic link anywhere below ``root``)."""
    if root.exists() and not root.is_dir():
        raise InputError(str(root), "cannot extract here: not a folder")
    files = set(names)
    for name in names:
        parts = name.split("/")
        for i in range(1, len(parts)):
            if "/".join(parts[:i]) in files:
                raise InputError(name, "attachment is inside another attachment's name")
        at = root
        for i, part in enumerate(parts):
            at = at / part
            try:
                st = os.lstat(at)
            except FileNotFoundError:
                break
            except OSError as exc:
                raise InputError(str(at), f"cannot extract: {exc.strerror or exc}") from None
            if i == len(parts) - 1:
                raise InputError(str(at), "already exists; refusing to overwrite it")
            if stat.S_ISLNK(st.st_mode):
                raise InputError(str(at), "is a symbolic link; refusing to extract through it")
            if not stat.S_ISDIR(st.st_mode):
                raise InputError(str(at), "is not a folder")


_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_DIRECTORY = getattr(os, "O_DIRECTORY", 0)


def extract_files(
    files: Mapping[str, bytes],
    directory: str | os.PathLike[str],
    *,
    show_file: str | None,
    extra: tuple[str, ...] = (),
) -> list[Path]:
    """Write ``files`` (attachment name -> bytes) under ``directory``; return their paths.

    Every name is checked with :func:`name_problem` and every target must be new, with no
    symbolic link in its folders, before anything is written; otherwise ``InputError`` and
    nothing is written. Folders are created as needed. Files are created with
    ``O_CREAT | O_EXCL | O_NOFOLLOW`` relative to an open folder (no race can redirect
    them), mode 0o644 less the umask (never executable). On any error, what was created
    is removed again.
    """
    names = sorted(files)
    for name in names:
        problem = name_problem(name, show_file=show_file, extra=extra)
        if problem:
            raise InputError(name, f"refusing to extract this attachment: {problem}")
    root = Path(directory)
    _check_targets(root, names)
    made_root = not root.exists()
    created: list[tuple[int, str, bool]] = []  # (folder fd, name, is a folder)
    fds: list[int] = []
    current = root
    try:
        root.mkdir(parents=True, exist_ok=True)
        top = os.open(root, os.O_RDONLY | _DIRECTORY)
        fds.append(top)
        for name in names:
            current = root.joinpath(*name.split("/"))
            *folders, leaf = name.split("/")
            at = top
            for part in folders:
                with contextlib.suppress(FileExistsError):
                    os.mkdir(part, 0o755, dir_fd=at)
                    created.append((at, part, True))
                at = os.open(part, os.O_RDONLY | _DIRECTORY | _NOFOLLOW, dir_fd=at)
                fds.append(at)
            fd = os.open(leaf, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, 0o644, dir_fd=at)
            created.append((at, leaf, False))
            with open(fd, "wb") as f:
                f.write(files[name])
    except BaseException as exc:
        for at, part, folder in reversed(created):
            with contextlib.suppress(OSError):
                (os.rmdir if folder else os.unlink)(part, dir_fd=at)
        if made_root:
            with contextlib.suppress(OSError):
                root.rmdir()
        if isinstance(exc, OSError):
            raise InputError(str(current), f"cannot extract: {exc.strerror or exc}") from None
        raise
    finally:
        for fd in fds:
            os.close(fd)
    return [root.joinpath(*n.split("/")) for n in names]


# --------------------------------------------------------------------------- bounded NPZ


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
