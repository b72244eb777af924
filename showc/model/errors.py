"""The errors showc reports to a user, and where in a file they come from.

``ShowcError`` is the base of everything the CLI turns into one line and exit code 2;
``InputError`` carries a ``FILE:LINE:COL: key`` place (``Location``) or a file name. Every
stage raises these, so they sit at the bottom of the import order (``showc.show`` re-exports
them under their old import path).
"""

from __future__ import annotations

from dataclasses import dataclass


class ShowcError(Exception):
    """Base of every error showc reports to a user (CLI exit code 2)."""

    exit_code = 2


@dataclass(frozen=True)
class Location:
    """Where something came from in a show file: ``FILE:LINE:COL`` and a key path.

    ``line`` and ``col`` are 1-based; either may be 0 when unknown.
    """

    file: str
    line: int = 0
    col: int = 0
    key: str = ""

    def __str__(self) -> str:
        head = f"{self.file}:{self.line}:{self.col}"
        return f"{head}: {self.key}" if self.key else head


def escaped(text: str) -> str:
    """``text`` with every non-printable character (control characters, lone surrogates,
    bidi overrides) written as its Python escape, so file content never reaches a terminal
    raw. Idempotent on printable text."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


class InputError(ShowcError):
    """Invalid input, reported as ``FILE:LINE:COL: key.path: what is wrong``.

    The message and place are stored with non-printable characters escaped (one line,
    nothing raw from the file)."""

    def __init__(self, where: Location | str | None, message: str) -> None:
        self.where = where
        self.message = escaped(message)
        super().__init__(escaped(f"{where}: {message}") if where else self.message)
