"""Read a show file's text and load it as YAML, keeping where every key and value stands.

The file is size-capped and must be UTF-8 text. The YAML events are scanned before
anything is constructed (:func:`scan_events`): anchors and aliases, absurdly long numbers
and lone surrogates are refused there. ruamel.yaml's round-trip loader then builds the
document, keeping the line and column of every key and value and rejecting duplicate
keys; :class:`Positions` turns a key path into a ``FILE:LINE:COL`` location and
:func:`plain` turns the document into the plain data pydantic validates.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError, YAMLError

from showc.model import InputError, Location, escaped

MAX_SHOW_BYTES = 1 << 18
"""A show file is text written by a person: 256 KiB is generous (the bundled ones are under
2 kB). ruamel's round-trip loader reads about 20-30k YAML values or 200 kB of comments per
second, so this cap and :data:`MAX_YAML_VALUES` keep any file to about a second."""
MAX_NUMBER_CHARS = 100  # a number written with more characters is a typo (or an attack)
MAX_YAML_VALUES = 20_000
"""Most YAML events (scalars, collection starts and ends) a show file may hold: a show of
50 formations needs about 1,500; a 4,000-vertex geofence polygon about 16,000."""


def read_text(path: Path, file: str) -> str:
    """The show file's text: an existing file under MAX_SHOW_BYTES, UTF-8, no NUL bytes."""
    where = Location(file, 0, 0)
    if not path.exists():
        raise InputError(file, "no such file")
    if not path.is_file():
        raise InputError(file, "not a file")
    size = path.stat().st_size
    if size > MAX_SHOW_BYTES:
        raise InputError(where, f"file is {size} bytes; a show file must be under {MAX_SHOW_BYTES}")
    raw = path.read_bytes()
    if b"\0" in raw:
        raise InputError(where, "not a text file (contains NUL bytes)")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(where, f"not UTF-8 text (byte {e.start})") from None


MAX_DEPTH = 32
"""Most nested mappings/sequences a show file may have (a geofence polygon is 4 deep)."""

_NUMBER_LIKE = re.compile(r"[-+]?\.?[0-9]")
SURROGATE = re.compile("[\ud800-\udfff]")


def scan_events(text: str, file: str) -> None:
    """Refuse, before anything is constructed, what a show never needs and what would cost
    or crash later: anchors and aliases (alias bombs, "billion laughs", recursive documents), numbers
    written with more than MAX_NUMBER_CHARS characters (Python refuses to convert integers
    over 4,300 digits, and big ints cost quadratic time downstream), nesting deeper than
    MAX_DEPTH (the composer recurses once per level) and text that is not
    valid Unicode (lone surrogates from ``"\\ud800"`` escapes cannot be printed or used as
    file names), and more than MAX_YAML_VALUES events (the round-trip load that follows
    costs ~50 us per value).

    The scan uses ruamel's safe parser, which skips comments: the round-trip parser keeps
    them and is superlinear on long comment lines (a 1 MB comment: 14 s)."""
    from ruamel.yaml.events import (
        AliasEvent,
        CollectionEndEvent,
        CollectionStartEvent,
        ScalarEvent,
    )

    depth = 0
    events = YAML(typ="safe", pure=True).parse(text)  # iterative: deep nesting is cheap here
    for count, event in enumerate(events):
        m = event.start_mark
        if count >= MAX_YAML_VALUES:
            raise InputError(
                Location(file, m.line + 1, m.column + 1),
                f"more than {MAX_YAML_VALUES:,} YAML values; a show file needs far fewer "
                "(simplify long lists such as geofence polygons)",
            )
        if isinstance(event, CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:  # composing it would recurse once per level (seconds)
                raise InputError(
                    Location(file, m.line + 1, m.column + 1),
                    f"YAML nested more than {MAX_DEPTH} levels deep (a show needs about 6)",
                )
        elif isinstance(event, CollectionEndEvent):
            depth -= 1
        if isinstance(event, AliasEvent):
            raise InputError(
                Location(file, m.line + 1, m.column + 1),
                f"YAML aliases (*{escaped(str(event.anchor))}) are not allowed in a show file",
            )
        if getattr(event, "anchor", None) is not None:  # useless without aliases; ruamel
            raise InputError(  # would print a warning for a reused one
                Location(file, m.line + 1, m.column + 1),
                f"YAML anchors (&{escaped(str(event.anchor))}) are not allowed in a show file",
            )
        if not isinstance(event, ScalarEvent):
            continue
        value = event.value
        if (
            event.style is None
            and len(value) > MAX_NUMBER_CHARS
            and _NUMBER_LIKE.match(value)
            and not re.search(r"\s", value)
        ):
            raise InputError(
                Location(file, m.line + 1, m.column + 1),
                f"a number written with {len(value):,} characters (at most {MAX_NUMBER_CHARS}); "
                "quote it if it is text",
            )
        bad = SURROGATE.search(value)
        if bad is not None:
            raise InputError(
                Location(file, m.line + 1, m.column + 1),
                f"text with a lone surrogate {escaped(bad.group())} is not valid Unicode "
                "(write a character beyond U+FFFF as \\U0001F600, not as a surrogate pair)",
            )


def load_yaml(text: str, file: str) -> Any:
    """The round-trip YAML document of ``text`` (positions kept), after :func:`scan_events`;
    every YAML error (duplicate keys, nesting too deep...) as one positioned InputError."""
    yaml = YAML(typ="rt")
    yaml.allow_duplicate_keys = False
    try:
        scan_events(text, file)
        return yaml.load(text)
    except RecursionError:
        raise InputError(Location(file, 1, 1), "YAML nested too deeply") from None
    except MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line, col = (mark.line + 1, mark.column + 1) if mark else (0, 0)
        problem = (e.problem or "invalid YAML").strip()
        if "duplicate key" in problem or "found duplicate key" in str(e):
            m = re.search(r'duplicate key "?([^"\s]+)"?', str(e))
            problem = f"duplicate key '{m.group(1)}'" if m else "duplicate key"
        raise InputError(Location(file, line, col), problem) from None
    except YAMLError as e:
        raise InputError(Location(file, 1, 1), f"invalid YAML: {e}") from None
    except ValueError as e:  # a scalar the constructor cannot convert; the scan names most
        raise InputError(Location(file, 1, 1), f"invalid YAML value: {e}") from None


def plain(node: Any) -> Any:
    """ruamel round-trip nodes -> plain dict/list/scalars (for validation)."""
    if isinstance(node, dict):
        return {str(k): plain(v) for k, v in node.items()}
    if isinstance(node, list):
        return [plain(v) for v in node]
    if isinstance(node, bool):
        return bool(node)
    if isinstance(node, int):
        return int(node)
    if isinstance(node, float):
        return float(node)
    if isinstance(node, str):
        return str(node)
    return node


class Positions:
    """Looks up the (line, col) of a key path in the loaded document."""

    def __init__(self, file: str, root: Any) -> None:
        self.file = file
        self.root = root

    def loc(self, path: tuple[Any, ...], *, key: bool = False) -> Location:
        """Location of the value at ``path`` (of its key when ``key``), or of the deepest
        existing parent when the path does not exist (a missing key)."""
        node = self.root
        line, col = 1, 1
        if hasattr(node, "lc"):
            line, col = node.lc.line + 1, node.lc.col + 1
        for i, part in enumerate(path):
            last = i == len(path) - 1
            if isinstance(node, CommentedMap) and part in node:
                pos = node.lc.key(part) if (key and last) else node.lc.value(part)
                if pos is None or node[part] is None:  # an empty value: point at its key
                    pos = node.lc.key(part)
                if pos:
                    line, col = pos[0] + 1, pos[1] + 1
                node = node[part]
            elif isinstance(node, CommentedSeq) and isinstance(part, int) and part < len(node):
                pos = node.lc.item(part)
                if pos:
                    line, col = pos[0] + 1, pos[1] + 1
                node = node[part]
            else:
                break
        return Location(self.file, line, col, keypath(path))


def keypath(path: tuple[Any, ...]) -> str:
    """``formations[2].shape.circle`` for the data path ``("formations", 2, "shape", "circle")``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + escaped(str(part))
    return out
