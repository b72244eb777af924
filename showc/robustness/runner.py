"""A campaign's trials on Dask distributed: a local cluster by default, or a running one.

``run_campaign`` submits one task per trial seed (``pure=False`` and a unique key each, so
Dask never merges two trials), the show's ``FlightSetup`` scattered once to every worker.
The local cluster runs ``workers`` processes (default: this machine's cores) with one thread
each, and its workers' numba, OpenMP and BLAS pools limited to one thread
(``NUMBA_NUM_THREADS`` etc.), so W workers use W cores. With ``scheduler`` (an address like
``tcp://host:8786``) the trials go to that cluster's workers instead; its workers should be
started with the same variables set. Results come back as they finish
(``progress(done, total)``) and are returned sorted by seed, so the outcome does not depend
on which worker ran what.
"""

from __future__ import annotations

import os
import time
import uuid
from collections.abc import Callable
from dataclasses import replace

from showc.fly.disturbances import Disturbances
from showc.model import InputError
from showc.robustness.trials import CampaignOptions, FlightSetup, run_trial, trial_seeds

THREAD_VARS = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def _one_thread_env() -> dict[str, str]:
    return dict.fromkeys(THREAD_VARS, "1")


def run_campaign(
    setup: FlightSetup,
    base: Disturbances,
    options: CampaignOptions,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    timeout: float = 30.0,
    client=None,
    seeds: list[int] | None = None,
) -> tuple[list[dict], dict[str, float]]:
    """Fly ``options.trials`` trials of ``setup`` under ``base`` with their own seeds.

    Returns (the ``run_trial`` dicts sorted by seed, timing: wall_s, cpu_s summed over the
    trials, workers). Raises ``InputError`` when the scheduler cannot be reached within
    ``timeout`` s. ``client``: a ``distributed.Client`` to use (and leave open) instead.
    ``seeds``: fly these trial seeds instead of the campaign's (a slice of them, to run a
    campaign in rounds).
    """
    from distributed import Client, LocalCluster, as_completed

    if seeds is None:
        seeds = trial_seeds(options.seed, options.trials)
    cluster = None
    wall0 = time.perf_counter()
    own = client is None
    try:
        if not own:
            pass
        elif scheduler is None:
            n = max(1, int(workers or os.cpu_count() or 1))
            saved = {k: os.environ.get(k) for k in THREAD_VARS}
            os.environ.update(_one_thread_env())  # inherited by the worker processes too
            try:
                cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                    env=_one_thread_env(),
                    silence_logs=40,
                )
            finally:
                for k, v in saved.items():
                    if v is None:
                        os.environ.pop(k, None)
                    else:
                        os.environ[k] = v
            client = Client(cluster, set_as_default=False)
        else:
            try:
                client = Client(scheduler, timeout=timeout, set_as_default=False)
            except (OSError, TimeoutError, ValueError) as e:
                raise InputError(None, f"--scheduler {scheduler}: cannot connect ({e})") from None
        try:
            nworkers = len(client.scheduler_info().get("workers", {}))
            shared = client.scatter(setup.prepared(), broadcast=True)
            tag = uuid.uuid4().hex[:8]
            futures = [
                client.submit(
                    run_trial,
                    shared,
                    replace(base, seed=s),
                    options.tolerance,
                    key=f"showc-trial-{s}-{tag}",
                    pure=False,
                )
                for s in seeds
            ]
            out = []
            for done, fut in enumerate(as_completed(futures, loop=client.loop), start=1):
                out.append(fut.result())
                if progress is not None:
                    progress(done, len(futures))
        finally:
            if own:
                client.close()
    finally:
        if cluster is not None:
            cluster.close()
    out.sort(key=lambda t: t["seed"])
    timing = {
        "wall_s": time.perf_counter() - wall0,
        "cpu_s": float(sum(t["cpu_s"] for t in out)),
        "workers": float(nworkers),
    }
    return out, timing
