"""Error messages for a show designer: pydantic's first error positioned and reworded,
unknown keys with a close suggestion (or where the key belongs) and the valid keys.

Every message is an :class:`~showc.model.InputError` that reads
``FILE:LINE:COL: key.path: message``; values shown in it are bounded in length and never
carry raw control characters.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from showc.model import InputError, Location
from showc.parse.schema import PLACES, model_at
from showc.parse.yaml import Positions, keypath

# Spelling variants too far apart to be suggested as typos.
_SYNONYMS = {"colour": "color", "centre": "center", "rotation": "rotate"}


def unknown_key_message(key: str, valid: list[str], parent: str, model: Any = None) -> str:
    """``unknown key 'KEY' in PARENT`` + a close, different suggestion + the valid keys."""
    msg = f"unknown key {key!r} in {parent}"  # repr escapes control characters
    elsewhere = [place for m, place in PLACES.items() if m is not model and key in m.model_fields]
    near = [_SYNONYMS[key]] if _SYNONYMS.get(key) in valid else close_match(key, valid)
    if near and near[0] != key:
        msg += f" (did you mean {near[0]!r}?)"
    elif elsewhere:
        msg += f" ({key!r} belongs {elsewhere[0]})"
    return msg + "; valid keys here: " + ", ".join(valid)


def close_match(word: str, candidates: list[str]) -> list[str]:
    """The candidate a typo of ``word`` most likely meant: within one edit (a wrong, missing,
    extra or swapped letter), two for words over six letters; [] when none is that close."""
    budget = 1 if len(word) <= 6 else 2
    best = sorted((_edits(word, c), c) for c in candidates if c != word)
    return [best[0][1]] if best and best[0][0] <= budget else []


def _edits(a: str, b: str) -> int:
    """Optimal-string-alignment distance (Levenshtein plus adjacent swaps); 3 if longer."""
    if abs(len(a) - len(b)) > 2 or len(a) > 64:
        return 3
    d = [[i + j if i * j == 0 else 0 for j in range(len(b) + 1)] for i in range(len(a) + 1)]
    for i in range(1, len(a) + 1):
        for j in range(1, len(b) + 1):
            cost = int(a[i - 1] != b[j - 1])
            d[i][j] = min(d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                d[i][j] = min(d[i][j], d[i - 2][j - 2] + 1)
    return d[-1][-1]


def shown_value(value: Any) -> str:
    """A value for an error message: bounded in length, never raw control characters."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 200:
        return f"a number of about {int(value.bit_length() * 0.30103)} digits"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


_TYPE_WORDS = {
    "float_type": "a number",
    "int_type": "a whole number",
    "string_type": "a string",
    "literal_error": "'auto'",
    "dict_type": "a mapping",
    "list_type": "a list",
    "tuple_type": "a list",
    "model_type": "a mapping",
}


def validation_error(err: ValidationError, pos: Positions) -> InputError:
    """The first pydantic error, positioned and worded for a show designer."""
    # A mistyped key explains the "missing" error it causes: report unknown keys first.
    errors = sorted(err.errors(), key=lambda e: e["type"] != "extra_forbidden")
    first = errors[0]
    data_path = tuple(p for p in first["loc"] if isinstance(p, int | str) and not _is_branch(p))
    # Union errors arrive once per branch at the same place: merge their wording.
    same = [
        e
        for e in errors
        if tuple(p for p in e["loc"] if isinstance(p, int | str) and not _is_branch(p)) == data_path
    ]
    kind = first["type"]
    if kind == "extra_forbidden":
        where = pos.loc(data_path, key=True)
        parent = keypath(data_path[:-1]) or "the show"
        model = model_at(data_path[:-1])
        valid = list(model.model_fields) if model is not None else []
        return InputError(where, unknown_key_message(str(data_path[-1]), valid, parent, model))
    if kind == "missing" and data_path and isinstance(data_path[-1], int):
        where = pos.loc(data_path[:-1])
        return InputError(where, "too few items: give a list like [x, y, z]")
    if kind == "too_long":
        return InputError(pos.loc(data_path), "too many items: " + first["msg"].lower())
    if kind == "missing":
        where = pos.loc(data_path)
        return InputError(
            Location(where.file, where.line, where.col, keypath(data_path)), "required key missing"
        )
    if len(same) > 1 and all(e["type"] in _TYPE_WORDS for e in same):
        words = " or ".join(dict.fromkeys(_TYPE_WORDS[e["type"]] for e in same))
        msg = f"should be {words}"
    else:
        msg = first["msg"]
        msg = msg[0].lower() + msg[1:] if msg else msg
        msg = msg.replace("input should", "should").replace("value should", "should")
    got = first.get("input")
    if not isinstance(got, dict | list):
        msg += f", got {shown_value(got)}"
    return InputError(pos.loc(data_path), msg)


def _is_branch(part: Any) -> bool:
    # pydantic names union branches in loc ("float", "literal['auto']", "function-after[...]").
    return isinstance(part, str) and (
        part in {"float", "int", "str", "tuple[int, int, int]"}
        or part.startswith(("literal[", "function-", "constrained-", "tuple[", "list["))
    )
