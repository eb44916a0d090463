"""Scale-out: a real dask-scheduler and two dask-workers on loopback give the same results
as the single-machine run."""
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from conftest import small_config, small_real_config
from quadplan_py import distributed, runner, sweep

STARTUP_S = 60.0
IGNORED = {"id", "map_id", "experiment_id", "frontend_ms", "corridor_ms", "backend_ms",
           "validation_ms", "verify_ms", "total_ms", "wall_s", "peak_rss_kb", "worker", "created"}


def _cmd(name, module):
    exe = shutil.which(name, path="/usr/bin:" + os.environ.get("PATH", ""))
    return [exe] if exe else [sys.executable, "-m", module]


@pytest.fixture
def cluster(tmp_path):
    procs = []
    logs = []

    def start(cmd, tag):
        log = open(tmp_path / f"{tag}.log", "w")
        logs.append(log)
        env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=str(tmp_path),
                             env=env, start_new_session=True)
        procs.append(p)
        return p

    sched_file = tmp_path / "scheduler.json"
    try:
        start(_cmd("dask-scheduler", "distributed.cli.dask_scheduler") +
              ["--host", "127.0.0.1", "--port", "0", "--no-dashboard",
               "--scheduler-file", str(sched_file)], "scheduler")
        deadline = time.monotonic() + STARTUP_S
        address = None
        while address is None and time.monotonic() < deadline:
            try:
                address = json.loads(sched_file.read_text())["address"]
            except (OSError, ValueError, KeyError):  # not there yet, or half written
                time.sleep(0.1)
        assert address, (tmp_path / "scheduler.log").read_text()
        for i in range(2):
            start(_cmd("dask-worker", "distributed.cli.dask_worker") +
                  [address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                   "--host", "127.0.0.1", "--name", f"w{i}", "--death-timeout", "60",
                   "--local-directory", str(tmp_path / f"w{i}")], f"worker{i}")
        from distributed import Client

        with Client(address, timeout=STARTUP_S) as c:
            c.wait_for_workers(2, timeout=STARTUP_S)
        yield address
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in reversed(procs):
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=15)
        for log in logs:
            log.close()


def rows(db_path):
    conn = sqlite3.connect(str(db_path))
    conn.row_factory = sqlite3.Row
    out = {}
    for r in conn.execute("SELECT r.*, m.map_type, m.map_seed, m.density, m.start FROM runs r "
                          "JOIN maps m ON m.id = r.map_id"):
        d = dict(r)
        out[(d["map_type"], d["map_seed"], d["frontend"], d["backend"], d["seed"])] = {
            k: v for k, v in d.items() if k not in IGNORED}
    conn.close()
    return out


def test_dask_cluster_matches_single_machine(tmp_path, fake_cli, fake_behaviour, cluster):
    probe = sweep.Sweep(small_config())
    crash = probe.episode_seeds(probe.maps[2])[0]
    fake_behaviour({"crash": [crash]})  # the workers inherit $FAKE_QP_BEHAVIOUR
    cfg = small_config()
    (tmp_path / "local").mkdir()
    (tmp_path / "dask").mkdir()
    s1 = sweep.run_sweep(sweep.Sweep(cfg), str(tmp_path / "local" / "r.db"),
                         distributed.SerialExecutor(), fake_cli, progress=False)
    ex = distributed.DaskExecutor(scheduler=cluster)
    try:
        assert ex.n_workers() == 2
        s2 = sweep.run_sweep(sweep.Sweep(cfg), str(tmp_path / "dask" / "r.db"), ex, fake_cli,
                             progress=False)
    finally:
        ex.close()
    reg = runner.list_registry(fake_cli)  # 4 maps x front-ends x back-ends
    n = 4 * len(reg["frontends"]) * len([b for b in reg["backends"] if b != "none"])
    assert s1["episodes_run"] == s2["episodes_run"] == n
    a, b = rows(tmp_path / "local" / "r.db"), rows(tmp_path / "dask" / "r.db")
    assert a.keys() == b.keys()
    for k in a:
        assert a[k] == b[k], k
    assert any(v["status"] == "crash:SIGSEGV" for v in b.values())
    conn = sqlite3.connect(str(tmp_path / "dask" / "r.db"))
    workers = {w for (w,) in conn.execute("SELECT worker FROM runs")}
    conn.close()
    assert all("/" in w for w in workers), workers  # host/dask-worker-name


def test_dask_cluster_matches_single_machine_with_the_real_cli(tmp_path, real_cli, cluster):
    cfg = small_real_config(combos=["jps+gcopter", "jps+none"])
    (tmp_path / "local").mkdir()
    (tmp_path / "dask").mkdir()
    s1 = sweep.run_sweep(sweep.Sweep(cfg), str(tmp_path / "local" / "r.db"),
                         distributed.SerialExecutor(), real_cli, progress=False)
    ex = distributed.DaskExecutor(scheduler=cluster)
    try:
        s2 = sweep.run_sweep(sweep.Sweep(cfg), str(tmp_path / "dask" / "r.db"), ex, real_cli,
                             progress=False)
    finally:
        ex.close()
    assert s1["episodes_run"] == s2["episodes_run"] == 8
    a, b = rows(tmp_path / "local" / "r.db"), rows(tmp_path / "dask" / "r.db")
    assert a.keys() == b.keys()
    for k in a:
        # The real planner's statistics include its stage wall times: compare their names.
        sa, sb = json.loads(a[k].pop("stats") or "{}"), json.loads(b[k].pop("stats") or "{}")
        assert {s: sorted(v) for s, v in sa.items()} == {s: sorted(v) for s, v in sb.items()}
        assert a[k] == b[k], k
    assert sum(v["status"] == "success" for v in b.values()) >= 6


def test_local_cluster_of_one_worker_runs_quiet_workers():
    # `--jobs 1 --local-cluster` is a one-worker Dask cluster (the scale-out baseline runs the
    # same executor as the N-worker side), and its workers do not sample their own stacks.
    ex = distributed.make_executor(1, local_cluster=True)
    try:
        assert isinstance(ex, distributed.DaskExecutor)
        assert ex.n_workers() == 1
        seen = ex._client.run(lambda: __import__("dask").config.get(
            "distributed.worker.profile.enabled"))
        assert list(seen.values()) == [False]
        assert [r for _, r, _ in ex.map_unordered(abs, [-3])] == [3]
    finally:
        ex.close()
    assert isinstance(distributed.make_executor(1), distributed.SerialExecutor)
