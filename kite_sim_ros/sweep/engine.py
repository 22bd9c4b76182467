"""Where a sweep's runs fly: Dask distributed, a LocalCluster of worker processes on this machine
by default, or an existing cluster's scheduler. One run is one task (one single-threaded
process flies one kite at a time), or with `per_task` K up to K runs are one task flown together
through the batch stepper (sim/batch_runner.py); rows stream back as tasks finish, in any
order."""
from __future__ import annotations

import contextlib
import logging
import uuid

from .flight import failed_row, fly, fly_batch

CONNECT_TIMEOUT = "20s"     # for --scheduler: a wrong address is said, not waited on forever
POLL = 0.5                 # s between looks at a stop request while runs fly


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A distributed.Client: on `scheduler` (tcp://HOST:PORT) if given, else on a LocalCluster
    of `workers` processes (default: one per core), one thread each, no dashboard."""
    from distributed import Client, LocalCluster
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError) as e:
            raise OSError(f"--scheduler {scheduler}: no Dask scheduler answers ({e})") from None
        with client:
            yield client
        return
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        yield client


def tasks(runs: list[tuple[str, object]], per_task: int) -> list[list[tuple[str, object]]]:
    """The runs in tasks of at most per_task, in order, each of one control rate (a batch
    flies one)."""
    by_rate: dict[float, list] = {}
    for name, scenario in runs:
        by_rate.setdefault(scenario.rate_hz, []).append((name, scenario))
    return [group[i:i + per_task] for group in by_rate.values()
            for i in range(0, len(group), per_task)]


def fly_all(client, runs: list[tuple[str, object]], duration: float | None, stop=None,
            per_task: int = 1):
    """Yield (name, row) for each (name, Scenario) in `runs` as its task finishes. A worker that
    dies under a task (the scheduler gives up on it, KilledWorker) makes its runs' rows failed.
    `stop()`, asked every POLL seconds, ends the sweep when it returns non-zero: the tasks not
    finished are cancelled."""
    from distributed import wait
    token = uuid.uuid4().hex[:8]        # task keys unique on a cluster that others share
    pending = {}
    for k, task in enumerate(tasks(runs, per_task)):
        key = f"kite-run-{token}-{k}"
        future = (client.submit(fly, task[0][1], duration, key=key, pure=False) if per_task == 1
                  else client.submit(fly_batch, [scenario for _, scenario in task], duration,
                                     key=key, pure=False))
        pending[future] = [name for name, _ in task]
    try:
        while pending and not (stop is not None and stop()):
            try:
                done, _ = wait(list(pending), timeout=POLL, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            for future in done:
                names = pending.pop(future)
                try:
                    rows = future.result() if per_task > 1 else [future.result()]
                except Exception as e:       # the task could not run: a dead worker, a lost one
                    rows = [failed_row(e) for _ in names]
                future.release()
                yield from zip(names, rows)
    finally:
        if pending:
            client.cancel(list(pending))
