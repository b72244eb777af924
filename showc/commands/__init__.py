"""Subcommands beyond compile / check / preview / export, one module each.

Each module named in :data:`MODULES` defines ``register(sub)``, which adds its subparser to
the ``showc`` command line and sets ``func`` to a function ``(args) -> exit code``. A module
imports only argparse at the top: its heavy imports go inside ``func``, so ``showc --help``
stays fast. Errors are raised as :class:`showc.model.InputError` / ``ShowcError`` and turned
into one line and exit 2 by :func:`showc.cli.main`, like every other command.
"""

from __future__ import annotations

import argparse
import importlib

# In the order ``showc --help`` lists them.
MODULES: tuple[str, ...] = ("beats", "times", "robustness")


def register_all(sub: argparse._SubParsersAction) -> None:
    """Add every subcommand in :data:`MODULES` to ``sub``."""
    for name in MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
