"""A campaign's results summed up: rates with Wilson intervals, percentiles, near misses.

``CampaignReport.from_trials(trials, ...)`` over the ``run_trial`` dicts. The
collision-free rate counts trials where no pair (failed drones included) came nearer than
``min_separation``; the healthy rate counts pairs of healthy drones only; the pass rate adds
the formation tolerance. Each rate comes with a 95 % Wilson score interval (exact enough
at 0 % and 100 %, where the normal approximation collapses to a point).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

PERCENTILES = (0, 1, 5, 50, 95, 100)


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % (z = 1.96) Wilson score interval of a rate of k successes in n trials."""
    if n <= 0:
        return (0.0, 1.0)
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    lo = 0.0 if k == 0 else max(0.0, mid - half)
    hi = 1.0 if k == n else min(1.0, mid + half)
    return (lo, hi)


def percentiles(x: list[float]) -> dict[str, float]:
    """{'p0': ..., 'p50': ..., 'p100': ...} of x (NaN when empty)."""
    a = np.asarray(x, dtype=float)
    if a.size == 0:
        return {f"p{p}": math.nan for p in PERCENTILES}
    return {f"p{p}": float(np.percentile(a, p)) for p in PERCENTILES}


@dataclass(frozen=True)
class Rate:
    """k of n trials, the rate and its 95 % Wilson interval."""

    k: int
    n: int

    @property
    def value(self) -> float:
        return self.k / self.n if self.n else math.nan

    @property
    def interval(self) -> tuple[float, float]:
        return wilson(self.k, self.n)

    def to_dict(self) -> dict:
        lo, hi = self.interval
        return {"k": self.k, "n": self.n, "rate": self.value, "ci95": [lo, hi]}

    def text(self) -> str:
        lo, hi = self.interval
        return (
            f"{100 * self.value:.1f} % ({self.k}/{self.n}, 95 % CI {100 * lo:.1f}-{100 * hi:.1f} %)"
        )


@dataclass(frozen=True)
class CampaignReport:
    """The campaign's figures (see the module docstring); ``trials`` the per-trial dicts."""

    show: str
    drones: int
    min_separation: float
    tolerance: float
    settings: dict
    trials: tuple[dict, ...]
    collision_free: Rate
    healthy_collision_free: Rate
    passed: Rate
    min_separation_pct: dict[str, float]
    min_separation_healthy_pct: dict[str, float]
    formation_error_pct: dict[str, float]
    near_misses: dict[str, int] = field(default_factory=dict)
    worst_seed: int | None = None
    timing: dict[str, float] = field(default_factory=dict)

    @staticmethod
    def from_trials(
        trials: list[dict],
        *,
        show: str,
        drones: int,
        min_separation: float,
        tolerance: float,
        settings: dict,
        timing: dict[str, float] | None = None,
    ) -> CampaignReport:
        ts = sorted(trials, key=lambda t: t["seed"])
        n = len(ts)
        near: Counter[str] = Counter()
        for t in ts:  # summed over trials, per segment
            near.update(t["near_misses"])
        worst = min(ts, key=lambda t: (t["min_separation"], -t["collisions"]), default=None)
        return CampaignReport(
            show=show,
            drones=drones,
            min_separation=min_separation,
            tolerance=tolerance,
            settings=settings,
            trials=tuple(ts),
            collision_free=Rate(sum(t["collisions"] == 0 for t in ts), n),
            healthy_collision_free=Rate(sum(t["healthy_collisions"] == 0 for t in ts), n),
            passed=Rate(sum(bool(t["passed"]) for t in ts), n),
            min_separation_pct=percentiles([t["min_separation"] for t in ts]),
            min_separation_healthy_pct=percentiles([t["min_separation_healthy"] for t in ts]),
            formation_error_pct=percentiles([t["max_formation_error"] for t in ts]),
            near_misses=dict(near),
            worst_seed=None if worst is None else int(worst["seed"]),
            timing=dict(timing or {}),
        )

    def to_dict(self) -> dict:
        return {
            "schema": "showc.robustness.report v1",
            "show": self.show,
            "drones": self.drones,
            "min_separation": self.min_separation,
            "tolerance": self.tolerance,
            "settings": self.settings,
            "collision_free": self.collision_free.to_dict(),
            "healthy_collision_free": self.healthy_collision_free.to_dict(),
            "passed": self.passed.to_dict(),
            "min_separation_percentiles": self.min_separation_pct,
            "min_separation_healthy_percentiles": self.min_separation_healthy_pct,
            "formation_error_percentiles": self.formation_error_pct,
            "near_misses": self.near_misses,
            "worst_seed": self.worst_seed,
            "timing": self.timing,
            "trials": list(self.trials),
        }

    def summary(self) -> list[str]:
        """The report as text lines (the command prints them)."""

        def pct(d: dict[str, float]) -> str:
            return "  ".join(f"{k} {v:.3f}" for k, v in d.items())

        out = [
            f"{self.show}: {len(self.trials)} trials, {self.drones} drones, "
            f"min_separation {self.min_separation:g} m, formation tolerance {self.tolerance:g} m",
            f"  collision-free (all drones):     {self.collision_free.text()}",
            f"  collision-free (healthy drones): {self.healthy_collision_free.text()}",
            f"  passed (+ formations reached):   {self.passed.text()}",
            f"  min separation m:  {pct(self.min_separation_pct)}",
            f"  healthy pairs m:   {pct(self.min_separation_healthy_pct)}",
            f"  formation error m: {pct(self.formation_error_pct)}",
        ]
        if self.near_misses:
            out.append("  near misses (distinct pairs, summed over trials):")
            out += [f"    {k}: {v}" for k, v in self.near_misses.items()]
        if self.worst_seed is not None:
            out.append(f"  worst trial: seed {self.worst_seed}")
        return out
