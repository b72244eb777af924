"""MCAP export size and speed: MB per 1,000 drone-minutes at 10 Hz, write and read time.

Usage: python benchmarks/export.py [--drones 1000 10000] [--seconds 60] [--rate 10]
                                   [--show shows/hello.yaml ...]

A synthetic one-minute show per fleet size (no simulation needed): drones fly smooth
minimum-jerk transitions between random formations and hold them, with lights that change
per formation (a keyframe every 10 s, so the flight-plan attachment is larger than in a
typical show; its size is listed apart from the frames). Three motion mixes: always moving, a typical show (half the time holding),
and holding still. The goal is no more than the raw float32 xyz + RGBA payload,
16 bytes x 10 Hz x 60 s x 1,000 = 9.6 MB per 1,000 drone-minutes, and less when drones
hold still. ``--show`` adds rows for real compiled shows (their simulated holds jitter
below a millimetre, so they compress like moving drones). Prints a markdown table.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from mcap.reader import make_reader

from showc.export import read_mcap, write_mcap
from showc.show import FlightPlan, Formation, Limits, ShapeSpec, Show

RAW_MB_PER_1000_DRONE_MIN = 16 * 10 * 60 * 1000 / 1e6  # 9.6 MB at 10 Hz


def synthetic_show(n: int, seconds: float, rate: float, hold: float, seed: int = 0):
    """A CompiledShow stand-in: (T, N, 3) float32 positions, (T, N, 4) uint8 colours.

    ``hold`` is the fraction of each 10 s segment spent holding (1.0: never moving).
    """
    rng = np.random.default_rng(seed)
    times = np.arange(int(round(seconds * rate)) + 1) / rate
    seg = 10.0
    k = int(np.ceil(seconds / seg)) + 1
    shapes = rng.uniform([-60, -60, 10], [60, 60, 90], (k, n, 3))  # keyframe formations
    lights = rng.integers(0, 256, (k, n, 4), dtype=np.uint8)
    lights[..., 3] = 255
    idx = np.minimum((times // seg).astype(int), k - 2)
    move = max(seg * (1.0 - hold), 1e-9)
    u = np.clip((times - idx * seg) / move, 0.0, 1.0)
    s = (10 * u**3 - 15 * u**4 + 6 * u**5)[:, None, None]  # minimum-jerk profile
    if hold >= 1.0:
        s = np.zeros_like(s)
    positions = ((1 - s) * shapes[idx] + s * shapes[idx + 1]).astype(np.float32)
    colors = lights[idx + (s[:, 0, 0] > 0.5)]
    plan = FlightPlan(
        times=np.arange(k) * seg,
        positions=shapes,
        colors=lights,
        labels=tuple(f"f{i}" for i in range(k)),
    )
    form = Formation(
        name="f1", at=seg, hold=0.0, shape=ShapeSpec(kind="sphere"), center=(0.0, 0.0, 50.0)
    )
    show = Show(name="bench", drones=n, formations=(form,), land=float(times[-1]), export_rate=rate)
    return SimpleNamespace(
        name="bench",
        show=show,
        limits=Limits(),
        plan=plan,
        times=times,
        positions=positions,
        colors=colors,
        report=None,
    )


def attachment_mb(path: Path) -> float:
    """Total size of the file's attachments (here: the flight-plan NPZ), MB."""
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return sum(a.data_size for a in summary.attachment_indexes) / 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drones", type=int, nargs="+", default=[1000, 10000])
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--rate", type=float, default=10.0)
    ap.add_argument("--show", nargs="*", default=[], help="also compile and export these shows")
    args = ap.parse_args()
    mixes = [("always moving", 0.0), ("typical (50% hold)", 0.5), ("holding still", 1.0)]
    print(
        f"MCAP export, {args.seconds:g} s at {args.rate:g} Hz (raw payload 9.6 MB/1000 drone-min)"
    )
    print()
    print(
        "| drones | motion | file MB | of which plan MB | frames MB / 1000 drone-min "
        "| vs raw | write s | read s |"
    )
    print("|---:|---|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.mcap"
        for n in args.drones:
            for label, hold in mixes:
                show = synthetic_show(n, args.seconds, args.rate, hold)
                t0 = time.perf_counter()
                write_mcap(out, show)
                t_write = time.perf_counter() - t0
                size = os.path.getsize(out) / 1e6
                t0 = time.perf_counter()
                rec = read_mcap(out)
                t_read = time.perf_counter() - t0
                assert np.array_equal(rec.positions, show.positions)
                plan_mb = attachment_mb(out)
                drone_min = n * args.seconds / 60.0 / 1000.0
                per = (size - plan_mb) / drone_min * (10.0 / args.rate)
                print(
                    f"| {n} | {label} | {size:.2f} | {plan_mb:.2f} | {per:.2f} | "
                    f"{per / RAW_MB_PER_1000_DRONE_MIN:.0%} | {t_write:.2f} | {t_read:.2f} |"
                )
                del show, rec
        for path in args.show:  # real simulated shows: holds are not bit-identical frames
            from showc.pipeline import compile_show

            compiled = compile_show(path)
            t0 = time.perf_counter()
            write_mcap(out, compiled)
            t_write = time.perf_counter() - t0
            t0 = time.perf_counter()
            read_mcap(out)
            t_read = time.perf_counter() - t0
            size = os.path.getsize(out) / 1e6
            n = compiled.positions.shape[1]
            seconds = float(compiled.times[-1])
            rate = compiled.show.export_rate
            plan_mb = attachment_mb(out)
            drone_min = n * seconds / 60.0 / 1000.0
            per = (size - plan_mb) / drone_min * (10.0 / rate)
            print(
                f"| {n} | {Path(path).name} ({seconds:g} s, compiled) | {size:.2f} | "
                f"{plan_mb:.2f} | {per:.2f} | {per / RAW_MB_PER_1000_DRONE_MIN:.0%} | "
                f"{t_write:.2f} | {t_read:.2f} |"
            )
        # The /showc/scene topic is one message at t = 0: its cost is the size difference.
        show = synthetic_show(args.drones[0], args.seconds, args.rate, 0.5)
        write_mcap(out, show, scene=False)
        without = os.path.getsize(out)
        write_mcap(out, show)
        print()
        print(f"/showc/scene topic: {os.path.getsize(out) - without} bytes per file")


if __name__ == "__main__":
    main()
