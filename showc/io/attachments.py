"""An MCAP's attachments: the show file and its assets, collected and safely extracted.

The writer attaches the show file and every asset it uses, and the soundtrack (``music:``,
at most ``MAX_AUDIO_BYTES``), named relative to the show's folder (:func:`collect`), so ``showc export --extract DIR`` gives a folder that compiles
again. An MCAP names its attachments itself, so extraction must not trust the names:
``.git/config`` would make the next ``git status`` in DIR run the file's commands,
``conftest.py`` would run under pytest, ``../x`` or a symbolic link would write outside DIR.
:func:`extract_files` writes only plain files named like a show and its assets (rules in
:func:`name_problem`), never over an existing file and never through a symbolic link, and
checks every name and target before it writes anything.
"""

from __future__ import annotations

import contextlib
import os
import stat
from collections.abc import Mapping
from pathlib import Path, PurePosixPath

from showc.io.contract import PLAN_ATTACHMENT
from showc.io.recording import Recording
from showc.model import Show
from showc.model.errors import InputError

MEDIA_TYPES = {
    ".yaml": "application/yaml",
    ".yml": "application/yaml",
    ".svg": "image/svg+xml",
    ".stl": "model/stl",
    ".obj": "model/obj",
    ".ply": "application/ply",
    ".glb": "model/gltf-binary",
    ".gltf": "model/gltf+json",
    ".png": "image/png",
    ".json": "application/json",
    ".txt": "text/plain",
    ".csv": "text/csv",
    ".wav": "audio/wav",
    ".flac": "audio/flac",
    ".ogg": "audio/ogg",
    ".mp3": "audio/mpeg",
}
AUDIO_SUFFIXES = (".wav", ".flac", ".ogg", ".mp3")
MAX_AUDIO_BYTES = 64 << 20  # a 6-minute WAV at 44.1 kHz stereo; an MP3 of hours


def media_type(name: str) -> str:
    """The media type an attachment called ``name`` is written with."""
    return MEDIA_TYPES.get(Path(name).suffix.lower(), "application/octet-stream")


def attachment_name(show: Show, file: str | os.PathLike[str]) -> str:
    """The attachment name of ``file``, one of ``show``'s files: relative to the show's
    folder (a file outside it: its file name)."""
    base = Path(show.path).resolve().parent if show.path else Path.cwd()
    path = Path(file).resolve()
    try:
        return path.relative_to(base).as_posix()
    except ValueError:
        return path.name


def check_audio(file: str | os.PathLike[str]) -> int:
    """The size in bytes of the audio file ``file``; ``InputError`` unless it is a readable
    file with an audio suffix (``AUDIO_SUFFIXES``) of at most ``MAX_AUDIO_BYTES``, checked
    before it is read."""
    path = Path(file)
    if path.suffix.lower() not in AUDIO_SUFFIXES:
        raise InputError(str(path), f"music must be one of {', '.join(AUDIO_SUFFIXES)}")
    try:
        st = os.stat(path)
    except OSError as exc:
        raise InputError(str(path), f"cannot attach: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise InputError(str(path), "music is not a regular file")
    if st.st_size > MAX_AUDIO_BYTES:
        raise InputError(
            str(path),
            f"music is {st.st_size / 2**20:.0f} MiB; at most {MAX_AUDIO_BYTES >> 20} MiB is "
            "attached (compress it, e.g. to MP3 or OGG)",
        )
    return int(st.st_size)


def read_audio(file: str | os.PathLike[str]) -> bytes:
    """The bytes of the audio file ``file`` (:func:`check_audio` first), at most
    ``MAX_AUDIO_BYTES`` read even if it grew since (``InputError`` then)."""
    check_audio(file)
    try:
        with open(file, "rb") as f:
            data = f.read(MAX_AUDIO_BYTES + 1)
    except OSError as exc:
        raise InputError(str(file), f"cannot read the music: {exc.strerror or exc}") from None
    if len(data) > MAX_AUDIO_BYTES:
        raise InputError(str(file), f"music is over {MAX_AUDIO_BYTES >> 20} MiB")
    return data


def collect(show: Show | None) -> tuple[str | None, list[tuple[str, bytes]]]:
    """``(show-file attachment name or None, [(name, bytes)] sorted by name)`` for the show
    file, its assets and its music; names from :func:`attachment_name`. ``InputError``
    when one cannot be read (or the music is too large, :func:`check_audio`)."""
    if show is None:
        return None, []
    files: dict[str, Path] = {}
    source_name = None
    if show.path is not None:
        source_name = Path(show.path).name
        files[source_name] = Path(show.path)
    for asset in show.assets:
        files[attachment_name(show, asset)] = Path(asset).resolve()
    music = None
    if show.music is not None:
        check_audio(show.music.file)
        music = attachment_name(show, show.music.file)
        files[music] = Path(show.music.file).resolve()
    out = []
    for name, file in sorted(files.items()):
        try:
            out.append((name, read_audio(file) if name == music else file.read_bytes()))
        except OSError as exc:
            raise InputError(str(file), f"cannot attach: {exc.strerror or exc}") from None
    return source_name, out


def extract_attachments(recording: Recording, directory: str | os.PathLike[str]) -> Path | None:
    """Write the show file and assets a recording carries into ``directory``.

    Each attachment goes to its relative name under ``directory`` (folders created), so
    the extracted show compiles again with nothing else. Returns the path of the show file,
    or None when the recording carries none. Only plain files named like a show and its
    assets are written, never over an existing file or through a symbolic link
    (:func:`extract_files`); any other name raises ``InputError`` before anything is
    written.
    """
    source = recording.source_name
    extract_files(recording.attachments, directory, show_file=source, extra=(PLAN_ATTACHMENT,))
    return Path(directory) / source if source and source in recording.attachments else None


SHOW_SUFFIXES = (".yaml", ".yml")
# What a show reads: SVG drawings and the mesh formats of showc.shapes.mesh.FORMATS.
ASSET_SUFFIXES = (
    *(".svg", ".stl", ".obj", ".ply", ".glb", ".gltf", ".off", ".3mf", ".dae"),
    *AUDIO_SUFFIXES,  # the music
)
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
