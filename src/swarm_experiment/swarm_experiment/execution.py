"""Running a batch's trials: in this process, on a Dask cluster (local or an existing one), or
through the ``sim_run`` executable over real DDS. Each headless trial is the graph of
:func:`swarm_experiment.graph.sim_graph` on the headless transport
(:mod:`swarm_experiment.headless`): the nodes' cores, built from the values the nodes would run
with, stepped in their order on simulated time."""

from __future__ import annotations

import json
import logging
import subprocess
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from arena_sim.model_profile import profile_yaml
from cyborg_common.ros2_run import command

from .graph import SimExperiment, sim_graph
from .headless import HeadlessGraph
from .metrics import Metrics, RunData, arrived_by, compute_metrics, path_of
from .trials import Trial, with_overrides

__all__ = ["cluster_of", "graph_trial", "headless_trial", "run_headless", "run_trial"]

RETRIES = 2  # a trial whose worker fails or is lost runs again at most this often
NO_WORKER_TIMEOUT = 120.0  # s the cluster may have no worker at all before the batch gives up
WAIT_POLL = 5.0  # s between looks at the cluster while no trial finishes


def run_trial(
    algorithm: str,
    seed: int,
    arena: str = "paper",
    duration: float = 300.0,
    cyborgs: int = 20,
    stop_when_arrived: bool = True,
    overrides: Sequence[tuple[str, Any]] = (),
    sensing: str = "mocap",
) -> RunData:
    """One headless trial; the record of what happened, for metrics and figures."""
    exp = SimExperiment(
        algorithm=algorithm,
        cyborgs=cyborgs,
        seed=seed,
        arena=arena,
        duration=duration,
        sensing=sensing,
    )
    nodes = with_overrides(sim_graph(exp), overrides)
    return HeadlessGraph(nodes, algorithm, seed).run(duration, stop_when_arrived)


def kept_record(trial: Trial, metrics: Metrics, run: RunData) -> RunData | None:
    """What a batch keeps of a finished trial's record for its figures: all of it when the trial
    is to be kept (the first paths figure), its paths when it did not arrive (the sheet of
    those), else nothing."""
    if trial.keep_run:
        return run
    return None if arrived_by(metrics) else path_of(run)


def headless_trial(trial: Trial) -> tuple[Metrics, RunData | None]:
    """A trial's metrics and what the batch keeps of its record: the task a worker runs."""
    run = run_trial(
        trial.algorithm,
        trial.seed,
        trial.arena,
        trial.duration,
        overrides=trial.parameters,
        sensing=trial.sensing,
    )
    metrics = compute_metrics(run)
    return metrics, kept_record(trial, metrics, run)


def graph_trial(trial: Trial, out: Path) -> tuple[Metrics, RunData | None]:
    """A trial through the ``sim_run`` executable (real node processes over DDS)."""
    run_dir = out / "graph" / f"{trial.algorithm}_{trial.seed:03d}"
    argv = [
        "--algorithm",
        trial.algorithm,
        "--seed",
        str(trial.seed),
        "--arena",
        trial.arena,
        "--duration",
        str(trial.duration),
        "--sensing",
        trial.sensing,
        "--out",
        str(run_dir),
        "--quiet",
    ]
    if trial.profile:  # the profile's values, kept beside the run as the file it ran with
        run_dir.mkdir(parents=True, exist_ok=True)
        profile = run_dir / "model_profile.yaml"
        profile.write_text(profile_yaml(dict(trial.profile)))
        argv += ["--model", str(profile)]
    subprocess.run(command("swarm_experiment", "sim_run", argv), check=True)
    metrics: Metrics = json.loads((run_dir / "report" / "metrics.json").read_text())
    # here, not at the top: the report loads matplotlib, which a headless worker does not need
    from swarm_bag.bag import Bag

    from .report import run_from_bag

    run = run_from_bag(Bag(run_dir / "bag"), None, None, None)  # what the nodes recorded
    return metrics, kept_record(trial, metrics, run)


@contextmanager
def cluster_of(jobs: int, scheduler: str | None) -> Iterator[str | None]:
    """The address trials are sent to for the context: ``scheduler``, or that of a local cluster
    of ``jobs`` worker processes started for it (None with ``jobs`` 0: run in this process). A
    command that runs many small batches keeps one cluster for all of them."""
    if scheduler or jobs <= 0:
        yield scheduler
        return
    from dask.distributed import LocalCluster

    with LocalCluster(
        n_workers=jobs,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
    ) as cluster:
        yield cluster.scheduler_address


def run_headless(
    trials: Sequence[Trial], jobs: int, scheduler: str | None
) -> Iterator[tuple[Trial, Metrics, RunData | None]]:
    """Each trial with its metrics and kept record (:func:`kept_record`), as it finishes: on the
    cluster at ``scheduler``, on a local cluster of ``jobs`` workers, or (``jobs`` 0) in this
    process. A cluster left without any worker for ``NO_WORKER_TIMEOUT`` s is a RuntimeError,
    not a wait without end."""
    with cluster_of(jobs, scheduler) as address:
        if address is None:
            for trial in trials:
                yield trial, *headless_trial(trial)
            return
        from dask.distributed import Client, wait

        with Client(address) as client:
            futures = {
                client.submit(headless_trial, t, retries=RETRIES, pure=False): t for t in trials
            }
            pending, seen_worker = set(futures), time.monotonic()
            while pending:
                try:
                    done, pending = wait(pending, timeout=WAIT_POLL, return_when="FIRST_COMPLETED")
                except TimeoutError:
                    if client.scheduler_info()["workers"]:
                        seen_worker = time.monotonic()
                    elif time.monotonic() - seen_worker > NO_WORKER_TIMEOUT:
                        raise RuntimeError(
                            f"the Dask cluster has had no worker for {NO_WORKER_TIMEOUT:g} s; "
                            f"{len(pending)} trials did not run"
                        ) from None
                    continue
                for future in done:
                    yield futures[future], *future.result()
