"""Atomic file writing: a whole new file or the old one, never half of one, never litter.

Every file showc writes (MCAP, NPZ, CSV, the CLI's JUnit report, plots) is written to a
fresh hidden temporary file beside its target and renamed over the target only once it
is complete. On any exception, Ctrl-C (``KeyboardInterrupt``) included, the temporary file
is removed and an existing target is left as it was.

A ``kill`` (SIGTERM) or a closed terminal (SIGHUP) would end the process without running
any of that, leaving the temporary file behind. While a write is in progress, those
signals (when their disposition is the default, terminate) raise :class:`Terminated`
instead, so the same cleanup runs; then the previous disposition is restored and the
signal raised again, so the process still ends by it (exit status 143 / 129 in a shell).
Signal handlers can only be set from the main thread: elsewhere only exceptions clean up.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import shutil
import signal
import threading
from collections.abc import Iterator
from pathlib import Path

from showc.model.errors import InputError

_SIGNALS = tuple(getattr(signal, s) for s in ("SIGTERM", "SIGHUP") if hasattr(signal, s))


class Terminated(BaseException):  # noqa: N818 - the name says what happened
    """A SIGTERM or SIGHUP arrived during an atomic write (``signum``); raised so that the
    write cleans up, after which the signal is delivered again."""

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(f"terminated by signal {signum}")


class _Guard:
    """SIGTERM/SIGHUP as :class:`Terminated` while active. ``hold()`` defers the exception
    over a few statements (creating the temporary file and recording its name) so no
    signal can land between the two."""

    def __init__(self) -> None:
        self.fired: int | None = None
        self.holding = False
        self.installed: dict[int, object] = {}

    def _handler(self, signum: int, _frame: object) -> None:
        if self.fired is not None:  # one exception only: never interrupt the cleanup
            return
        self.fired = signum
        if not self.holding:
            raise Terminated(signum)

    def install(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            return
        for sig in _SIGNALS:
            if signal.getsignal(sig) is signal.SIG_DFL:  # leave ignored / custom ones alone
                self.installed[sig] = signal.signal(sig, self._handler)

    @contextlib.contextmanager
    def hold(self) -> Iterator[None]:
        self.holding = True
        try:
            yield
        finally:
            self.holding = False
        if self.fired is not None:
            raise Terminated(self.fired)

    def restore(self) -> None:
        """Put the old dispositions back; deliver a signal that arrived meanwhile."""
        for sig, old in self.installed.items():
            signal.signal(sig, old)  # type: ignore[arg-type]
        self.installed.clear()
        if self.fired is not None:
            signal.raise_signal(self.fired)  # the default action: the process ends here


@contextlib.contextmanager
def _guarded() -> Iterator[_Guard]:
    guard = _Guard()
    guard.install()
    try:
        yield guard
    finally:
        guard.restore()


def _cannot(path: Path, exc: OSError) -> InputError:
    return InputError(str(path), f"cannot write here: {exc.strerror or exc}")


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a fresh temporary path beside ``path``; rename it over ``path`` on success.

    The temporary file exists (empty, mode 0o666 less the umask) when the block starts; it
    is hidden (``.NAME.XXXXXXXX.tmp``) in the target's folder, so the rename is atomic. On
    any exception, SIGTERM or SIGHUP (see the module) it is removed and an existing
    ``path`` is untouched. ``InputError`` when the folder cannot be written or ``path`` is
    not a regular file (renaming over ``/dev/null`` would replace the device itself).
    """
    path = Path(path)
    folder = path.parent
    if path.exists() and not path.is_file():
        what = "a folder" if path.is_dir() else "not a regular file (a device or FIFO)"
        raise InputError(str(path), f"cannot write here: {what}; give a file path")
    with _guarded() as guard:
        tmp: Path | None = None
        try:
            for _ in range(100):
                name = folder / f".{path.name}.{secrets.token_hex(4)}.tmp"
                with guard.hold():
                    try:
                        fd = os.open(name, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
                    except FileExistsError:
                        continue
                    tmp = name
                os.close(fd)
                break
            else:  # pragma: no cover - 100 collisions of 32 random bits
                raise FileExistsError(f"cannot create a temporary file in {folder}")
        except OSError as exc:
            if tmp is not None:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
            raise _cannot(path, exc) from None
        except BaseException:
            if tmp is not None:
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
            raise
        try:
            yield tmp
            try:
                os.replace(tmp, path)
            except OSError as exc:  # e.g. the target became a folder
                raise _cannot(path, exc) from None
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`atomic_path`); return the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        try:
            tmp.write_bytes(data)
        except OSError as exc:  # disk full...
            raise _cannot(path, exc) from None
    return path


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` as UTF-8 to ``path`` atomically (:func:`atomic_path`)."""
    return write_bytes(path, text.encode("utf-8"))


@contextlib.contextmanager
def staging_dir(directory: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a fresh hidden folder inside ``directory`` to write files into before they are
    moved (``os.replace``) to their places in ``directory``; whatever is still in it at the
    end, after an error, Ctrl-C, SIGTERM or SIGHUP too, is removed with the folder."""
    directory = Path(directory)
    with _guarded() as guard:
        tmp: Path | None = None
        try:
            with guard.hold():
                name = directory / f".showc-staging.{secrets.token_hex(4)}.tmp"
                try:
                    name.mkdir()
                except OSError as exc:
                    raise _cannot(directory, exc) from None
                tmp = name
            yield tmp
        finally:
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)


__all__ = ["Terminated", "atomic_path", "staging_dir", "write_bytes", "write_text"]
