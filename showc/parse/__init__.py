"""Parse a YAML show file into a validated :class:`showc.model.Show`.

One idea per module, in the order a file goes through them:

- :mod:`~showc.parse.yaml`: read the text (size, NUL bytes, UTF-8), scan the YAML events
  (no anchors or aliases, no absurd numbers, no lone surrogates), load it with every
  key's line and column (duplicate keys refused);
- :mod:`~showc.parse.schema`: the pydantic models (unknown keys, types and ranges);
- :mod:`~showc.parse.errors`: the first validation error, positioned and worded for a
  show designer (key suggestions, the valid keys);
- :mod:`~showc.parse.colors` and :mod:`~showc.parse.shape`: colours, shape specs and
  asset paths;
- :mod:`~showc.parse.build`: the rules that span several keys, and :func:`parse_show` /
  :func:`load_show`.

Every error is an :class:`~showc.model.InputError` that reads
``FILE:LINE:COL: key.path: message``.
"""

from showc.parse.build import MAX_FORMATION_DRONES, load_show, parse_show
from showc.parse.colors import COLOR_FORMS, parse_color
from showc.parse.errors import unknown_key_message
from showc.parse.schema import MAX_DRONES, MAX_FORMATIONS, MAX_SEED
from showc.parse.shape import ASSET_KINDS, SHAPE_KINDS, SHAPE_SIDE_KEYS, SIZED_KINDS
from showc.parse.yaml import MAX_NUMBER_CHARS, MAX_SHOW_BYTES

__all__ = [
    "ASSET_KINDS",
    "COLOR_FORMS",
    "MAX_DRONES",
    "MAX_FORMATIONS",
    "MAX_FORMATION_DRONES",
    "MAX_NUMBER_CHARS",
    "MAX_SEED",
    "MAX_SHOW_BYTES",
    "SHAPE_KINDS",
    "SHAPE_SIDE_KEYS",
    "SIZED_KINDS",
    "load_show",
    "parse_color",
    "parse_show",
    "unknown_key_message",
]
