"""Time ``showc.verify.verify`` on a synthetic 10-minute show at 10 Hz.

    python benchmarks/verify.py [N ...]          (default: 1000 10000 20000)

The show (float32 positions, generated segment by segment): take off from the home grid
(3 m), shrink to a 2 m layer at 40 m, morph into a wave, hold, twist (up to 15 degrees at
the rim), hold, morph into a dome, hold, untwist, come back to the lifted grid and land.
Moves are synchronised min-jerk moves, so the show passes every check (min separation
1.76 m > 1.5 m). Prints one row per fleet size: frames, wall and CPU time of the whole
``verify`` call, wall time of the separation pass, candidate-list builds (tree builds),
pair-intervals evaluated exactly (millions), the show's minimum separation and the verdict.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from showc.show import FlightPlan, HomeGrid, Limits
from showc.verify import verify

RATE = 10.0


def min_jerk(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def rot_z(p: np.ndarray, deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    out = p.copy()
    out[:, 0], out[:, 1] = c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]
    return out


def keyframes(n: int) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    home = HomeGrid().positions(n)
    lift = home + [0, 0, 10]
    layer = home * (2.0 / 3.0) + [0, 0, 40]
    wave = layer.copy()
    wave[:, 2] += 8 * np.sin(2 * np.pi * layer[:, 0] / 60.0)
    # a twist: the layer turns by up to 15 degrees, more at the rim (not a rigid motion)
    rad = np.hypot(layer[:, 0], layer[:, 1])
    turned = layer.copy()
    th = np.radians(15.0) * rad / rad.max()
    turned[:, 0] = np.cos(th) * layer[:, 0] - np.sin(th) * layer[:, 1]
    turned[:, 1] = np.sin(th) * layer[:, 0] + np.cos(th) * layer[:, 1]
    r2 = (turned[:, :2] ** 2).sum(axis=1)
    dome = turned.copy()
    dome[:, 2] += 30 * (1 - r2 / r2.max())
    seq = [
        (0, home, "home"),
        (20, lift, "lift"),
        (80, layer, "layer"),
        (110, layer, "layer"),
        (170, wave, "wave"),
        (200, wave, "wave"),
        (260, layer, "flat"),
        (320, turned, "turned"),
        (350, turned, "turned"),
        (410, dome, "dome"),
        (440, dome, "dome"),
        (500, turned, "flat2"),
        (560, layer, "unturned"),
        (590, lift, "lift2"),
        (600, home, "land"),
    ]
    kt = np.array([t for t, _, _ in seq], dtype=np.float64)
    kp = np.stack([p for _, p, _ in seq])
    return kt, kp, tuple(label for _, _, label in seq)


def trajectory(kt: np.ndarray, kp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Frames (T,) and float32 positions (T, N, 3) of min-jerk moves between keyframes."""
    times = np.arange(int(round(kt[-1] * RATE)) + 1) / RATE
    pos = np.empty((len(times), kp.shape[1], 3), dtype=np.float32)
    for k in range(len(kt) - 1):
        idx = np.flatnonzero((times >= kt[k]) & (times <= kt[k + 1]))
        a, d = kp[k].astype(np.float32), (kp[k + 1] - kp[k]).astype(np.float32)
        for b0 in range(0, len(idx), 64):
            sl = idx[b0 : b0 + 64]
            s = min_jerk((times[sl] - kt[k]) / (kt[k + 1] - kt[k])).astype(np.float32)
            pos[sl] = a[None] + s[:, None, None] * d[None]
    return times, pos


def main(sizes: list[int]) -> None:
    limits = Limits()
    print(
        f"{'drones':>7} {'frames':>7} {'verify s':>9} {'cpu s':>7} {'sep s':>7} {'builds':>7} "
        f"{'pair-int M':>10} {'min sep m':>9} {'ok':>3}"
    )
    for n in sizes:
        kt, kp, labels = keyframes(n)
        times, pos = trajectory(kt, kp)
        plan = FlightPlan(kt, kp, np.zeros((len(kt), n, 4), np.uint8), labels)
        t0, c0 = time.perf_counter(), time.process_time()
        rep = verify(times, pos, limits=limits, plan=plan)
        total, cpu = time.perf_counter() - t0, time.process_time() - c0
        st = rep.extra["separation_stats"]
        print(
            f"{n:>7} {len(times):>7} {total:>9.1f} {cpu:>7.1f} {st['seconds']:>7.1f} "
            f"{int(st['tree_builds']):>7} {st['pair_intervals'] / 1e6:>10.1f} "
            f"{rep.check('min_separation').value:>9.3f} {'yes' if rep.ok else 'NO':>3}",
            flush=True,
        )
        if not rep.ok:
            print(rep.summary())
        del pos, rep


if __name__ == "__main__":
    args = sys.argv[1:]
    if any(a in ("-h", "--help") for a in args):
        print(__doc__)
        sys.exit(0)
    if not all(a.isdigit() and int(a) > 0 for a in args):
        print("usage: python benchmarks/verify.py [N ...]  (N: fleet sizes > 0)", file=sys.stderr)
        sys.exit(2)
    main([int(a) for a in args] or [1000, 10000, 20000])
