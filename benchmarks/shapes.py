"""Time the shapes stage: 1,000 / 5,000 / 20,000 targets from an SVG and from a mesh.

    /work/venv/bin/python benchmarks/shapes.py [--sizes 1000 5000 20000]

Prints one row per (shape, mode, N): wall time, minimum spacing and evenness
(minimum / mean nearest-neighbour distance). Assets are the bundled shows' logo.svg
and rocket.glb, placed at size 200 m so the spacings stay meaningful at 20,000.
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from showc.shapes import evenness, sample_formation
from showc.show import Formation, Limits, ShapeSpec

SHOWS = Path(__file__).resolve().parents[1] / "shows"

CASES = [
    ("logo.svg", "svg", {"mode": "outline"}),
    ("logo.svg", "svg", {"mode": "fill"}),
    ("rocket.glb", "mesh", {"fill": "surface"}),
    ("rocket.glb", "mesh", {"fill": "volume"}),
    ("sphere r=100", "sphere", {}),
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 5000, 20000])
    args = ap.parse_args()
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print(f"{'shape':<14} {'mode':<8} {'N':>6} {'time s':>8} {'spacing m':>10} {'evenness':>9}")
    for asset, kind, side in CASES:
        params = {"radius": 100.0} if kind == "sphere" else {"path": SHOWS / asset}
        spec = ShapeSpec(kind, params, **side)
        f = Formation(
            name=asset,
            at=10.0,
            hold=0.0,
            shape=spec,
            center=(0.0, 0.0, 120.0),
            size=None if kind == "sphere" else 200.0,
        )
        for n in args.sizes:
            t0 = time.perf_counter()
            t = sample_formation(f, n, limits=Limits(), rng=np.random.default_rng(0))
            dt = time.perf_counter() - t0
            mode = side.get("mode") or side.get("fill") or "surface"
            print(
                f"{asset:<14} {mode:<8} {n:>6} {dt:>8.2f} {t.spacing:>10.3f} "
                f"{evenness(t.points):>9.3f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
