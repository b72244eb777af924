"""Benchmark showc.assign against dense scipy linear_sum_assignment.

    python benchmarks/assign.py [--sizes 1000 5000 10000 20000] [--dense-max 5000]

Three instance families: random clouds far apart, a ground grid -> a sphere 60 m up, one
formation -> a shifted and scaled copy. Each case runs in a fresh subprocess so that the peak
resident memory (ru_maxrss, including the ~100 MB interpreter + numpy/scipy baseline) is its own.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FAMILIES = ("clouds", "grid_sphere", "scaled_copy")


def instance(family: str, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) starts and goals in metres, spacing about 2 m."""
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


def run_case(family: str, n: int, method: str) -> dict:
    sys.path.insert(0, str(ROOT))
    a, g = instance(family, n)
    t0 = time.perf_counter()
    if method == "showc":
        from showc.assign import assign

        res = assign(a, g)
        out = {"cost": res.cost, "certified": res.certified, "gap": res.gap, "how": res.method}
    else:
        from scipy.optimize import linear_sum_assignment
        from scipy.spatial.distance import cdist

        c = cdist(a - a.mean(0), g - g.mean(0), "sqeuclidean")
        r, k = linear_sum_assignment(c)
        out = {"cost": float(np.sum((a[r] - g[k]) ** 2))}
    out["seconds"] = time.perf_counter() - t0
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return out


def spawn(family: str, n: int, method: str, timeout: float) -> dict | None:
    cmd = [sys.executable, __file__, "--case", family, str(n), method]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=True)
    except subprocess.TimeoutExpired:
        return None
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 5000, 10000, 20000])
    ap.add_argument("--dense-max", type=int, default=5000)
    ap.add_argument("--timeout", type=float, default=600.0)
    ap.add_argument("--case", nargs=3, metavar=("FAMILY", "N", "METHOD"))
    args = ap.parse_args()
    if args.case:
        print(json.dumps(run_case(args.case[0], int(args.case[1]), args.case[2])))
        return
    print(
        time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "| 2 shared cores, other jobs running"
    )
    head = "| family | N | showc s | showc peak MB | showc cost m^2 | certified (gap m^2) | dense s | dense peak MB | dense cost m^2 | rel diff |"
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    for family in FAMILIES:
        for n in args.sizes:
            s = spawn(family, n, "showc", args.timeout)
            d = spawn(family, n, "dense", args.timeout) if n <= args.dense_max else None
            sc = (
                f"{s['seconds']:.2f} | {s['peak_mb']:.0f} | {s['cost']:.6e} | "
                f"{s['certified']} ({s['gap']:.1e})"
                if s
                else "timeout | | |"
            )
            if d:
                rel = (s["cost"] - d["cost"]) / d["cost"] if s else float("nan")
                dc = f"{d['seconds']:.2f} | {d['peak_mb']:.0f} | {d['cost']:.6e} | {rel:.1e}"
            else:
                dc = "- | - | - | -" if n > args.dense_max else "timeout | | |"
            print(f"| {family} | {n} | {sc} | {dc} |", flush=True)


if __name__ == "__main__":
    main()
