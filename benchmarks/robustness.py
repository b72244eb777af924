"""Robustness campaigns at 1,000 drones: the README table and the throughput figures.

    nice -n 10 python benchmarks/robustness.py [--workers 2] [--scale 1.0] [--out DIR]
    nice -n 10 python benchmarks/robustness.py --throughput 12

Flies ``benchmarks/data/hello1000.yaml`` (hello's globe and wall, sized for 1,000 drones at
1.5 m) under each configuration of ``CONFIGS`` (trials scaled by ``--scale``) on one local
Dask cluster, writes one JSON report per configuration to ``--out`` as it finishes (so an
interrupted run keeps what it measured) and prints a Markdown table row per configuration.
``--throughput N`` instead times N trials of the goal configuration on 1 and on 2 workers.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import replace
from pathlib import Path

from showc.fly.disturbances import Disturbances, Faults, Links, Noise, Observer, Wind
from showc.pipeline import compile_show
from showc.robustness.report import CampaignReport
from showc.robustness.runner import _one_thread_env, run_campaign
from showc.robustness.trials import CampaignOptions, FlightSetup

SHOW = Path(__file__).parent / "data" / "hello1000.yaml"
LOSS = Links(loss=0.1)
FULL = Disturbances(observer=Observer(True), links=LOSS)


def cfg(wind: float, noise: float, **kw) -> Disturbances:
    return replace(FULL, wind=Wind(wind), noise=Noise.preset(noise), **kw)


# (name, disturbances, trials): the goal first, then the grid, then the ablations.
CONFIGS: list[tuple[str, Disturbances, int]] = [
    ("full, wind 5, RTK 0.02", cfg(5, 0.02), 50),
    ("no observer, wind 5, RTK", cfg(5, 0.02, observer=Observer(False)), 8),
    ("no avoidance, wind 5, RTK", cfg(5, 0.02, avoidance=False), 8),
    ("full, wind 5, RTK, 5 faults", cfg(5, 0.02, faults=Faults(5)), 8),
    ("no avoidance, wind 5, RTK, 5 faults", cfg(5, 0.02, faults=Faults(5), avoidance=False), 8),
    ("full, wind 0, RTK", cfg(0, 0.02), 6),
    ("full, wind 10, RTK", cfg(10, 0.02), 6),
    ("full, wind 5, noise 0.5", cfg(5, 0.5), 2),
    ("full, wind 5, GNSS 1.5", cfg(5, 1.5), 2),
    ("no observer, wind 10, RTK", cfg(10, 0.02, observer=Observer(False)), 4),
    ("full, wind 0, GNSS 1.5", cfg(0, 1.5), 2),
    ("full, wind 10, GNSS 1.5", cfg(10, 1.5), 2),
]


def row(name: str, rep: CampaignReport) -> str:
    t = rep.timing
    ms, fe = rep.min_separation_pct, rep.formation_error_pct
    return (
        f"| {name} | {len(rep.trials)} | {rep.collision_free.text()} | "
        f"{rep.healthy_collision_free.text()} | {ms['p0']:.2f} / {ms['p5']:.2f} / "
        f"{ms['p50']:.2f} | {fe['p50']:.2f} / {fe['p100']:.2f} | "
        f"{t['cpu_s'] / max(len(rep.trials), 1):.1f} |"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--out", default="robustness-results")
    ap.add_argument("--only", default="", help="comma-separated config indices")
    ap.add_argument("--throughput", type=int, default=0)
    ap.add_argument("--show", default=str(SHOW))
    a = ap.parse_args()
    c = compile_show(a.show)
    s = c.show
    setup = FlightSetup(c.plan, s.limits, s.controller, s.timestep, s.export_rate)
    if a.throughput:
        for w in (1, 2):
            cpu0 = time.process_time()
            trials, t = run_campaign(
                setup, CONFIGS[0][1], CampaignOptions(a.throughput, 7), workers=w
            )
            print(
                f"{w} worker(s): {len(trials)} trials in {t['wall_s']:.1f} s wall = "
                f"{60 * len(trials) / t['wall_s']:.2f} trials/min; trial CPU {t['cpu_s']:.1f} s "
                f"(client CPU {time.process_time() - cpu0:.1f} s)",
                flush=True,
            )
        return
    from distributed import Client, LocalCluster

    os.environ.update(_one_thread_env())
    out = Path(a.out)
    out.mkdir(exist_ok=True)
    only = {int(i) for i in a.only.split(",") if i}
    with LocalCluster(
        n_workers=a.workers, threads_per_worker=1, dashboard_address=None, silence_logs=40,
        env=_one_thread_env(),
    ) as cluster, Client(cluster) as client:  # fmt: skip
        print("| configuration | trials | collision-free (all) | collision-free (healthy) | "
              "min sep p0 / p5 / p50 m | formation error p50 / max m | CPU s/trial |")  # fmt: skip
        print("|---|---|---|---|---|---|---|", flush=True)
        for k, (name, dist, n) in enumerate(CONFIGS):
            if only and k not in only:
                continue
            n = max(1, round(n * a.scale))
            opts = CampaignOptions(trials=n, seed=k)
            trials, timing = run_campaign(setup, dist, opts, client=client)
            rep = CampaignReport.from_trials(
                trials, show=s.name, drones=s.drones, min_separation=s.limits.min_separation,
                tolerance=opts.tolerance, settings={"name": name, "config": repr(dist)},
                timing=timing,
            )  # fmt: skip
            (out / f"{k:02d}.json").write_text(json.dumps(rep.to_dict(), indent=1) + "\n")
            print(row(name, rep) + f" <!-- wall {timing['wall_s']:.0f} s, worst seed "
                  f"{rep.worst_seed} -->", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
