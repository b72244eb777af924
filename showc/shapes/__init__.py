"""Shapes: a formation's shape -> exactly N evenly spaced, coloured targets.

``sample_formation(formation, n, *, limits, rng)`` looks the shape kind up in
:data:`KINDS` (circle, sphere, grid, line, box, text, svg, mesh), checks its
parameters, samples ``n`` points in the shape's local frame and places them in the
world (``plane``, ``rotate``, ``size``, ``center``; see :mod:`showc.shapes.place`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from showc.model import MAX_EXTENT, Formation, InputError, Limits, ShapeSpec
from showc.shapes import place
from showc.shapes.base import WHITE, Local, Param, ShapeKind, Targets
from showc.shapes.quality import evenness, min_spacing, nn_distances


def _registry() -> dict[str, ShapeKind]:
    from showc.shapes import mesh, primitives, svg, text

    return {
        **primitives.KINDS,
        "text": text.KIND,
        "svg": svg.KIND,
        "mesh": mesh.KIND,
    }


KINDS: dict[str, ShapeKind] = _registry()


def _check_params(spec: ShapeSpec, kind: ShapeKind) -> dict[str, Any]:
    params = dict(spec.params or {})
    out: dict[str, Any] = {}
    for key in params:
        if key not in kind.params:
            allowed = ", ".join(k for k in kind.params if k != "value") or "none"
            raise InputError(
                spec.loc(key), f"unknown parameter '{key}' for {spec.kind} (allowed: {allowed})"
            )
    for key, p in kind.params.items():
        if key not in params:
            if p.required:
                raise InputError(spec.loc(), f"{spec.kind} needs parameter '{key}'")
            out[key] = p.default
            continue
        value = params[key]
        where = spec.loc(key)
        if p.kind in ("length", "number"):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(where, f"{key} must be a number, got {value!r}")
            value = float(value)
            if not np.isfinite(value):
                raise InputError(where, f"{key} must be finite, got {value!r}")
            if p.kind == "length" and value <= 0:
                raise InputError(where, f"{key} must be > 0 m, got {value:g}")
            if abs(value) > MAX_EXTENT:
                raise InputError(where, f"{key} must be at most {MAX_EXTENT:g} m, got {value:g}")
        elif p.kind == "text":
            if not isinstance(value, str) or not value.strip():
                raise InputError(where, f"{key} must be a non-empty string, got {value!r}")
        elif p.kind == "path":
            if not isinstance(value, str | Path):
                raise InputError(where, f"{key} must be a file path, got {value!r}")
            value = Path(value)
            if not value.is_file():
                raise InputError(where, f"file not found: {value}")
        out[key] = value
    return out


def sample_formation(
    formation: Formation, n: int, *, limits: Limits, rng: np.random.Generator
) -> Targets:
    """Exactly ``n`` targets for ``formation``, spread as evenly as the shape allows.

    Returns :class:`Targets` with ``points`` (n, 3) float64 m in the world, ``colors``
    (n, 4) uint8 and ``spacing`` (m), the minimum pairwise distance. A spacing below
    ``limits.min_separation`` is *not* an error here (the pipeline reports it as a
    safety finding). Raises :class:`InputError` for an unknown kind, bad parameters or
    a bad asset file. Deterministic given ``rng``.
    """
    spec = formation.shape
    if n < 1:
        raise InputError(formation.where, f"need at least one drone, got {n}")
    kind = KINDS.get(spec.kind)
    if kind is None:
        raise InputError(
            spec.loc(),
            f"unknown shape kind '{spec.kind}' (known: {', '.join(sorted(KINDS))})",
        )
    if spec.plane not in place.PLANES:
        raise InputError(spec.loc("plane"), f"plane must be one of xy, xz, yz, got {spec.plane!r}")
    if spec.mode not in kind.modes and spec.mode != "outline":
        raise InputError(
            spec.loc("mode"),
            f"mode '{spec.mode}' is not available for {spec.kind} (use: {', '.join(kind.modes)})",
        )
    if spec.fill not in kind.fills and spec.fill != "surface":
        raise InputError(
            spec.loc("fill"),
            f"fill '{spec.fill}' is not available for {spec.kind} (use: {', '.join(kind.fills)})",
        )
    if kind.needs_size and formation.size is None:
        raise InputError(formation.where, f"a {spec.kind} shape needs 'size' (m)")
    params = _check_params(spec, kind)
    local = kind.sample(spec, params, n, rng)
    if local.points.shape != (n, 3) or not np.isfinite(local.points).all():
        raise InputError(spec.loc(), f"{spec.kind}: could not place {n} points on this shape")
    m, scale, offset = place.placement(
        local.extent,
        plane=spec.plane,
        rotate=formation.rotate,
        size=formation.size,
        center=formation.center,
    )
    if scale <= 0 or not np.isfinite(scale):
        raise InputError(spec.loc(), f"{spec.kind}: the shape has zero size")
    points = place.apply(local.points, m, scale, offset)
    colors = _colors(formation, local, n)
    return Targets(
        points=points, colors=colors, spacing=min_spacing(points), warnings=local.warnings
    )


def _colors(formation: Formation, local: Local, n: int) -> np.ndarray:
    if formation.color is not None:
        rgb = np.array([*formation.color, 255], dtype=np.uint8)
        return np.tile(rgb, (n, 1))
    if local.colors is None:
        return np.tile(WHITE, (n, 1))
    c = np.asarray(local.colors, dtype=np.uint8).reshape(n, 4).copy()
    c[:, 3] = 255
    return c


__all__ = [
    "KINDS",
    "Local",
    "Param",
    "ShapeKind",
    "Targets",
    "evenness",
    "min_spacing",
    "nn_distances",
    "sample_formation",
]
