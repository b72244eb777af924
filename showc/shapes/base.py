"""Records shared by the shape kinds: targets, local samples and the registry entry."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from showc.model import ShapeSpec

WHITE = np.array([255, 255, 255, 255], dtype=np.uint8)


@dataclass(frozen=True)
class Targets:
    """A formation's targets, placed in the world.

    ``points`` (N, 3) float64 m; ``colors`` (N, 4) uint8 RGBA; ``spacing`` the minimum
    pairwise distance of ``points`` in m (inf when N < 2). ``warnings``: plain-text notes
    for the designer (e.g. SVG elements that are not drawn); the pipeline reports them as
    warning findings.
    """

    points: np.ndarray
    colors: np.ndarray
    spacing: float
    warnings: tuple[str, ...] = ()


@dataclass(frozen=True)
class Local:
    """What a kind's sampler returns, in the shape's local frame (u right, v up, w out).

    ``points`` (n, 3); ``colors`` (n, 4) uint8 or None (then the formation colour or
    white); ``extent`` (M, 3) points whose bounding box stands for the geometry;
    ``warnings`` notes for the designer (passed on to ``Targets.warnings``).
    """

    points: np.ndarray
    colors: np.ndarray | None
    extent: np.ndarray
    warnings: tuple[str, ...] = ()


@dataclass(frozen=True)
class Param:
    """One parameter of a shape kind: its type check and whether it is required."""

    kind: str  # "length" (finite number > 0), "number" (finite), "text", "path"
    required: bool = True
    default: Any = None


@dataclass(frozen=True)
class ShapeKind:
    """A registry entry: parameters, supported modes/fills, and the sampler.

    ``sample(spec, params, n, rng) -> Local`` with ``params`` already checked.
    ``needs_size``: the kind has no natural size (svg, mesh), so ``size`` is required.
    """

    sample: Callable[[ShapeSpec, dict[str, Any], int, np.random.Generator], Local]
    params: dict[str, Param] = field(default_factory=dict)
    modes: tuple[str, ...] = ("outline",)
    fills: tuple[str, ...] = ("surface",)
    needs_size: bool = False
    doc: str = ""
