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

# option dest -> (show-file key, default): the file's ``disturbances:`` key fills what the
# command line leaves out; what neither gives takes the default.
OPTIONS: dict[str, tuple[str, object]] = {
    "wind": ("wind", 0.0),
    "wind_direction": ("direction", 0.0),
    "gusts": ("gusts", None),
    "shear": ("shear", 1 / 7),
    "noise": ("noise", 0.0),
    "link_loss": ("link_loss", 0.0),
    "link_range": ("link_range", math.inf),
    "dwell": ("dwell", 0.5),
    "faults": ("faults", 0),
    "fault_modes": ("fault_modes", "drop,freeze,drift,land,home"),
    "spares": ("spares", False),
    "thrust": ("thrust", None),
    "observer": ("observer", True),
    "avoidance": ("avoidance", True),
}


def add_disturbance_args(p: argparse.ArgumentParser) -> None:
    """The disturbance options (shared by ``robustness`` and ``preview --trial``); each
    overrides the show file's ``disturbances:`` key of the same name."""
    g = p.add_argument_group(
        "disturbances (default: the show's disturbances: key, else none; options override it)"
    )
    g.add_argument("--wind", type=float, metavar="M/S", help="mean wind at 10 m")
    g.add_argument(
        "--wind-direction",
        type=float,
        metavar="DEG",
        help="towards, degrees from east (+x) to north (+y); default 0",
    )
    g.add_argument(
        "--gusts", type=float, metavar="M/S", help="Dryden gust std; default 0.17 x wind"
    )
    g.add_argument(
        "--shear",
        type=float,
        metavar="EXP",
        help="wind grows with height as (z / 10 m)^EXP; default 1/7, 0 uniform",
    )
    g.add_argument(
        "--noise",
        type=float,
        metavar="M",
        help="position error scale: 0.02 RTK, 1.5 plain GNSS (bias + wander + white)",
    )
    g.add_argument(
        "--link-loss",
        type=float,
        metavar="P",
        help="probability a link or broadcast is lost (0..1)",
    )
    g.add_argument("--link-range", type=float, metavar="M", help="links longer than this are down")
    g.add_argument(
        "--dwell", type=float, metavar="S", help="the graph switches at most every S seconds; 0.5"
    )
    g.add_argument("--faults", type=int, metavar="K", help="failed drones per trial")
    g.add_argument(
        "--fault-modes", metavar="LIST", help="comma-separated modes to draw from; default all"
    )
    g.add_argument(
        "--spares",
        action=argparse.BooleanOptionalAction,
        help="dark parked drones take over failed drones' slots (default off)",
    )
    g.add_argument(
        "--thrust",
        type=float,
        metavar="M/S2",
        help="actuator acceleration limit; default the show's max_acceleration",
    )
    g.add_argument(
        "--observer",
        action=argparse.BooleanOptionalAction,
        help="the disturbance observer (default on; --no-observer switches it off)",
    )
    g.add_argument(
        "--avoidance",
        action=argparse.BooleanOptionalAction,
        help="collision avoidance (default on; --no-avoidance switches it off)",
    )


def resolved_options(args: argparse.Namespace, spec=None) -> dict:
    """The disturbance options: the command line's, else the show file's (``spec``, a
    ``DisturbanceSpec``), else the defaults."""
    out = {}
    for dest, (key, default) in OPTIONS.items():
        v = getattr(args, dest, None)
        if v is None and spec is not None:
            v = getattr(spec, key)
            if dest == "fault_modes" and v is not None:
                v = ",".join(v)
        out[dest] = default if v is None else v
    return out


def disturbances_from_args(args: argparse.Namespace, seed: int = 0, spec=None):
    """The ``Disturbances`` the options (over the show's ``spec``) ask for, validated
    (``ShowcError`` when not)."""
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

    o = argparse.Namespace(**resolved_options(args, spec))

    def need(ok: bool, what: str) -> None:
        if not ok:
            raise ShowcError(what)

    fin = math.isfinite
    need(fin(o.wind) and 0 <= o.wind <= 60, "--wind must be 0..60 m/s")
    need(fin(o.wind_direction), "--wind-direction must be a number of degrees")
    need(o.gusts is None or (fin(o.gusts) and 0 <= o.gusts <= 30), "--gusts must be 0..30 m/s")
    need(fin(o.shear) and 0 <= o.shear <= 1, "--shear must be 0..1")
    need(fin(o.noise) and 0 <= o.noise <= 50, "--noise must be 0..50 m")
    need(0 <= o.link_loss < 1, "--link-loss must be in [0, 1)")
    need(o.link_range > 0, "--link-range must be positive")
    need(fin(o.dwell) and 0.01 <= o.dwell <= 1e4, "--dwell must be 0.01..10000 s")
    need(0 <= o.faults <= 100_000, "--faults must be 0..100000")
    modes = tuple(m.strip() for m in o.fault_modes.split(",") if m.strip())
    bad = [m for m in modes if m not in FAULT_MODES]
    need(
        bool(modes) and not bad,
        f"--fault-modes: unknown {bad}, choose from {','.join(FAULT_MODES)}",
    )
    need(o.thrust is None or (fin(o.thrust) and o.thrust > 0), "--thrust must be positive")
    return Disturbances(
        seed=int(seed),
        wind=Wind(o.wind, o.wind_direction, o.shear, o.gusts),
        noise=Noise.preset(o.noise) if o.noise > 0 else Noise(),
        links=Links(o.link_loss, o.link_range, o.dwell),
        observer=Observer(enabled=bool(o.observer)),
        actuators=Actuators(o.thrust),
        faults=Faults(o.faults, modes, spares=bool(o.spares)),
        avoidance=bool(o.avoidance),
    )


def settings_of(args: argparse.Namespace, spec=None) -> dict:
    """The resolved disturbance settings, for the report."""
    out = resolved_options(args, spec)
    out["link_range"] = None if not math.isfinite(out["link_range"]) else out["link_range"]
    return out


def replay_flags(args: argparse.Namespace) -> str:
    """The disturbance options given on the command line, as flags (for the replay hint;
    the show file's ``disturbances:`` key is read again by the replay)."""
    out = []
    for dest in OPTIONS:
        cur = getattr(args, dest, None)
        if cur is None:
            continue
        flag = "--" + dest.replace("_", "-")
        if isinstance(cur, bool):
            out.append(flag if cur else flag.replace("--", "--no-", 1))
        elif isinstance(cur, float):
            out.append(f"{flag} {cur:g}")
        else:
            out.append(f"{flag} {cur}")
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

    if args.trials is not None and not 1 <= args.trials <= 1_000_000:
        raise ShowcError("--trials must be 1..1000000")
    if args.tolerance is not None and not (math.isfinite(args.tolerance) and args.tolerance > 0):
        raise ShowcError("--tolerance must be a positive number of metres")
    if args.workers is not None and not 1 <= args.workers <= 1024:
        raise ShowcError("--workers must be 1..1024")
    disturbances_from_args(args)  # bad options fail before the compile
    outputs = [Output(f) for f in (args.json, args.plot) if f]
    compiled = compile_file(
        args.show, on_inputs=lambda inputs: refuse_overwriting_inputs(outputs, inputs)
    )
    show = compiled.show
    spec = show.disturbances
    base = disturbances_from_args(args, spec=spec)
    trials = args.trials or (spec.trials if spec and spec.trials else 20)
    tolerance = args.tolerance or (spec.tolerance if spec and spec.tolerance else 0.5)
    if base.faults.count > show.drones:
        raise ShowcError(
            f"--faults {base.faults.count} is more than the show's {show.drones} drones"
        )
    setup = FlightSetup(
        compiled.plan, show.limits, show.controller, show.timestep, show.export_rate
    )
    opts = CampaignOptions(trials, args.seed, tolerance)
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
        settings={**settings_of(args, spec), "trials": opts.trials, "seed": opts.seed},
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
    p.add_argument(
        "--trials", type=int, metavar="N", help="default: the show's disturbances.trials, else 20"
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="campaign seed")
    p.add_argument(
        "--tolerance",
        type=float,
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
    return replay(data, disturbances_from_args(args, args.trial, data.show.disturbances))
