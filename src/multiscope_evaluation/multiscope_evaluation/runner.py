"""Where trials run: Dask (``distributed``) tasks on a local cluster or an existing scheduler, or in this process.

Two stages, as Dask tasks with dependencies: each simulated run once (``simulate``), then every trial estimated on
its run's pokes (``estimate``), which Dask starts as soon as its run is done, on the worker that holds the pokes.
Every task is a pure function of its arguments (per-trial seeds), so the results are the same wherever they ran;
the in-process path limits BLAS to one thread as Dask's workers do, so floating-point reductions match too.
A tqdm bar on stderr shows tasks done and the estimated time left.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from tqdm import tqdm

R = TypeVar("R")
T = TypeVar("T")


def _bar(total: int, desc: str) -> Any:
    return tqdm(total=total, desc=desc, unit="task", dynamic_ncols=True, mininterval=1.0)


def progress(items: Sequence[T], desc: str, unit: str = "run") -> Any:
    """``items`` with a tqdm bar on stderr (every benchmark longer than a minute shows one)."""
    return tqdm(items, desc=desc, unit=unit, dynamic_ncols=True, mininterval=1.0)


def run_two_stage(
    simulate: Callable[[R], Any],
    runs: Sequence[R],
    estimate: Callable[[T, Any], dict[str, Any]],
    trials: Sequence[tuple[T, int]],
    scheduler: str | None = None,
    workers: int | None = None,
    in_process: bool = False,
    desc: str = "trials",
) -> tuple[list[Any], list[dict[str, Any]]]:
    """``simulate`` every run, then ``estimate(trial, simulate(runs[i]))`` for each ``(trial, i)``; ordered results.

    Args:
        simulate: run -> pokes (picklable, module-level).
        runs: the distinct runs.
        estimate: (trial, pokes) -> record.
        trials: each trial with the index of its run in ``runs``.
        scheduler: address of an existing Dask scheduler (``tcp://host:8786``); None: a ``LocalCluster``.
        workers: local cluster size (default: one process per core).
        in_process: run everything here, sequentially (no Dask).
        desc: label of the progress bar.

    Returns:
        (pokes per run, record per trial), in the order given.

    """
    if in_process:
        from threadpoolctl import threadpool_limits  # noqa: PLC0415  (installed with scikit-learn)

        with threadpool_limits(limits=1), _bar(len(runs) + len(trials), desc) as bar:
            pokes = []
            for run in runs:
                pokes.append(simulate(run))
                bar.update()
            records = []
            for trial, i in trials:
                records.append(estimate(trial, pokes[i]))
                bar.update()
        return pokes, records
    from distributed import Client, LocalCluster, as_completed  # noqa: PLC0415

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    try:
        with Client(cluster if cluster is not None else scheduler) as client:
            sims = client.map(simulate, list(runs), key=[f"simulate-{i}" for i in range(len(runs))])
            ests = [client.submit(estimate, trial, sims[i], key=f"estimate-{j}") for j, (trial, i) in enumerate(trials)]
            with _bar(len(sims) + len(ests), desc) as bar:
                for _ in as_completed([*sims, *ests]):
                    bar.update()
            return client.gather(sims), client.gather(ests)
    finally:
        if cluster is not None:
            cluster.close()
