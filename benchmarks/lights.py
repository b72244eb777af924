"""Cost of the lights: 20,000 drones x 10 minutes at 10 Hz (6,001 frames), with and without
effects.

    python benchmarks/lights.py [--drones 20000] [--minutes 10] [--rate 10]

Each case runs in its own process (so its peak memory is its own): ``none`` (the keyframe
colours only: today's path), ``steady`` (solid, radial gradient, image, fade) and ``all``
(every effect layered: the steady ones plus sparkle, twinkle, pulse on the beat, strobe).
The plan is built directly (home -> one formation held 9 minutes -> land), so only
``colors_at`` is timed. Prints CPU seconds (time.process_time), wall seconds, the output's
size and the process's peak resident memory.
"""

from __future__ import annotations

import argparse
import platform
import resource
import subprocess
import sys
import time

import numpy as np


def plan_and_show(n: int, minutes: float, effects: str):
    from showc.model import FlightPlan, Formation, ShapeSpec, Show
    from showc.model.show import LightEffect, Music

    land = minutes * 60.0
    at, end = 30.0, land - 30.0
    rng = np.random.default_rng(0)
    home = np.zeros((n, 3))
    home[:, :2] = rng.uniform(-150, 150, (n, 2))
    shape = home + [0.0, 0.0, 60.0]
    shape[:, 1] = 0.0
    shape[:, 2] = rng.uniform(20, 120, n)
    cols = np.full((4, n, 4), 255, dtype=np.uint8)
    cols[[0, 3], :, :3] = 48
    plan = FlightPlan(
        np.array([0.0, at, end, land]),
        np.stack([home, shape, shape, home]),
        cols,
        ("home", "a", "a", "land"),
    )
    px = rng.integers(0, 255, (256, 256, 3), dtype=np.uint8)
    steady = [
        LightEffect("solid", at, end, {"color": (20, 40, 200)}),
        LightEffect(
            "gradient",
            at,
            end,
            {
                "stops": ((0.0, (255, 0, 0)), (1.0, (0, 0, 255))),
                "radial": True,
                "center": None,
                "radius": None,
                "speed": 0.2,
            },
        ),
        LightEffect("image", at + 100, end, {"pixels": px}),
        LightEffect("fade", end - 20, end, {"to": (0, 0, 0), "from": None, "duration": 10.0}),
    ]
    flicker = [
        LightEffect(
            "sparkle", at, end, {"color": (255, 255, 255), "density": 0.05, "rate": 8.0, "seed": 1}
        ),
        LightEffect(
            "twinkle", at, end, {"color": (255, 255, 255), "density": 0.1, "rate": 2.0, "seed": 2}
        ),
        LightEffect(
            "pulse", at, end, {"beats": 1, "duty": 0.5, "low": 0.3, "color": None, "hz": None}
        ),
        LightEffect("strobe", end - 60, end - 30, {"hz": 5.0, "duty": 0.25, "color": None}),
    ]
    chosen = {"none": [], "steady": steady, "all": steady + flicker}[effects]
    f = Formation(
        "a", at, end - at, ShapeSpec("grid", plane="xz"), (0.0, 0.0, 70.0), lights=tuple(chosen)
    )
    music = Music(file=None, bpm=120.0, beats=np.arange(0.5, land, 0.5))
    return plan, Show("bench", n, (f,), land, music=music)


def one(args) -> None:
    from showc.lights import colors_at

    plan, show = plan_and_show(args.drones, args.minutes, args.case)
    times = np.arange(int(args.minutes * 60 * args.rate) + 1) / args.rate
    c0, w0 = time.process_time(), time.perf_counter()
    out = colors_at(plan, times, show=show)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"{args.case:<8} {args.drones:>7,} {len(times):>7,} {cpu:8.2f} {wall:8.2f} "
        f"{out.nbytes / 2**20:9.0f} {peak:8.0f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drones", type=int, default=20_000)
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--rate", type=float, default=10.0)
    ap.add_argument("--case", choices=("none", "steady", "all"))
    args = ap.parse_args()
    if args.case:
        one(args)
        return
    print(f"# {platform.machine()}, python {platform.python_version()}")
    print(
        f"{'effects':<8} {'drones':>7} {'frames':>7} {'cpu s':>8} {'wall s':>8} "
        f"{'output MB':>9} {'peak MB':>8}"
    )
    for case in ("none", "steady", "all"):
        cmd = [
            sys.executable,
            __file__,
            "--case",
            case,
            "--drones",
            str(args.drones),
            "--minutes",
            str(args.minutes),
            "--rate",
            str(args.rate),
        ]
        subprocess.run(cmd, check=True)


if __name__ == "__main__":
    main()
