"""Benchmark showc.assign on the instances shows are made of, beside dense scipy.

    python benchmarks/assign.py [--sizes 1000 5000 20000 50000] [--families svg_fill home ...]
        [--pairs svg_fill:home home:sphere ...] [--dense-max 5000] [--timeout 600]
        [--cache DIR] [--jsonl FILE]

Families (each sized for about 2 m spacing at N drones, formations in the vertical xz plane as
shows place them): ``svg_fill`` and ``svg_outline`` (shows/logo.svg), ``mesh_surface`` and
``mesh_volume`` (shows/rocket.glb, FCC lattice), ``text_fill`` (hexagonal lattice), the
primitives ``sphere`` (surface) and ``disk`` (filled, hexagonal), and ``home`` (the square home
grid on the ground). By default every ordered pair of the chosen families runs (both
directions), or only the given ``--pairs``. Each case runs in a fresh subprocess: CPU seconds
(process time: the machine is shared), wall seconds and peak resident memory (ru_maxrss,
including the ~150 MB interpreter + numpy/scipy/numba baseline) are its own; building the
shapes is not timed (``--cache DIR`` keeps the sampled formations as .npy files so that a
long run samples each family and size once). ``--jsonl FILE`` appends every measured row as
JSON. ``--legacy`` adds the old synthetic families (clouds, grid_sphere, scaled_copy).
"""

from __future__ import annotations

import argparse
import itertools
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
#: family -> (shape mapping, size coefficient, exponent): size = coef * N ** exponent (m).
SHAPES = {
    "svg_fill": ("{svg: logo.svg, mode: fill}", 3.3, 0.5),
    "svg_outline": ("{svg: logo.svg, mode: outline}", 0.22, 1.0),
    "mesh_surface": ("{mesh: rocket.glb, fill: surface}", 2.2, 0.5),
    "mesh_volume": ("{mesh: rocket.glb, fill: volume}", 5.5, 1 / 3),
    "text_fill": ('{text: "SHOWC", mode: fill}', 7.6, 0.5),
    "sphere": ("{sphere: {radius: %.3f}}", 0.57, 0.5),
    "disk": ("{circle: {radius: %.3f}, mode: fill}", 1.05, 0.5),
}
FAMILIES = (*SHAPES, "home")
_ONE = "formations:\n  - name: f\n    at: 60.0\n    shape: %s\n%s    center: [0, 0, %.3f]\nland: 120.0\n"
LEGACY = ("clouds", "grid_sphere", "scaled_copy")


def formation(family: str, n: int) -> np.ndarray:
    """(N, 3) targets in m for one show family, through the show parser and shape sampler."""
    from showc.parse import parse_show
    from showc.shapes import sample_formation

    if family in LEGACY:
        raise ValueError(family)
    base = f"show: bench\ndrones: {n}\nseed: 0\nhome: {{spacing: 3.0}}\n"
    base += "limits: {min_separation: 0.5, max_altitude: 100000.0}\n"
    if family == "home":
        return parse_show(base + _ONE % ("{sphere: {radius: 50}}", "", 80.0)).home.positions(n)
    spec, coef, expo = SHAPES[family]
    size = coef * n**expo
    if "%" in spec:
        spec, sized = spec % size, ""
    else:
        sized = f"    size: {size:.3f}\n"
    z = 20.0 + (2 * size if family in ("sphere", "disk") else size) / 2
    show = parse_show(base + _ONE % (spec, sized, z), base_dir=ROOT / "shows")
    f = show.formations[0]
    return sample_formation(f, n, limits=show.limits, rng=show.rng(1)).points


def legacy(family: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The old synthetic families, (N, 3) starts and goals in metres, spacing about 2 m."""
    rng = np.random.default_rng(n)
    side = 2.0 * n ** (1 / 3)
    if family == "clouds":
        a = rng.uniform(0, side, (n, 3))
        return a, rng.uniform(0, side, (n, 3)) * [1.5, 1.0, 0.7] + [100.0, 0.0, 50.0]
    if family == "grid_sphere":
        k = int(np.ceil(np.sqrt(n)))
        ij = np.stack(np.meshgrid(np.arange(k), np.arange(k), indexing="ij"), -1).reshape(-1, 2)
        a = np.column_stack([2.0 * ij[:n], np.zeros(n)])
        r = np.sqrt(n / np.pi)
        t = np.arange(n) + 0.5
        phi, th = np.arccos(1 - 2 * t / n), np.pi * (1 + 5**0.5) * t
        g = np.column_stack(
            [r * np.cos(th) * np.sin(phi), r * np.sin(th) * np.sin(phi), 60 + r + r * np.cos(phi)]
        )
        return a, g
    a = rng.uniform(0, side, (n, 3))
    return a, 1.25 * a + [40.0, 10.0, 20.0]


def cached(family: str, n: int, cache: str | None) -> np.ndarray:
    """``formation``, kept in the folder ``cache`` (if given) as FAMILY_N.npy."""
    if not cache:
        return formation(family, n)
    path = Path(cache) / f"{family}_{n}.npy"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        np.save(path, formation(family, n))
    return np.load(path)


def instance(family: str, n: int, cache: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) starts and goals in m: a legacy family, or "SRC:DST" of two show families."""
    if family in LEGACY:
        return legacy(family, n)
    src, dst = family.split(":")
    return cached(src, n, cache), cached(dst, n, cache)


def run_case(family: str, n: int, method: str, cache: str | None) -> dict:
    sys.path.insert(0, str(ROOT))
    a, g = instance(family, n, cache)
    from scipy.spatial import cKDTree

    spacing = [float(cKDTree(p).query(p, 2)[0][:, 1].min()) for p in (a, g)]
    if method == "showc":
        from showc.assign import assign

        assign(a[:1500], g[:1500])  # load the compiled kernels outside the timing
    c0, t0 = time.process_time(), time.perf_counter()
    if method == "showc":
        res = assign(a, g)
        out = {"cost": res.cost, "certified": res.certified, "gap": res.gap, "how": res.method}
    else:
        from scipy.optimize import linear_sum_assignment
        from scipy.spatial.distance import cdist

        c = cdist(a - a.mean(0), g - g.mean(0), "sqeuclidean")
        r, k = linear_sum_assignment(c)
        out = {"cost": float(np.sum((a[r] - g[k]) ** 2))}
    out["cpu"] = time.process_time() - c0
    out["seconds"] = time.perf_counter() - t0
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    out["spacing"] = spacing
    return out


def spawn(family: str, n: int, method: str, timeout: float, cache: str | None) -> dict | None:
    cmd = [sys.executable, __file__, "--case", family, str(n), method]
    cmd += ["--cache", cache] if cache else []
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=True)
    except subprocess.TimeoutExpired:
        return None
    return json.loads(p.stdout.strip().splitlines()[-1])


def solver(how: str) -> str:
    """Short name of the last level's solver from ``Assignment.method``."""
    if "rank-one" in how:
        return "rank-one sort"
    last = how.split("; ")[-1]
    plane = "2D" if how.startswith("projected") else "3D"
    rounds = last[last.index("(") + 1 : last.index(" rounds")]
    if last.startswith("shared"):
        return f"{plane} shared, {last.split('->')[1].split()[0]} positions, {rounds} rd"
    return f"{plane} sparse, {rounds} rd" if last.startswith("sparse") else last


def summary(paths: list[str]) -> None:
    """One row per transition from --jsonl files (later rows of a case replace earlier ones):
    CPU s at every size, wall s and peak MB from 20,000 up, the largest certificate gap, the solver
    at 20,000, dense CPU s and the largest cost difference to dense."""
    rows: dict[str, dict[int, dict]] = {}
    for path in paths:
        for line in Path(path).read_text().splitlines():
            r = json.loads(line)
            case = rows.setdefault(r["pair"], {}).setdefault(r["n"], {})
            case.update({k: r[k] for k in ("showc", "dense") if r[k]})
    sizes = sorted({n for case in rows.values() for n in case})
    fmt = [f"{n:,}" for n in sizes]
    large = [n for n in sizes if n >= 20000]
    print(
        "| transition | CPU s "
        + " | ".join(fmt)
        + "".join(f" | wall s {n:,} | peak MB {n:,}" for n in large)
        + " | certified (max gap m²) | solver at 20,000 | dense CPU s "
        + " | ".join(fmt[:2])
        + " | cost rel. diff |"
    )
    print("|---" + "|---:" * (len(sizes) + 2 * len(large)) + "|---|---" + "|---:" * 3 + "|")
    for pair, case in rows.items():
        s = {n: c["showc"] for n, c in case.items() if "showc" in c}
        d = {n: c["dense"] for n, c in case.items() if "dense" in c}
        cpu = [f"{s[n]['cpu']:.2f}" if n in s else "-" for n in sizes]
        big = s.get(20000)
        wall = " | ".join(
            f"{s[n]['seconds']:.2f} | {s[n]['peak_mb']:.0f}" if n in s else "- | -" for n in large
        )
        ok = all(x["certified"] for x in s.values())
        gap = max(x["gap"] for x in s.values())
        dcpu = [f"{d[n]['cpu']:.2f}" if n in d else "-" for n in sizes[:2]]
        rel = [abs(s[n]["cost"] - d[n]["cost"]) / d[n]["cost"] for n in d if n in s]
        how = solver(big["how"]) if big else "-"
        diff = f"{max(rel):.0e}" if rel else "-"
        name = pair.replace(":", " -> ")
        print(
            f"| {name} | {' | '.join(cpu)} | {wall} | {'yes' if ok else 'NO'} ({gap:.0e}) | "
            f"{how} | {' | '.join(dcpu)} | {diff} |"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 5000, 20000, 50000])
    ap.add_argument("--families", nargs="+", choices=FAMILIES, default=list(FAMILIES))
    ap.add_argument("--pairs", nargs="+", metavar="SRC:DST", help="only these ordered pairs")
    ap.add_argument("--legacy", action="store_true", help="also the old synthetic families")
    ap.add_argument("--dense-max", type=int, default=5000)
    ap.add_argument("--timeout", type=float, default=600.0)
    ap.add_argument("--cache", help="folder keeping the sampled formations (.npy)")
    ap.add_argument("--jsonl", help="append each row as JSON to this file")
    ap.add_argument("--summary", nargs="+", metavar="JSONL", help="print the summary table")
    ap.add_argument("--case", nargs=3, metavar=("FAMILY", "N", "METHOD"))
    args = ap.parse_args()
    if args.summary:
        summary(args.summary)
        return
    if args.case:
        print(json.dumps(run_case(args.case[0], int(args.case[1]), args.case[2], args.cache)))
        return
    cases = args.pairs or [f"{s}:{d}" for s, d in itertools.permutations(args.families, 2)]
    if args.legacy:
        cases = [*cases, *LEGACY]
    print(
        time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "| 2 shared cores, other jobs running"
    )
    head = (
        "| transition | N | spacing m | showc CPU s | wall s | peak MB | certified (gap m^2) "
        "| solver | dense CPU s | wall s | peak MB | rel diff |"
    )
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    for family in cases:
        for n in args.sizes:
            s = spawn(family, n, "showc", args.timeout, args.cache)
            d = spawn(family, n, "dense", args.timeout, args.cache) if n <= args.dense_max else None
            if args.jsonl:
                with open(args.jsonl, "a") as out:
                    out.write(json.dumps({"pair": family, "n": n, "showc": s, "dense": d}) + "\n")
            if s:
                how = "rank-one sort" if "rank-one" in s["how"] else s["how"].split("; ")[-1]
                how = ("2D plane; " + how) if s["how"].startswith("projected") else how
                sp = "/".join(f"{x:.1f}" for x in s["spacing"])
                sc = (
                    f"{sp} | {s['cpu']:.2f} | {s['seconds']:.2f} | {s['peak_mb']:.0f} | "
                    f"{s['certified']} ({s['gap']:.1e}) | {how}"
                )
            else:
                sc = "| timeout | | | | |"
            if d:
                rel = (s["cost"] - d["cost"]) / d["cost"] if s else float("nan")
                dc = f"{d['cpu']:.2f} | {d['seconds']:.2f} | {d['peak_mb']:.0f} | {rel:.1e}"
            else:
                dc = "- | - | - | -" if n > args.dense_max else "timeout | | |"
            print(f"| {family.replace(':', ' -> ')} | {n} | {sc} | {dc} |", flush=True)


if __name__ == "__main__":
    main()
