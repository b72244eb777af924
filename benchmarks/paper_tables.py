"""Reproduce Table 1 and Table 2 of the design paper (switched formation control).

Table 1: three drones forming a triangle (side 4 m) over the directed ring 1 -> 2 -> 3 -> 1,
k1 = 0.85, k2 = 2.56, b = 10, rho_min = 1 m, d = 3 m, delta = 1; drones 2 and 3 start on
each other's side so that their paths cross. Consensus only vs the switched controller.

Table 2: 3, 5 and 10 drones, random trials: starts uniform in a 20 m x 20 m square (at least
1.5 m apart), targets a randomly rotated regular polygon with 4 m sides in a random drone
order. Average formation error over the last 5 s, computation time per control step
(neighbour search + consensus + avoidance + integration) and the share of trials whose
minimum distance stayed above rho_min.

    /work/venv/bin/python benchmarks/paper_tables.py [--trials 100]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from showc.fly.gains import Gains, directed_ring
from showc.fly.paper import simulate_consensus

PAPER = dict(k1=0.85, k2=2.56, b=10.0, rho_min=1.0, d=3.0, delta=1.0)
TRIANGLE = np.array([[0.0, 2.309, 0.0], [-2.0, -1.155, 0.0], [2.0, -1.155, 0.0]])
CROSSING_START = np.array([[0.0, 3.0, 0.0], [2.5, -0.705, 0.0], [-2.5, -1.605, 0.0]])


def avg_error(run, last: float = 5.0) -> float:
    return float(run.formation_error[run.times >= run.times[-1] - last].mean())


def table1(duration: float = 20.0, dt: float = 0.01) -> None:
    print("Table 1: three drones, triangle, drones 2 and 3 crossing")
    print(
        "| Controller | Average formation error (m) | Minimum inter-drone distance (m) | Collision incidents | paper |"
    )
    print("|---|---:|---:|---|---|")
    paper = {False: "0.05 / 0.8 / yes at 1.5 s", True: "0.08 / 1.2 / no"}
    for avoid in (False, True):
        run = simulate_consensus(
            CROSSING_START,
            TRIANGLE,
            directed_ring(3),
            Gains(**PAPER, avoidance=avoid),
            duration=duration,
            timestep=dt,
        )
        below = np.flatnonzero(run.min_distance < PAPER["rho_min"])
        inc = f"yes (at {run.times[below[0]]:.2f} s)" if below.size else "no"
        name = "Consensus with avoidance" if avoid else "Consensus only"
        print(
            f"| {name} | {avg_error(run):.3f} | {run.min_distance.min():.2f} | {inc} | {paper[avoid]} |"
        )


def random_trial(n: int, rng: np.random.Generator, duration: float, dt: float):
    while True:
        q0 = np.zeros((n, 3))
        q0[:, :2] = rng.uniform(-10.0, 10.0, (n, 2))
        dd = np.linalg.norm(q0[:, None] - q0[None], axis=2) + np.eye(n) * 99
        if dd.min() > 1.5:
            break
    radius = 4.0 / (2.0 * np.sin(np.pi / n))
    a = rng.uniform(0, 2 * np.pi) + 2 * np.pi * rng.permutation(n) / n
    h = np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros(n)], axis=1)
    return simulate_consensus(
        q0, h, directed_ring(n), Gains(**PAPER), duration=duration, timestep=dt
    )


def table2(trials: int, duration: float = 30.0, dt: float = 0.01) -> None:
    print(f"Table 2: random trials ({trials} per size, {duration:g} s at dt = {dt:g} s)")
    print(
        "| Number of drones | Average formation error (m) | Computation time per step (ms) | Collision-free rate (%) | paper |"
    )
    print("|---:|---:|---:|---:|---|")
    paper = {3: "0.08 / 5.2 / 100", 5: "0.12 / 8.7 / 100", 10: "0.18 / 15.3 / 98.5"}
    for n in (3, 5, 10):
        rng = np.random.default_rng(n)
        errs, ms, free = [], [], 0
        for _ in range(trials):
            run = random_trial(n, rng, duration, dt)
            errs.append(avg_error(run))
            ms.append(1e3 * run.stats["seconds_per_step"])
            free += run.min_distance.min() > PAPER["rho_min"]
        print(
            f"| {n} | {np.mean(errs):.3f} | {np.mean(ms):.3f} | {100.0 * free / trials:.1f} | {paper[n]} |",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=100)
    a = ap.parse_args()
    print(time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    table1()
    print()
    table2(a.trials)


if __name__ == "__main__":
    main()
