"""Dask scheduling of task units, with a progress line.

Default: a LocalCluster of single-threaded worker processes. An address (the
``--scheduler`` option or the DEM_SCHEDULER environment variable) uses an
existing cluster instead: `dask scheduler` + `dask worker`, dask-jobqueue or
dask-gateway. A lost worker's tasks are re-run by dask; results are keyed by
task id, so no point is lost or duplicated.
"""
import importlib.util
import logging
import os
import sys
import time

from pipeline.run.cache import read_cached, write_cached
from pipeline.run.tasks import run_task

log = logging.getLogger(__name__)
SCHEDULER_ENV = "DEM_SCHEDULER"


class SchedulerUnreachable(ValueError):
    """The scheduler address given by the user does not answer."""


def open_client(workers=2, scheduler=None):
    """(client, cluster-or-None). Imports dask lazily: it is slow to import."""
    from dask.distributed import Client, LocalCluster
    # distributed installs its own INFO-level logging on import; keep the
    # user's terminal for the progress line and real problems
    logging.getLogger("distributed").setLevel(logging.ERROR)
    address = scheduler or os.environ.get(SCHEDULER_ENV)
    if address:
        try:
            return Client(address, timeout="20s"), None
        except (OSError, TimeoutError) as err:
            raise SchedulerUnreachable(f"cannot reach the dask scheduler at {address!r}: "
                                       f"{err}") from None
    dashboard = _has_bokeh()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0" if dashboard else None,
                           silence_logs=logging.ERROR)
    client = Client(cluster)
    if dashboard and client.dashboard_link:
        sys.stderr.write(f"dask dashboard: {client.dashboard_link}\n")
    return client, cluster


def _has_bokeh():
    """The dask dashboard needs bokeh (the ``dashboard`` extra)."""
    return importlib.util.find_spec("bokeh") is not None


class LazyClient:
    """A client opened on first use (a run served from the cache needs none)
    and closed with its cluster on exit: ``with LazyClient(2) as client:
    client()``. Given an open ``client`` (e.g. a notebook's), it uses that one
    and leaves it open; given another LazyClient, it opens (and leaves) that
    one only if a run needs it."""

    def __init__(self, workers=2, scheduler=None, client=None):
        self.workers, self.scheduler = workers, scheduler
        self.outer = client if isinstance(client, LazyClient) else None
        self.opened = None if client is None or self.outer else (client, None)
        self.owned = client is None

    def __call__(self):
        if self.outer is not None:
            return self.outer()
        if self.opened is None:
            self.opened = open_client(self.workers, self.scheduler)
        return self.opened[0]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.opened is not None and self.owned:
            client, cluster = self.opened
            client.close()
            if cluster is not None:
                cluster.close()
        return False


class Progress:
    """done / failed / remaining on stderr: redrawn in place on a terminal,
    one line per tenth of the work otherwise (CI logs)."""

    def __init__(self, total, stream=sys.stderr, enabled=True):
        self.total, self.done, self.failed = total, 0, 0
        self.stream, self.enabled = stream, enabled and total > 0
        self.t0 = time.perf_counter()
        self.tty = hasattr(stream, "isatty") and stream.isatty()
        self._last_decile = -1

    def update(self, failed):
        self.done += 1
        self.failed += int(failed)
        if not self.enabled:
            return
        frac = self.done / self.total
        bar = "#" * int(30 * frac) + "-" * (30 - int(30 * frac))
        elapsed = time.perf_counter() - self.t0
        left = self.total - self.done
        # the longest tests go first, so this rate errs on the long side
        eta = f", about {_duration(elapsed * left / self.done)} left" if left else ""
        line = (f"[{bar}] {self.done}/{self.total} done, {self.failed} failed, "
                f"{left} remaining, {_duration(elapsed)}{eta}")
        if self.tty:
            self.stream.write("\r" + line + ("\n" if self.done == self.total else ""))
        elif int(10 * frac) != self._last_decile:
            self._last_decile = int(10 * frac)
            self.stream.write(line + "\n")
        self.stream.flush()


def _duration(seconds):
    return f"{seconds:.0f} s" if seconds < 120 else f"{seconds / 60:.1f} min"


# relative cost of the tests: the longest go first, so no worker is left
# running a long test alone at the end
COST = {"triaxial": 3, "ucs": 2, "brazilian": 1}


def compute(client, tasks, on_result, progress=None):
    """Submit every task; call ``on_result(task_id, payload)`` as each finishes."""
    from dask.distributed import as_completed
    futures = {client.submit(run_task, task, key=f"dem-task-{tid}", pure=False,
                             priority=COST.get(task["spec"]["test"], 0)): tid
               for tid, task in tasks.items()}
    for fut in as_completed(futures):
        tid = futures[fut]
        try:
            payload = fut.result()
        except Exception as err:      # the cluster gave up on it (e.g. killed repeatedly)
            payload = {"status": "failed", "reason": f"{type(err).__name__}: {err}",
                       "spec": tasks[tid]["spec"]}
        on_result(tid, payload)
        if progress is not None:
            progress.update(payload["status"] != "ok")
        fut.release()


def run_cached(client, cache_dir, tasks, progress=None):
    """Payloads of ``tasks`` ({task id: task}): read from the cache, the missing
    ones computed and cached as each arrives, so an interrupted run keeps what
    finished. ``client`` is called for the dask client only when something is
    missing (a run served from the cache opens no cluster); ``progress(n)``,
    if given, makes the Progress of the n missing tasks. Returns
    (payloads, number computed)."""
    payloads = {tid: read_cached(cache_dir, tid) for tid in tasks}
    missing = {tid: t for tid, t in tasks.items() if payloads[tid] is None}

    def keep(tid, payload):
        write_cached(cache_dir, tid, payload)
        payloads[tid] = payload

    if missing:
        compute(client(), missing, keep, progress(len(missing)) if progress else None)
    return payloads, len(missing)
