"""LED colours over time: ``colors_at(plan, times, show=...) -> (T, N, 4) uint8``.

One idea per module: :mod:`~showc.lights.core` (keyframe colours through each transition,
``blend``/``dim``/``keep``, and the effects layered over each formation), ``color``
(sRGB <-> linear-light RGB), and one module per effect (``solid``, ``fade``,
``gradient``, ``image``, ``sparkle``, ``pulse``). The per-frame colours this returns are
the one source of truth for what the drones show.
"""

from showc.lights.core import colors_at

__all__ = ["colors_at"]
