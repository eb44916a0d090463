"""Issue 10 items 9-11: bench bad input (exit 2, one line), generation failures (exit 1),
stale temporary files of killed runs, and several bench processes on one database."""
import collections
import os
import socket
import sqlite3
import subprocess
import sys
import time

from conftest import REPO, SCRIPTS, read_calls, small_config
from quadplan_py import db, distributed, fileio, runner, sweep

BENCH = os.path.join(SCRIPTS, "quadplan_bench.py")
TINY = os.path.join(REPO, "test", "data", "sweep_tiny.yaml")


def bench(*args, env=None):
    e = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, BENCH, *map(str, args)], capture_output=True,
                          text=True, env=e, cwd=REPO, timeout=300)


def error_lines(stderr):
    return [l for l in stderr.splitlines() if "error" in l.lower() or "Traceback" in l]


def dead_pid():
    """A pid that is not running: a child that has exited and been reaped."""
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_unknown_map_type_is_bad_input(tmp_path, fake_cli):
    r = bench("--maps", "foo:2", "--out", tmp_path / "r.db", "--cli", fake_cli, "--no-progress")
    assert r.returncode == 2, r.stdout + r.stderr
    lines = error_lines(r.stderr)
    assert len(lines) == 1 and lines[0].startswith("quadplan: error:"), r.stderr
    assert "unknown map type(s) foo" in lines[0] and "maze" in lines[0]


def test_unknown_combination_is_bad_input(tmp_path, fake_cli):
    r = bench("--maps", "maze:1", "--combos", "jps+warp", "--out", tmp_path / "r.db",
              "--cli", fake_cli, "--no-progress")
    assert r.returncode == 2 and "unknown combination(s) jps+warp" in r.stderr
    assert len(error_lines(r.stderr)) == 1


def test_out_that_is_not_sqlite_is_bad_input(tmp_path, fake_cli):
    for name, make in (("notes.txt", lambda p: p.write_text("not a database\n" * 100)),
                       ("adir.db", lambda p: p.mkdir())):
        p = tmp_path / name
        make(p)
        for extra in ((), ("--projection",)):
            args = ("--out", p) if extra else ("--maps", "maze:1", "--out", p, "--cli", fake_cli)
            r = bench(*args, *extra, "--no-progress")
            assert r.returncode == 2, (name, extra, r.stderr)
            assert "Traceback" not in r.stderr, r.stderr
            lines = error_lines(r.stderr)
            assert len(lines) == 1 and lines[0].startswith("quadplan: error:"), r.stderr
            assert str(p) in lines[0]
        if p.is_file():
            assert p.read_text().startswith("not a database")  # left untouched


def test_generation_failure_does_not_exit_0(tmp_path, fake_cli, fake_behaviour):
    probe = sweep.Sweep(small_config())
    bad = probe.maps[0].seed
    fake_behaviour({"gen_fail": [bad]})
    cfg = tmp_path / "sweep.yaml"
    cfg.write_text("name: test\nseed: 7\nmaps: {maze: {count: 2}}\ncombos: [jps+gcopter]\n"
                   "fly: false\n")
    for _ in range(2):  # also on a resume: the sweep is still incomplete
        r = bench("--config", cfg, "--out", tmp_path / "r.db", "--cli", fake_cli, "--no-progress")
        assert r.returncode == 1, r.stdout + r.stderr
        lines = error_lines(r.stderr)
        assert len(lines) == 1 and lines[0].startswith("quadplan: error:"), r.stderr
        assert "1 of 2 map(s) failed" in lines[0] and str(bad) in lines[0]
    conn = sqlite3.connect(str(tmp_path / "r.db"))
    assert conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 1  # the good map ran
    conn.close()


def test_resume_removes_temp_files_of_killed_runs(tmp_path, fake_cli):
    dead = dead_pid()
    live = os.getppid()
    (tmp_path / "maps").mkdir()
    (tmp_path / "configs").mkdir()
    stale = [tmp_path / "maps" / f"maze_123.tmp{dead}.pcd",
             tmp_path / "maps" / f"maze_123.json.tmp{dead}",
             tmp_path / "maps" / f".maze_9.tmp{live}.pcd.tmp{dead}-0",  # killed C++ writer
             tmp_path / "configs" / f"abc.yaml.tmp{dead}"]
    keep = [tmp_path / "maps" / f"maze_5.tmp{live}.pcd",  # a live writer's
            tmp_path / "maps" / "maze_5.pcd", tmp_path / "maps" / "tmp77.json"]
    for p in stale + keep:
        p.write_text("partial")
    s = sweep.run_sweep(sweep.Sweep(small_config(maps={"maze": {"count": 1}},
                                                 combos=["jps+gcopter"])),
                        str(tmp_path / "r.db"), distributed.SerialExecutor(), fake_cli,
                        progress=False)
    assert s["episodes_run"] == 1
    for p in stale:
        assert not p.exists(), p
    for p in keep:
        assert p.exists(), p
    assert not [f for f in os.listdir(tmp_path / "maps") if fileio.temp_pids(f)
                and f not in {k.name for k in keep}]


def test_atomic_write_never_leaves_a_partial_file(tmp_path):
    p = tmp_path / "out.json"
    p.write_text("old")
    try:
        with fileio.atomic_open(str(p)) as f:
            f.write("half")
            assert p.read_text() == "old"
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        pass
    assert p.read_text() == "old" and os.listdir(tmp_path) == ["out.json"]
    fileio.atomic_write(str(p), "new")
    assert p.read_text() == "new" and os.listdir(tmp_path) == ["out.json"]


def _plan_keys(call_log):
    keys = []
    # Episodes run alone (plan) or in a map's batch (the fake logs each as "episode").
    for c in read_calls(call_log, "plan") + read_calls(call_log, "episode"):
        opt = {}
        for i, a in enumerate(c):
            if a.startswith("--") and i + 1 < len(c):
                opt[a] = c[i + 1]
        keys.append((opt["--map"], opt["--frontend"], opt["--backend"], opt["--seed"]))
    return keys


def test_two_bench_processes_share_the_episodes(tmp_path, fake_cli, fake_behaviour):
    """Two concurrent clients on one database: every episode runs exactly once."""
    log = tmp_path / "calls.log"
    cfg = tmp_path / "tiny.yaml"
    # test/data/sweep_tiny.yaml with 3 episode seeds per map and a slow fake planner, so the
    # two processes overlap for several seconds.
    cfg.write_text(open(TINY).read() + "episodes_per_map: 3\nfly: false\n")
    fake_behaviour({"sleep_s": 0.4})
    env = dict(os.environ, FAKE_QP_CALL_LOG=str(log))
    cmd = [sys.executable, BENCH, "--config", str(cfg), "--out", str(tmp_path / "r.db"),
           "--cli", fake_cli, "--no-progress"]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=env, cwd=REPO) for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (o, e) in zip(procs, outs):
        assert p.returncode == 0, o + e
    keys = _plan_keys(log)
    dup = [k for k, n in collections.Counter(keys).items() if n > 1]
    assert len(keys) == 12 and not dup, (dup, outs)
    conn = sqlite3.connect(str(tmp_path / "r.db"))
    assert conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 12
    assert conn.execute("SELECT COUNT(*) FROM claims").fetchone()[0] == 0
    conn.close()
    ran = [int(o.split("ran ")[1].split()[0]) for o, _ in outs]
    assert sum(ran) == 12, outs


def _claim_row(conn, exp_id, map_id, fe, be, seed, pid, heartbeat):
    conn.execute("INSERT INTO claims VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                 (exp_id, map_id, fe, be, seed, f"{socket.gethostname()}:{pid}:x",
                  socket.gethostname(), pid, heartbeat, heartbeat))
    conn.commit()


def test_claims_of_a_killed_process_are_taken_over(tmp_path, fake_cli):
    cfg = small_config(maps={"maze": {"count": 1}}, combos=["jps+gcopter", "rrt_star+gcopter"],
                       fly=False)
    sw = sweep.Sweep(cfg)
    path = str(tmp_path / "r.db")
    conn = db.connect(path)
    exp_id = db.get_or_create_experiment(conn, sw.key(), sw.name, sw.config_yaml(), REPO,
                                         fake_cli)
    spec = sw.maps[0]
    doc, fail = runner.ensure_map(fake_cli, spec.request(), str(tmp_path), 30, None)
    assert fail is None
    map_id = db.upsert_map(conn, exp_id, runner.map_record({**spec.request(), "index": 0}, doc))
    seed = sw.episode_seeds(spec)[0]
    now = time.time()
    _claim_row(conn, exp_id, map_id, "jps", "gcopter", seed, dead_pid(), now)  # killed client
    _claim_row(conn, exp_id, map_id, "rrt_star", "gcopter", seed, os.getppid(), now)  # live
    conn.close()
    s = sweep.run_sweep(sw, path, distributed.SerialExecutor(), fake_cli, progress=False)
    assert s["episodes_run"] == 1 and s["claims_taken_over"] == 1
    assert s["episodes_elsewhere"] == 1
    conn = sqlite3.connect(path)
    assert [r[0] for r in conn.execute("SELECT frontend FROM runs")] == ["jps"]
    assert conn.execute("SELECT COUNT(*) FROM claims").fetchone()[0] == 1  # the live one
    # A live pid whose heartbeat stopped long ago (pid reused, or a hung client) is stale too.
    conn.execute("UPDATE claims SET heartbeat = ?", (now - 2 * db.STALE_S,))
    conn.commit()
    conn.close()
    s = sweep.run_sweep(sw, path, distributed.SerialExecutor(), fake_cli, progress=False)
    assert s["episodes_run"] == 1 and s["claims_taken_over"] == 1
