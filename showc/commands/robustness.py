"""``showc robustness SHOW.yaml --trials N ...``: a Monte Carlo campaign on Dask.

The show is compiled once; each trial flies its plan again in wind, with sensor errors,
lossy links and failed drones (``showc.fly.disturbances``), from its own printed seed;
``showc preview SHOW.yaml --trial SEED`` with the same disturbance options replays one.
Exit 0 when every trial passed, 1 when one did not, 2 for invalid input.
"""

from __future__ import annotations

import argparse
import math
import sys


def add_disturbance_args(p: argparse.ArgumentParser) -> None:
    """The disturbance options (shared by ``robustness`` and ``preview --trial``)."""
    g = p.add_argument_group("disturbances (default: none)")
    g.add_argument("--wind", type=float, default=0.0, metavar="M/S", help="mean wind at 10 m")
    g.add_argument(
        "--wind-direction",
        type=float,
        default=0.0,
        metavar="DEG",
        help="towards, degrees from east (+x) to north (+y); default 0",
    )
    g.add_argument(
        "--gusts",
        type=float,
        default=None,
        metavar="M/S",
        help="Dryden gust std; default 0.17 x --wind",
    )
    g.add_argument(
        "--shear",
        type=float,
        default=1 / 7,
        metavar="EXP",
        help="wind grows with height as (z / 10 m)^EXP; default 1/7, 0 uniform",
    )
    g.add_argument(
        "--noise",
        type=float,
        default=0.0,
        metavar="M",
        help="position error scale: 0.02 RTK, 1.5 plain GNSS (bias + wander + white)",
    )
    g.add_argument(
        "--link-loss",
        type=float,
        default=0.0,
        metavar="P",
        help="probability a link or broadcast is lost (0..1)",
    )
    g.add_argument(
        "--link-range",
        type=float,
        default=math.inf,
        metavar="M",
        help="links longer than this are down",
    )
    g.add_argument(
        "--dwell",
        type=float,
        default=0.5,
        metavar="S",
        help="the graph switches at most every S seconds; default 0.5",
    )
    g.add_argument("--faults", type=int, default=0, metavar="K", help="failed drones per trial")
    g.add_argument(
        "--fault-modes",
        default="drop,freeze,drift,land,home",
        metavar="LIST",
        help="comma-separated modes to draw from",
    )
    g.add_argument(
        "--thrust",
        type=float,
        default=None,
        metavar="M/S2",
        help="actuator acceleration limit; default the show's max_acceleration",
    )
    g.add_argument("--no-observer", action="store_true", help="switch the disturbance observer off")
    g.add_argument("--no-avoidance", action="store_true", help="switch collision avoidance off")


def disturbances_from_args(args: argparse.Namespace, seed: int = 0):
    """The ``Disturbances`` the options ask for, validated (``ShowcError`` when not)."""
    from showc.fly.disturbances import (
        FAULT_MODES,
        Actuators,
        Disturbances,
        Faults,
        Links,
        Noise,
        Observer,
        Wind,
    )
    from showc.model import ShowcError

    def need(ok: bool, what: str) -> None:
        if not ok:
            raise ShowcError(what)

    fin = math.isfinite
    need(fin(args.wind) and 0 <= args.wind <= 60, "--wind must be 0..60 m/s")
    need(fin(args.wind_direction), "--wind-direction must be a number of degrees")
    need(
        args.gusts is None or (fin(args.gusts) and 0 <= args.gusts <= 30),
        "--gusts must be 0..30 m/s",
    )
    need(fin(args.shear) and 0 <= args.shear <= 1, "--shear must be 0..1")
    need(fin(args.noise) and 0 <= args.noise <= 50, "--noise must be 0..50 m")
    need(0 <= args.link_loss < 1, "--link-loss must be in [0, 1)")
    need(args.link_range > 0, "--link-range must be positive")
    need(fin(args.dwell) and 0.01 <= args.dwell <= 1e4, "--dwell must be 0.01..10000 s")
    need(0 <= args.faults <= 100_000, "--faults must be 0..100000")
    modes = tuple(m.strip() for m in args.fault_modes.split(",") if m.strip())
    bad = [m for m in modes if m not in FAULT_MODES]
    need(
        bool(modes) and not bad,
        f"--fault-modes: unknown {bad}, choose from {','.join(FAULT_MODES)}",
    )
    need(args.thrust is None or (fin(args.thrust) and args.thrust > 0), "--thrust must be positive")
    return Disturbances(
        seed=int(seed),
        wind=Wind(args.wind, args.wind_direction, args.shear, args.gusts),
        noise=Noise.preset(args.noise) if args.noise > 0 else Noise(),
        links=Links(args.link_loss, args.link_range, args.dwell),
        observer=Observer(enabled=not args.no_observer),
        actuators=Actuators(args.thrust),
        faults=Faults(args.faults, modes),
        avoidance=not args.no_avoidance,
    )


def settings_of(args: argparse.Namespace) -> dict:
    keys = (
        "wind",
        "wind_direction",
        "gusts",
        "shear",
        "noise",
        "link_loss",
        "link_range",
        "dwell",
        "faults",
        "fault_modes",
        "thrust",
    )
    out = {k: getattr(args, k) for k in keys}
    out["link_range"] = None if not math.isfinite(args.link_range) else args.link_range
    out["observer"] = not args.no_observer
    out["avoidance"] = not args.no_avoidance
    return out


def replay_flags(args: argparse.Namespace) -> str:
    """The disturbance options as command-line flags (for the replay hint)."""
    d = argparse.Namespace(**vars(args))
    ref = argparse.ArgumentParser()
    add_disturbance_args(ref)
    default = vars(ref.parse_args([]))
    out = []
    for k, v in default.items():
        cur = getattr(d, k)
        if cur != v:
            flag = "--" + k.replace("_", "-")
            out.append(
                flag
                if isinstance(cur, bool)
                else f"{flag} {cur:g}"
                if isinstance(cur, float)
                else f"{flag} {cur}"
            )
    return " ".join(out)


def cmd_robustness(args: argparse.Namespace) -> int:
    from pathlib import Path

    from showc.checking import compile_file
    from showc.io.atomic import write_text
    from showc.io.outputs import Output, refuse_overwriting_inputs
    from showc.model import ShowcError
    from showc.robustness.report import CampaignReport
    from showc.robustness.runner import run_campaign
    from showc.robustness.trials import CampaignOptions, FlightSetup, trial_seeds

    if not 1 <= args.trials <= 1_000_000:
        raise ShowcError("--trials must be 1..1000000")
    if not (math.isfinite(args.tolerance) and args.tolerance > 0):
        raise ShowcError("--tolerance must be a positive number of metres")
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise ShowcError("--workers must be 1..1024")
    base = disturbances_from_args(args)
    outputs = [Output(f) for f in (args.json, args.plot) if f]
    compiled = compile_file(
        args.show, on_inputs=lambda inputs: refuse_overwriting_inputs(outputs, inputs)
    )
    show = compiled.show
    if base.faults.count > show.drones:
        raise ShowcError(
            f"--faults {base.faults.count} is more than the show's {show.drones} drones"
        )
    setup = FlightSetup(
        compiled.plan, show.limits, show.controller, show.timestep, show.export_rate
    )
    opts = CampaignOptions(args.trials, args.seed, args.tolerance)
    err = sys.stderr
    seeds = trial_seeds(opts.seed, opts.trials)
    print(
        f"{show.name}: {opts.trials} trials, seeds {seeds[0]}..{seeds[-1]} (campaign seed "
        f"{opts.seed})",
        file=err,
    )

    def progress(done: int, total: int) -> None:
        if args.quiet:
            return
        bar = "#" * (30 * done // total)
        end = "\n" if done == total else ""
        print(f"\r  trials [{bar:<30}] {done}/{total}", end=end, file=err, flush=True)

    trials, timing = run_campaign(
        setup, base, opts, scheduler=args.scheduler, workers=args.workers, progress=progress
    )
    report = CampaignReport.from_trials(
        trials,
        show=show.name,
        drones=show.drones,
        min_separation=show.limits.min_separation,
        tolerance=opts.tolerance,
        settings={**settings_of(args), "trials": opts.trials, "seed": opts.seed},
        timing={**timing, "trials_per_minute": 60 * len(trials) / max(timing["wall_s"], 1e-9)},
    )
    for line in report.summary():
        print(line)
    print(
        f"  {len(trials)} trials in {timing['wall_s']:.1f} s wall, {timing['cpu_s']:.1f} s CPU "
        f"on {int(timing['workers'])} workers"
    )
    if report.worst_seed is not None:
        flags = replay_flags(args)
        print(
            f"  replay: showc preview {args.show} --trial {report.worst_seed}"
            + (f" {flags}" if flags else "")
        )
    if args.json:
        import json

        write_text(args.json, json.dumps(report.to_dict(), indent=1, allow_nan=True) + "\n")
    if args.plot:
        from showc.robustness.plot import plot_report

        plot_report(report, Path(args.plot))
    return 0 if report.passed.k == report.passed.n else 1


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("robustness", help="Monte Carlo campaign: wind, noise, lost links, faults")
    p.add_argument("show", metavar="SHOW.yaml")
    p.add_argument("--trials", type=int, default=20, metavar="N")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="campaign seed")
    p.add_argument(
        "--tolerance",
        type=float,
        default=0.5,
        metavar="M",
        help="a formation is reached when every healthy drone is this near; 0.5",
    )
    p.add_argument(
        "--scheduler", metavar="ADDRESS", help="a running Dask scheduler, tcp://host:8786"
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="W",
        help="local worker processes; default this machine's cores",
    )
    p.add_argument("--json", metavar="FILE", help="write the report as JSON")
    p.add_argument("--plot", metavar="FILE", help="write histograms (.png, .svg, .pdf)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    add_disturbance_args(p)
    p.set_defaults(func=cmd_robustness)


def replay_trial(data, args: argparse.Namespace):
    """``showc preview SHOW.yaml --trial SEED``: the compiled show ``data`` flown again as
    trial SEED under the disturbance options (a recording cannot be re-flown)."""
    from showc.model import ShowcError
    from showc.pipeline import CompiledShow
    from showc.robustness.trials import replay

    if not isinstance(data, CompiledShow):
        raise ShowcError("--trial replays a show file (SHOW.yaml), not a recording")
    if not 0 <= args.trial < 2**32:
        raise ShowcError("--trial SEED must be 0..4294967295 (a seed printed by showc robustness)")
    return replay(data, disturbances_from_args(args, args.trial))
