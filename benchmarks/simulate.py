"""Simulator speed: seconds per control step vs N, and a whole 10-minute show.

Plans are built without the (dense) assignment stage so that 20,000 drones fit: every
formation is an affine image S x + c of the home grid with S symmetric positive definite,
for which keeping drone i on slot i is the optimal squared-distance assignment (cyclic
monotonicity), so the synchronised straight lines are the ones showc would fly. The maps
stretch and tilt the grid differently in each formation, so neighbours change during
transitions.

    /work/venv/bin/python benchmarks/simulate.py [--sizes 10 100 1000 10000 20000]
        [--show-sizes 1000 10000] [--show-minutes 10]
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np

from showc.fly.simulate import simulate
from showc.show import ControllerParams, FlightPlan, HomeGrid, Limits


def spd(angles: tuple[float, float, float], stretch: tuple[float, float, float]) -> np.ndarray:
    """R diag(stretch) R^T for a rotation R by ``angles`` (rad) about x, y, z."""
    ax, ay, az = angles
    rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    rz = np.array([[np.cos(az), -np.sin(az), 0], [np.sin(az), np.cos(az), 0], [0, 0, 1]])
    r = rz @ ry @ rx
    return r @ np.diag(stretch) @ r.T


def show_plan(
    n: int,
    formations: int,
    transition: float,
    hold: float,
    rng,
    stretch: tuple[float, float] = (0.8, 1.3),
) -> FlightPlan:
    """home -> ``formations`` affine formations (transition s, hold s each) -> land.

    The home grid (3 m) is stretched by factors drawn from ``stretch`` along random axes."""
    home = HomeGrid().positions(n)
    side = 3.0 * np.sqrt(n)
    keys = [home]
    times = [0.0]
    labels = ["home"]
    t = 0.0
    for f in range(formations):
        s = spd(tuple(rng.uniform(-0.6, 0.6, 3)), tuple(rng.uniform(*stretch, 3)))
        p = home @ s.T
        p[:, 2] -= p[:, 2].min()
        p[:, 2] += 20.0 + 0.1 * side * rng.uniform()
        t += transition
        keys += [p, p]
        times += [t, t + hold]
        labels += [f"f{f}", f"f{f}"]
        t += hold
    t += transition + 20.0
    keys.append(home)
    times.append(t)
    labels.append("land")
    pos = np.stack(keys)
    return FlightPlan(np.array(times), pos, np.zeros((len(keys), n, 4), np.uint8), tuple(labels))


def transition_time(n: int) -> float:
    # Long enough for the largest grid's displacements within the speed limits.
    return float(max(20.0, 0.25 * 3.0 * np.sqrt(n)))


def lift_plan(n: int) -> FlightPlan:
    """home -> the grid 20 m up at 15 s (held 5 s) -> land at 35 s."""
    home = HomeGrid().positions(n)
    up = home + [0.0, 0.0, 20.0]
    pos = np.stack([home, up, up, home])
    return FlightPlan(
        np.array([0.0, 15.0, 20.0, 35.0]),
        pos,
        np.zeros((4, n, 4), np.uint8),
        ("home", "up", "up", "land"),
    )


def bench_memory(n: int) -> dict:
    simulate(  # warm-up: imports and caches are not the simulator's per-drone memory
        lift_plan(4), limits=Limits(), params=ControllerParams(), timestep=0.05, export_rate=10.0
    )
    plan = lift_plan(n)
    tracemalloc.start()
    f = simulate(plan, limits=Limits(), params=ControllerParams(), timestep=0.05, export_rate=10.0)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    out = f.positions.nbytes
    return {"n": n, "peak": peak, "positions": out, "other": peak - out}


DENSE = Limits(min_separation=1.0)


def bench_steps(n: int, dense: bool = False) -> dict:
    """Sparse: formations >= ~2.8 m apart, min_separation 1.5 m (listed pairs are rare).
    Dense: formations ~2 m apart, min_separation 1 m, so every drone has listed neighbours
    and the pair terms (distances, sub-step screen, avoidance switch) are paid each step."""
    rng = np.random.default_rng(0)
    tr = transition_time(n)
    plan = show_plan(n, 2, tr, 2.0, rng, (0.62, 0.9) if dense else (0.8, 1.3))
    t0 = time.perf_counter()
    f = simulate(
        plan,
        limits=DENSE if dense else Limits(),
        params=ControllerParams(),
        timestep=0.05,
        export_rate=10.0,
    )
    wall = time.perf_counter() - t0
    s = f.stats
    return {
        "n": n,
        "plan": f"dense ({s['spacing']:.1f} m)" if dense else f"sparse ({s['spacing']:.1f} m)",
        "avoid": s["avoidance_active_fraction"],
        "min_distance": s["min_distance"],
        "steps": int(s["steps"]),
        "ms_per_step": 1e3 * s["loop_time"] / s["steps"],
        "cpu_ms_per_step": 1e3 * s["loop_cpu_time"] / s["steps"],
        "rebuild_ms_per_step": 1e3 * s["rebuild_cpu_time"] / s["steps"],
        "setup_s": s["setup_time"],
        "rebuilds": int(s["neighbour_rebuilds"]),
        "substeps": int(s["substeps"]),
        "pairs": s["mean_pairs"],
        "findings": len(f.findings),
        "wall": wall,
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[10, 100, 1000, 10000, 20000])
    ap.add_argument("--show-sizes", type=int, nargs="*", default=[1000, 10000])
    ap.add_argument("--show-minutes", type=float, default=10.0)
    ap.add_argument("--memory-sizes", type=int, nargs="*", default=[1000, 5000, 10000, 20000])
    ap.add_argument("--no-dense", dest="dense", action="store_false", help="skip dense plans")
    a = ap.parse_args()
    print(time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    print("Control step (neighbour list + consensus + pinning + avoidance + integration),")
    print("home -> 2 formations -> land, timestep 0.05 s; wall and CPU time per step")
    print(
        "| N | plan (spacing) | steps | wall ms / step | CPU ms / step | of which list rebuilds | "
        "rebuilds | sub-steps | mean listed pairs | avoidance steps | findings |"
    )
    print("|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for dense in (False, True) if a.dense else (False,):
        for n in a.sizes:
            r = bench_steps(n, dense)
            print(
                f"| {r['n']:,} | {r['plan']} | {r['steps']} | {r['ms_per_step']:.3f} | "
                f"{r['cpu_ms_per_step']:.3f} | {r['rebuild_ms_per_step']:.3f} | {r['rebuilds']} | "
                f"{r['substeps']} | {r['pairs']:.0f} | {100 * r['avoid']:.1f} % | "
                f"{r['findings']} |",
                flush=True,
            )
    print()
    print("Peak traced memory of simulate() (tracemalloc), 35 s lift plan, 351 frames")
    print(
        "| N | peak (MB) | exported positions (MB) | everything else (MB) | else per drone (kB) |"
    )
    print("|---:|---:|---:|---:|---:|")
    for n in a.memory_sizes:
        m = bench_memory(n)
        print(
            f"| {n:,} | {m['peak'] / 1e6:.1f} | {m['positions'] / 1e6:.1f} | "
            f"{m['other'] / 1e6:.1f} | {m['other'] / n / 1e3:.2f} |",
            flush=True,
        )
    print()
    print(f"Whole show: {a.show_minutes:g} minutes, timestep 0.05 s, export 10 Hz")
    print("| N | formations | steps | simulate (s) | CPU ms / step | positions (MB) | findings |")
    print("|---:|---:|---:|---:|---:|---:|---:|")
    for n in a.show_sizes:
        rng = np.random.default_rng(1)
        tr = transition_time(n)
        hold = 15.0
        k = max(1, int((a.show_minutes * 60 - tr - 20.0) // (tr + hold)))
        plan = show_plan(n, k, tr, hold, rng)
        t0 = time.perf_counter()
        f = simulate(
            plan, limits=Limits(), params=ControllerParams(), timestep=0.05, export_rate=10.0
        )
        wall = time.perf_counter() - t0
        mb = f.positions.nbytes / 1e6
        print(
            f"| {n:,} | {k} ({plan.times[-1] / 60:.1f} min) | {int(f.stats['steps'])} | "
            f"{wall:.1f} | {1e3 * f.stats['loop_cpu_time'] / f.stats['steps']:.3f} | {mb:.0f} | "
            f"{len(f.findings)} |",
            flush=True,
        )
        del f


if __name__ == "__main__":
    main()
