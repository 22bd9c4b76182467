"""Where a sweep's runs fly: Dask distributed, a LocalCluster of worker processes on this machine
by default, or an existing cluster's scheduler. One run is one task (one single-threaded
process flies one kite at a time); rows stream back as runs finish, in any order."""
from __future__ import annotations

import contextlib
import logging
import uuid

from .flight import failed_row, fly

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


def fly_all(client, runs: list[tuple[str, object]], duration: float | None, stop=None):
    """Yield (name, row) for each (name, Scenario) in `runs` as it finishes. A worker that dies
    under a run (the scheduler gives up on it, KilledWorker) makes that run's row failed.
    `stop()`, asked every POLL seconds, ends the sweep when it returns non-zero: the runs not
    finished are cancelled."""
    from distributed import wait
    token = uuid.uuid4().hex[:8]        # task keys unique on a cluster that others share
    pending = {client.submit(fly, scenario, duration, key=f"kite-run-{token}-{k}", pure=False): name
               for k, (name, scenario) in enumerate(runs)}
    try:
        while pending and not (stop is not None and stop()):
            try:
                done, _ = wait(list(pending), timeout=POLL, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            for future in done:
                name = pending.pop(future)
                try:
                    row = future.result()
                except Exception as e:       # the task could not run: a dead worker, a lost one
                    row = failed_row(e)
                future.release()
                yield name, row
    finally:
        if pending:
            client.cancel(list(pending))
