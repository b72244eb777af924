"""Moved to :mod:`showc.model` (errors, show, limits, findings, plan); kept so every existing
``from showc.show import ...`` works."""

from showc.model import *  # noqa: F403 - the old path re-exports every record
from showc.model import __all__  # noqa: F401
