"""Time the shapes stage and measure its quality against farthest-point sampling (FPS).

    python benchmarks/shapes.py [--sizes 1000 5000 20000] [--no-pathological]

Quality rows: one per (shape, mode, N): CPU and wall seconds, minimum spacing, evenness
(minimum / mean nearest-neighbour distance), spacing / FPS spacing (greedy FPS of a fine
sampling of the same geometry) and coverage (the farthest point of that sampling from
any target, in mean target spacings). Assets are the bundled shows' logo.svg and
rocket.glb, placed at size 200 m.

Pathological rows (each in its own process, so that its peak resident memory is its
own): a stroked star polygon of 73 self-crossing segments (the reported 6-minute,
4.3 GB fill), 2,000 hatching strokes 0.5 units apart, 4,000 tiny squares; both modes.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from showc.shapes import drawing, evenness, sample_formation
from showc.shapes.drawing import Item
from showc.shapes.fps import farthest_point_indices
from showc.shapes.polyline import curve_length, resample
from showc.show import Formation, Limits, ShapeSpec

SHOWS = Path(__file__).resolve().parents[1] / "shows"

CASES = [
    ("rocket.glb", "mesh", {"fill": "surface"}),
    ("rocket.glb", "mesh", {"fill": "volume"}),
    ("sphere r=100", "sphere", {}),
]


def nn(p: np.ndarray) -> np.ndarray:
    return cKDTree(p).query(p, k=2)[0][:, 1]


def outline_dense(items: list[Item], n: int) -> np.ndarray:
    lines = drawing.outline_lines(items)
    total = sum(curve_length(ln) for ln in lines)
    pts = np.vstack([ln.points for ln in lines])
    w, h = np.ptp(pts, axis=0)
    s_box = np.sqrt(max(w * h, 1e-6 * max(w, h) ** 2) / n) * 1.2
    step = max(min(total / (40 * n + 200), s_box / 12), total / 1_200_000)
    return np.vstack([resample(ln.points, ln.closed, step) for ln in lines])


def fill_dense(items: list[Item], n: int) -> np.ndarray:
    import shapely

    regs = [drawing.item_region(it) for it in items if it.fill is not None]
    if not any(not r.is_empty for r in regs):
        regs = [drawing._stroke_region(it) for it in items if it.stroke is not None]
    reg = shapely.union_all([r for r in regs if not r.is_empty])
    h = np.sqrt(reg.area / (40 * n + 200))
    x0, y0, x1, y1 = reg.bounds
    while (x1 - x0) / h * (y1 - y0) / h > 4e6:
        h *= 1.5
    g = np.stack(np.meshgrid(np.arange(x0, x1, h), np.arange(y0, y1, h)), -1).reshape(-1, 2)
    shapely.prepare(reg)
    return g[shapely.contains_xy(reg, g[:, 0], g[:, 1])]


def quality(pts: np.ndarray, dense: np.ndarray) -> tuple[float, float, float, float]:
    """(min spacing, evenness, spacing / FPS spacing, coverage) of ``pts`` on ``dense``."""
    d = nn(pts)
    fps = dense[farthest_point_indices(dense, len(pts))]
    cover = float(cKDTree(pts).query(dense)[0].max() / d.mean())
    return float(d.min()), float(d.min() / d.mean()), float(d.min() / nn(fps).min()), cover


def row(name: str, mode: str, n: int, cpu: float, wall: float, q, mb: str = "") -> str:
    sp, ev, ratio, cover = q
    return (
        f"{name:<14} {mode:<8} {n:>6} {cpu:>7.2f} {wall:>7.2f} {sp:>10.3f} {ev:>9.3f} "
        f"{ratio:>9.2f} {cover:>9.2f} {mb:>8}"
    )


def drawing_rows(sizes: list[int]) -> None:
    from showc.shapes.svg import load_drawing

    items, _ = load_drawing(SHOWS / "logo.svg")
    for mode in ("outline", "fill"):
        fn = drawing.sample_fill if mode == "fill" else drawing.sample_outline
        for n in sizes:
            t, w = time.process_time(), time.perf_counter()
            pts, _ = fn(items, n)
            cpu, wall = time.process_time() - t, time.perf_counter() - w
            dense = (fill_dense if mode == "fill" else outline_dense)(items, n)
            print(row("logo.svg", mode, n, cpu, wall, quality(pts, dense)), flush=True)


def other_rows(sizes: list[int]) -> None:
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
        for n in sizes:
            t, w = time.process_time(), time.perf_counter()
            tg = sample_formation(f, n, limits=Limits(), rng=np.random.default_rng(0))
            cpu, wall = time.process_time() - t, time.perf_counter() - w
            mode = side.get("mode") or side.get("fill") or "surface"
            d = nn(tg.points)
            q = (tg.spacing, evenness(tg.points), float("nan"), float("nan"))
            assert abs(d.min() - tg.spacing) < 1e-9
            print(row(asset, mode, n, cpu, wall, q), flush=True)


def _star(k: int, step: int, r: float) -> np.ndarray:
    a = 2 * np.pi * (np.arange(k) * step % k) / k
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def pathological(name: str) -> list[Item]:
    red = (255, 0, 0, 255)
    if name == "star-73":
        return [Item(((_star(73, 36, 500.0), True),), None, red, 3.0)]
    if name == "hatch-2000":
        return [
            Item(((np.array([[0.0, i * 0.5], [1000.0, i * 0.5 + 300.0]]), False),), None, red, 0.3)
            for i in range(2000)
        ]
    rng = np.random.default_rng(0)
    out = []
    for _ in range(4000):
        x, y = rng.uniform(0, 1000, 2)
        w, h = rng.uniform(0.2, 3.0, 2)
        sq = np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]])
        out.append(Item(((sq, True),), red, (0, 0, 0, 255), 0.2))
    return out


PATHOLOGICAL = [("star-73", 300), ("hatch-2000", 1000), ("tiny-4000", 1000)]


def one(name: str, mode: str, n: int) -> None:
    items = pathological(name)
    fn = drawing.sample_fill if mode == "fill" else drawing.sample_outline
    t, w = time.process_time(), time.perf_counter()
    pts, _ = fn(items, n)
    cpu, wall = time.process_time() - t, time.perf_counter() - w
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    dense = (fill_dense if mode == "fill" else outline_dense)(items, n)
    print(json.dumps({"q": quality(pts, dense), "cpu": cpu, "wall": wall, "mb": peak}))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 5000, 20000])
    ap.add_argument("--no-pathological", action="store_true")
    ap.add_argument("--one", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        one(args.one[0], args.one[1], int(args.one[2]))
        return
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print(
        f"{'shape':<14} {'mode':<8} {'N':>6} {'cpu s':>7} {'wall s':>7} {'spacing':>10} "
        f"{'evenness':>9} {'vs FPS':>9} {'coverage':>9} {'peak MB':>8}"
    )
    if not args.no_pathological:
        for name, n in PATHOLOGICAL:
            for mode in ("outline", "fill"):
                out = subprocess.run(
                    [sys.executable, __file__, "--one", name, mode, str(n)],
                    capture_output=True,
                    text=True,
                    check=True,
                ).stdout
                r = json.loads(out.strip().splitlines()[-1])
                print(row(name, mode, n, r["cpu"], r["wall"], r["q"], f"{r['mb']:.0f}"))
    drawing_rows(args.sizes)
    other_rows(args.sizes)


if __name__ == "__main__":
    main()
