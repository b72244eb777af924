"""Robustness campaigns at 1,000 drones: the README table and the throughput figures.

    nice -n 10 python benchmarks/robustness.py [--workers 2] [--trials 200] [--out DIR]
    nice -n 10 python benchmarks/robustness.py --throughput 40

Flies ``benchmarks/data/short1000.yaml`` (1,000 drones: take-off, a sphere, a horizontal
grid, landing; 60 s; ``min_separation`` 1.5 m) under each configuration of ``CONFIGS`` (the
most important first) on one local Dask cluster, ``--trials`` trials each, writes one JSON
report per configuration to ``--out`` as it finishes (so an interrupted run keeps what it
measured) and prints a Markdown table row per configuration. ``--only`` picks
configurations by index. ``--round R`` runs the campaign in rounds of R trials per
configuration (every configuration gets its first R trials before any gets more), adding
to the reports already in ``--out``: trial i of configuration k always has seed
``trial_seeds(k, trials)[i]``, so rounds give the same trials as one run, and an
interrupted campaign resumes where it stopped.
``--table`` prints the table of the reports in ``--out``. ``--throughput N`` instead flies the same N trials of the base configuration on 1 and on 2
local workers and prints trials per minute (wall, cluster start included) and CPU s per
trial for each.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import time
import warnings
from dataclasses import replace
from pathlib import Path

from showc.fly.disturbances import Disturbances, Faults, Links, Noise, Observer, Wind
from showc.pipeline import compile_show
from showc.robustness.report import CampaignReport
from showc.robustness.runner import _one_thread_env, run_campaign
from showc.robustness.trials import CampaignOptions, FlightSetup, trial_seeds

SHOW = Path(__file__).parent / "data" / "short1000.yaml"
LOSS = Links(loss=0.1)  # switching circulant graph (offsets 1..5), dwell 0.5 s
BASE = Disturbances(
    wind=Wind(5.0), noise=Noise.preset(0.02), links=LOSS, observer=Observer(True)
)  # full controller: observer + avoidance; wind 5 m/s with gusts, RTK, 10 % link loss


def cfg(**kw) -> Disturbances:
    return replace(BASE, **kw)


# (name, disturbances): the goal first, then the ablations and the grid.
CONFIGS: list[tuple[str, Disturbances]] = [
    ("base: full, wind 5, RTK 0.02, loss 0.1", BASE),
    ("no avoidance", cfg(avoidance=False)),
    ("no observer", cfg(observer=Observer(False))),
    ("5 faults", cfg(faults=Faults(5))),
    ("5 faults, no avoidance", cfg(faults=Faults(5), avoidance=False)),
    ("wind 0", cfg(wind=Wind(0.0))),
    ("wind 10", cfg(wind=Wind(10.0))),
    ("noise 0.5", cfg(noise=Noise.preset(0.5))),
    ("noise 1.5 (GNSS)", cfg(noise=Noise.preset(1.5))),
    ("fixed graph (no switching)", cfg(links=replace(LOSS, switching=False))),
    ("directed ring, switching", cfg(links=replace(LOSS, offsets=(1,)))),
    ("switching every step (no dwell)", cfg(links=replace(LOSS, dwell=0.05))),
]


def row(name: str, rep: CampaignReport) -> str:
    t = rep.timing
    ms, fe = rep.min_separation_pct, rep.formation_error_pct
    links = [tr["links"] for tr in rep.trials]
    sc = sum(x["strongly_connected_share"] for x in links) / max(len(links), 1)
    return (
        f"| {name} | {len(rep.trials)} | {rep.collision_free.text()} | "
        f"{rep.healthy_collision_free.text()} | {rep.passed.text()} | {ms['p0']:.2f} / "
        f"{ms['p5']:.2f} / {ms['p50']:.2f} | {fe['p50']:.2f} / {fe['p100']:.2f} | "
        f"{100 * sc:.1f} % | {t['cpu_s'] / max(len(rep.trials), 1):.2f} |"
    )


HEADER = (
    "| configuration | trials | collision-free, all drones | healthy drones | passed | "
    "min separation p0 / p5 / p50 m | formation error p50 / max m | strongly connected | "
    "CPU s / trial |\n|---|---|---|---|---|---|---|---|---|"
)


def print_table(out: Path) -> None:
    """The Markdown table of the configuration reports written to ``out``."""
    print(HEADER)
    for k, (name, _) in enumerate(CONFIGS):
        path = out / f"{k:02d}.json"
        if path.exists():
            d = json.loads(path.read_text())
            rep = CampaignReport.from_trials(
                d["trials"], show=d["show"], drones=d["drones"],
                min_separation=d["min_separation"], tolerance=d["tolerance"],
                settings=d["settings"], timing=d["timing"],
            )  # fmt: skip
            print(row(name, rep))


def setup_of(show: str) -> tuple[FlightSetup, object]:
    c = compile_show(show)
    s = c.show
    return FlightSetup(c.plan, s.limits, s.controller, s.timestep, s.export_rate).prepared(), s


def throughput(setup: FlightSetup, n: int) -> None:
    print("| local workers | trials | wall s | trials / min | CPU s / trial |")
    print("|---|---|---|---|---|", flush=True)
    for w in (1, 2):
        t0 = time.perf_counter()
        trials, t = run_campaign(setup, BASE, CampaignOptions(n, 7), workers=w)
        wall = time.perf_counter() - t0
        print(
            f"| {w} | {len(trials)} | {wall:.1f} | {60 * len(trials) / wall:.1f} | "
            f"{t['cpu_s'] / len(trials):.2f} |",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--out", default="robustness-results")
    ap.add_argument("--only", default="", help="comma-separated config indices")
    ap.add_argument("--round", type=int, default=0, metavar="R", help="trials per round")
    ap.add_argument("--throughput", type=int, default=0, metavar="N")
    ap.add_argument("--show", default=str(SHOW))
    ap.add_argument("--table", action="store_true", help="print the table of the reports in --out")
    a = ap.parse_args()
    if a.table:
        print_table(Path(a.out))
        return
    warnings.filterwarnings("ignore", message="Port .* is already in use")
    setup, s = setup_of(a.show)
    if a.throughput:
        throughput(setup, a.throughput)
        return
    from distributed import Client, LocalCluster

    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=False
    ).stdout.strip()
    os.environ.update(_one_thread_env())
    out = Path(a.out)
    out.mkdir(exist_ok=True)
    only = {int(i) for i in a.only.split(",") if i}
    chunk = a.round or a.trials
    with LocalCluster(
        n_workers=a.workers, threads_per_worker=1, dashboard_address=None, silence_logs=40,
        env=_one_thread_env(),
    ) as cluster, Client(cluster) as client:  # fmt: skip
        print(HEADER, flush=True)
        for start in range(0, a.trials, chunk):
            for k, (name, dist) in enumerate(CONFIGS):
                if only and k not in only:
                    continue
                path = out / f"{k:02d}.json"
                old = json.loads(path.read_text()) if path.exists() else None
                have = old["trials"] if old else []
                seeds = trial_seeds(k, a.trials)[len(have) : start + chunk]
                if not seeds:
                    continue
                trials, timing = run_campaign(
                    setup, dist, CampaignOptions(a.trials, k), client=client, seeds=seeds
                )
                if old:
                    trials = have + trials
                    timing["wall_s"] += old["timing"]["wall_s"]
                    timing["cpu_s"] = float(sum(t["cpu_s"] for t in trials))
                rep = CampaignReport.from_trials(
                    trials, show=s.name, drones=s.drones,
                    min_separation=s.limits.min_separation, tolerance=0.5,
                    settings={"name": name, "config": repr(dist), "commit": commit,
                              "load": os.getloadavg()[0]},
                    timing=timing,
                )  # fmt: skip
                path.write_text(json.dumps(rep.to_dict(), indent=1) + "\n")
                print(row(name, rep) + f" <!-- wall {timing['wall_s']:.0f} s, worst seed "
                      f"{rep.worst_seed} -->", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
