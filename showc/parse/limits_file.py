"""A limits file (``--limits FILE.yaml``): the keys of a show's ``limits:`` block.

The file holds either ``limits: {...}`` or the keys themselves at the top. They are
validated exactly as in a show file (the same schema, ranges and geofence rules, errors
``FILE:LINE:COL: key: message``); :func:`load_limits_override` returns the keys the file
sets, so they replace only those of the limits they override.
"""

from __future__ import annotations

from dataclasses import fields, replace
from pathlib import Path

from pydantic import ValidationError
from ruamel.yaml.comments import CommentedMap

from showc.model import InputError, Limits
from showc.parse.build import _limits
from showc.parse.errors import validation_error
from showc.parse.schema import _Limits, _Model
from showc.parse.yaml import Positions, load_yaml, plain, read_text


class _LimitsFile(_Model):
    limits: _Limits


def load_limits_override(path: str | Path) -> tuple[Limits, frozenset[str]]:
    """(the limits the file states on top of the defaults, the names it sets)."""
    file = str(path)
    doc = load_yaml(read_text(Path(path), file), file)
    pos = Positions(file, doc)
    if not isinstance(doc, CommentedMap):
        raise InputError(pos.loc(()), "a limits file is a mapping (min_separation: 2.0, ...)")
    data = plain(doc)
    wrapped = "limits" in data
    try:
        lim = _LimitsFile.model_validate(data).limits if wrapped else _Limits.model_validate(data)
    except ValidationError as e:
        raise validation_error(e, pos) from None
    given = frozenset(lim.model_fields_set)
    return _limits(lim, pos), given


def override(base: Limits, path: str | Path) -> Limits:
    """``base`` with every limit the file at ``path`` sets replaced by the file's value."""
    new, given = load_limits_override(path)
    names = {f.name for f in fields(Limits)}
    return replace(base, **{k: getattr(new, k) for k in given if k in names})


__all__ = ["load_limits_override", "override"]
