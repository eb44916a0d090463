"""Executors for sweep tasks: serial (default), a local process pool, or Dask.

All executors expose `map_unordered(fn, tasks)` yielding (task, result, error) as tasks
finish, so the caller (the only database writer) stores results as they arrive. Each worker
runs one episode at a time: a pool of N processes / N single-threaded Dask workers runs at
most N planners concurrently (default 1: no CPU contention in the measured times).
"""

import concurrent.futures
import multiprocessing
import os
import sys
import tempfile
import zipfile


def progress_bar(total, unit, enabled=True):
    """tqdm bar with ETA on a TTY; a no-op object otherwise."""
    enabled = enabled and sys.stderr.isatty() and total > 0
    if enabled:
        try:
            from tqdm import tqdm

            return tqdm(total=total, unit=unit[:-1] if unit.endswith("s") else unit,
                        desc=unit, file=sys.stderr, dynamic_ncols=True, smoothing=0.05)
        except ImportError:
            pass
    return _NoBar()


class _NoBar:
    def update(self, n=1):
        pass

    def set_postfix(self, *a, **k):
        pass

    def close(self):
        pass


class SerialExecutor:
    """Runs tasks in this process, one after the other."""

    description = "serial (1 episode at a time)"
    lazy = True  # pulls the next task only when the previous one finished

    def map_unordered(self, fn, tasks):
        for t in tasks:
            try:
                r = fn(t)
            except Exception as e:  # noqa: BLE001 - recorded, sweep goes on
                yield t, None, e
                continue
            yield t, r, None

    def close(self):
        pass


class PoolExecutor:
    """A local pool of worker processes (forkserver: no inherited threads or locks)."""

    def __init__(self, jobs):
        self.jobs = jobs
        self.description = f"process pool ({jobs} workers)"
        self._pool = concurrent.futures.ProcessPoolExecutor(
            max_workers=jobs, mp_context=multiprocessing.get_context("forkserver"))

    # Pulls tasks as workers free up (at most 2 per worker queued), so a caller that claims
    # each task when it is pulled (sweep.run_sweep) leaves the rest to other clients.
    lazy = True

    def map_unordered(self, fn, tasks):
        it = iter(tasks)
        futs = {}
        window = 2 * self.jobs

        def fill():
            for t in it:
                futs[self._pool.submit(fn, t)] = t
                if len(futs) >= window:
                    return

        try:
            fill()
            while futs:
                done, _ = concurrent.futures.wait(
                    futs, return_when=concurrent.futures.FIRST_COMPLETED)
                for f in done:
                    t = futs.pop(f)
                    try:
                        r, e = f.result(), None
                    except Exception as ex:  # noqa: BLE001
                        r, e = None, ex
                    yield t, r, e
                fill()
        finally:
            for f in futs:
                f.cancel()

    def close(self):
        self._pool.shutdown(wait=True, cancel_futures=True)


def _package_zip():
    """A zip of the quadplan_py package for workers that cannot import it."""
    pkg = os.path.dirname(os.path.abspath(__file__))
    fd, path = tempfile.mkstemp(prefix="quadplan_py_", suffix=".zip")
    os.close(fd)
    with zipfile.ZipFile(path, "w") as z:
        for name in sorted(os.listdir(pkg)):
            if name.endswith(".py"):
                z.write(os.path.join(pkg, name), f"quadplan_py/{name}")
    return path


# Dask's defaults suit interactive analysis: each worker samples its own stack every 10 ms
# and polls memory every 100 ms. Idle, a 2-worker LocalCluster then used 2.8 s of CPU per
# 20 s (14 % of a core taken from the planners on a 2-core machine); with these 0.5 s.
# Workers of a LocalCluster inherit the settings; set them on remote workers with
# DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False etc. (docs/benchmark.md).
QUIET_DASK_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    "distributed.admin.tick.interval": "500ms",
    "distributed.scheduler.work-stealing-interval": "500ms",
}


def quiet_dask_config():
    import dask

    dask.config.set(QUIET_DASK_CONFIG)


class DaskExecutor:
    """Tasks on a Dask cluster: an existing scheduler (tcp://host:port) or a LocalCluster.

    Workers must be single-threaded (dask-worker --nthreads 1) to keep one episode per
    core, and must be able to run the CLI at the path given (same install on every machine).
    The quadplan_py package is uploaded to workers that cannot import it.
    """

    def __init__(self, scheduler=None, jobs=1, connect_timeout_s=30):
        import logging

        from distributed import Client, LocalCluster

        logging.getLogger("distributed").setLevel(logging.WARNING)
        quiet_dask_config()
        self._cluster = None
        if scheduler:
            self._client = Client(scheduler, timeout=connect_timeout_s)
            self.description = f"Dask scheduler {scheduler}"
        else:
            self._cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                         dashboard_address=None, host="127.0.0.1")
            self._client = Client(self._cluster, timeout=connect_timeout_s)
            self.description = f"Dask LocalCluster ({jobs} workers)"
        self._zip = None
        # A lambda is shipped by value; a module-level function would need quadplan_py there.
        ok = self._client.run(
            lambda: __import__("importlib.util").util.find_spec("quadplan_py") is not None)
        if ok and not all(ok.values()):
            self._zip = _package_zip()
            self._client.upload_file(self._zip)

    def n_workers(self):
        return len(self._client.scheduler_info().get("workers", {}))

    def map_unordered(self, fn, tasks):
        from distributed import as_completed

        if not tasks:
            return
        futs = self._client.map(fn, tasks, pure=False)
        index = {f.key: t for f, t in zip(futs, tasks)}
        try:
            for f in as_completed(futs):
                t = index[f.key]
                try:
                    yield t, f.result(), None
                except Exception as e:  # noqa: BLE001
                    yield t, None, e
                f.release()
        finally:
            self._client.cancel([f for f in futs if not f.done()])

    def close(self):
        try:
            self._client.close()
        finally:
            if self._cluster is not None:
                self._cluster.close()
            if self._zip and os.path.exists(self._zip):
                os.remove(self._zip)


def make_executor(jobs=1, scheduler=None, local_cluster=False):
    if scheduler:
        return DaskExecutor(scheduler=scheduler)
    # A one-worker LocalCluster on request, so that a scale-out comparison runs the same
    # executor on both sides.
    if local_cluster:
        return DaskExecutor(jobs=max(1, jobs))
    if jobs <= 1:
        return SerialExecutor()
    return PoolExecutor(jobs)
