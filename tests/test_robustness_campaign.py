"""The campaign on Dask distributed: a local cluster, a real scheduler process, the CLI.

Same campaign seed -> the same trials on 2 local workers and, through ``--scheduler``, on a
``dask scheduler`` + one ``dask worker`` started here as subprocesses on a free port; the
command's report, JSON, plot, exit codes, and its refusal of bad options in one line.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from showc.cli import main
from showc.fly.disturbances import Disturbances, Faults, Links, Noise, Observer, Wind
from showc.pipeline import compile_show
from showc.robustness.runner import run_campaign
from showc.robustness.trials import CampaignOptions, FlightSetup, trial_seeds
from tests.test_robustness_showfile import TINY

pytest.importorskip("distributed")
ROOT = Path(__file__).resolve().parents[1]

BASE = Disturbances(
    wind=Wind(5.0),
    noise=Noise.preset(0.02),
    links=Links(0.1),
    observer=Observer(True),
    faults=Faults(1, modes=("freeze", "land")),
)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    p = tmp_path_factory.mktemp("tiny") / "tiny.yaml"
    p.write_text(TINY)
    c = compile_show(p)
    s = c.show
    return p, FlightSetup(c.plan, s.limits, s.controller, s.timestep, s.export_rate)


def _strip(trials: list[dict]) -> list[dict]:
    return [{k: v for k, v in t.items() if k != "cpu_s"} for t in trials]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_cluster(tmp_path):
    """A real ``dask scheduler`` and one ``dask worker`` (one thread), torn down after."""
    port = _free_port()
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    addr = f"tcp://127.0.0.1:{port}"
    sched = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", str(port), "--dashboard-address", ":0", "--no-show"],
        env=env, stdout=subprocess.DEVNULL, stderr=open(tmp_path / "sched.log", "w"),
    )  # fmt: skip
    worker = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_worker", addr, "--nthreads", "1",
         "--nworkers", "1", "--no-dashboard", "--local-directory", str(tmp_path)],
        env=env, stdout=subprocess.DEVNULL, stderr=open(tmp_path / "worker.log", "w"),
    )  # fmt: skip
    try:
        from distributed import Client

        deadline = time.monotonic() + 60
        while True:
            try:
                with Client(addr, timeout=5) as c:
                    c.wait_for_workers(1, timeout=max(1.0, deadline - time.monotonic()))
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield addr
    finally:
        for p in (worker, sched):
            p.terminate()
        for p in (worker, sched):
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()


def test_scheduler_address_and_same_results_on_one_and_two_workers(
    tiny, dask_cluster, tmp_path, capsys
):
    """The same campaign on a 2-worker local cluster and, through ``--scheduler``, on a
    separately started scheduler with 1 worker: the same trials, seed for seed."""
    path, setup = tiny
    seen: list[tuple[int, int]] = []
    local, t2 = run_campaign(
        setup, BASE, CampaignOptions(trials=4, seed=9), workers=2,
        progress=lambda d, n: seen.append((d, n)),
    )  # fmt: skip
    assert t2["workers"] == 2 and seen[-1] == (4, 4) and len(seen) == 4
    assert [t["seed"] for t in local] == sorted(trial_seeds(9, 4))
    assert len({t["min_separation"] for t in local}) == 4  # distinct seeds, distinct flights
    out = tmp_path / "r.json"
    rc = main(["robustness", str(path), "--trials", "4", "--seed", "9", "--scheduler",
               dask_cluster, "--wind", "5", "--noise", "0.02", "--link-loss", "0.1",
               "--faults", "1", "--fault-modes", "freeze,land", "--json", str(out)])  # fmt: skip
    doc = json.loads(out.read_text())
    assert rc in (0, 1)
    assert doc["timing"]["workers"] == 1
    assert _strip(doc["trials"]) == _strip(local)  # 1 remote worker flew the same trials
    text = capsys.readouterr().out
    assert "collision-free" in text and f"--trial {doc['worst_seed']}" in text


def test_cli_report_catches_the_planted_collision(tmp_path, capsys):
    """Freeze faults with avoidance off: some trial collides; the report says so, exit 1."""
    path = ROOT / "shows" / "hello.yaml"
    js, png = tmp_path / "r.json", tmp_path / "r.png"
    rc = main(["robustness", str(path), "--trials", "4", "--workers", "2", "--faults", "8",
               "--fault-modes", "freeze", "--no-avoidance", "--json", str(js),
               "--plot", str(png), "-q"])  # fmt: skip
    doc = json.loads(js.read_text())
    assert rc == 1
    assert doc["collision_free"]["k"] < doc["collision_free"]["n"] == 4
    lo, hi = doc["collision_free"]["ci95"]
    assert 0 <= lo <= doc["collision_free"]["rate"] <= hi <= 1
    worst = min(doc["trials"], key=lambda t: t["min_separation"])
    assert worst["seed"] == doc["worst_seed"] and worst["collisions"] > 0
    assert worst["min_separation"] < 1.5 == doc["min_separation"]
    assert png.stat().st_size > 1000 and png.read_bytes()[:4] == b"\x89PNG"
    capsys.readouterr()


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--link-loss", "1.5"], "--link-loss"),
        (["--wind", "nan"], "--wind"),
        (["--fault-modes", "explode"], "--fault-modes"),
        (["--trials", "0"], "--trials"),
        (["--faults", "11"], "more than the show's 10 drones"),
    ],
)
def test_bad_options_are_one_line_and_exit_2(tiny, capsys, args, says):
    path, _ = tiny
    rc = main(["robustness", str(path), *args])
    err = capsys.readouterr().err
    assert rc == 2 and says in err and "Traceback" not in err
    assert len([ln for ln in err.splitlines() if ln.strip()]) == 1


def test_preview_trial_replays_the_seed(tiny, monkeypatch, capsys):
    """``preview --trial SEED`` serves the trial's flight, the same as the campaign's."""
    import showc.preview as preview

    path, setup = tiny
    got = {}
    monkeypatch.setattr(preview, "check_address", lambda h, p: type("A", (), {"exposed": False})())
    monkeypatch.setattr(preview, "serve", lambda data, **kw: got.setdefault("data", data))
    seed = trial_seeds(0, 1)[0]
    rc = main(["preview", str(path), "--trial", str(seed), "--faults", "1", "--no-avoidance"])
    assert rc == 0
    from showc.robustness.trials import fly

    full = Disturbances(seed=seed, observer=Observer(True), faults=Faults(1), avoidance=False)
    again = fly(setup, full)
    assert (got["data"].positions == again.positions).all()
    assert got["data"].flight.trial.seed == seed
