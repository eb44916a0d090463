"""Episode isolation (crash, hang, oom, bad output), resume, retry, map cache."""
import json
import os
import sqlite3
import sys
import time

from conftest import read_calls, small_config
from quadplan_py import distributed, runner, sweep


def run(cfg, db_path, cli, **kw):
    return sweep.run_sweep(sweep.Sweep(cfg), str(db_path), distributed.SerialExecutor(), cli,
                           progress=False, **kw)


def statuses(db_path):
    conn = sqlite3.connect(str(db_path))
    rows = conn.execute("SELECT r.seed, r.status, r.wall_s, r.exit_code, r.message FROM runs r"
                        " ORDER BY r.id").fetchall()
    conn.close()
    return rows


def test_run_limited_kills_the_whole_group_on_timeout():
    t0 = time.perf_counter()
    res = runner.run_limited(["/bin/sh", "-c", "sleep 30 & sleep 30"], 0.5)
    assert res.timed_out and res.rc == -9
    assert time.perf_counter() - t0 < 5.0  # the grandchild holding the pipe died too


def test_run_limited_reports_peak_rss_and_signals():
    res = runner.run_limited([sys.executable, "-c", "x = bytearray(50 << 20); print(len(x))"],
                             30.0)
    assert res.rc == 0 and res.stdout.strip() == str(50 << 20).encode()
    assert res.peak_rss_kb > 40 * 1024
    res = runner.run_limited([sys.executable, "-c", "import os, signal; os.kill(os.getpid(), "
                              "signal.SIGABRT)"], 30.0)
    assert runner.classify_process_failure(res)[0] == "crash:SIGABRT"
    res = runner.run_limited([sys.executable, "-c", "x = bytearray(400 << 20)"], 30.0, 200)
    assert runner.classify_process_failure(res) is None  # exit 1 with MemoryError ...
    assert runner._looks_oom(res)                        # ... recognised from stderr
    res = runner.run_limited(["/nonexistent/cli"], 5.0)
    assert res.rc == 127


def test_misbehaving_episodes_are_recorded_and_the_sweep_goes_on(tmp_path, fake_cli,
                                                                fake_behaviour):
    maps = {"maze": {"count": 3}, "obstacles": {"count": 3}}
    probe = sweep.Sweep(small_config(maps=maps))
    seeds = [probe.episode_seeds(m)[0] for m in probe.maps]
    fake_behaviour({"crash": [seeds[0]], "hang": [seeds[1]], "oom": [seeds[2]], "oom_mb": 2048,
                    "bad_output": [seeds[3]], "bad_input": [seeds[4]],
                    "fail": {seeds[5]: "backend:validation_failed"}})
    cfg = small_config(maps=maps, combos=["jps+gcopter"],
                       planner_config={"rrt_star": {"range": 1.5}},
                       budgets={"episode_timeout_s": 1.5, "generate_timeout_s": 20.0,
                                "memory_mb": 300})
    s = run(cfg, tmp_path / "r.db", fake_cli)
    assert s["episodes_run"] == 6
    got = {seed: (status, wall) for seed, status, wall, _, _ in statuses(tmp_path / "r.db")}
    assert got[seeds[0]][0] == "crash:SIGSEGV"
    assert got[seeds[1]][0] == "timeout" and 1.5 <= got[seeds[1]][1] < 10
    assert got[seeds[2]][0] == "oom"
    assert got[seeds[3]][0] == "bad_output"
    assert got[seeds[4]][0] == "bad_input"
    assert got[seeds[5]][0] == "backend:validation_failed"
    conn = sqlite3.connect(str(tmp_path / "r.db"))
    fs, = conn.execute("SELECT failed_stage FROM runs WHERE seed = ?", (seeds[5],)).fetchone()
    params, = conn.execute("SELECT params FROM runs LIMIT 1").fetchone()
    conn.close()
    assert fs == "backend"
    assert json.loads(params)["rrt_star"]["range"] == 1.5


def test_resume_skips_completed_runs(tmp_path, fake_cli, call_log):
    cfg = small_config()
    db_path = tmp_path / "r.db"
    s = run(cfg, db_path, fake_cli)
    # 4 maps x (every registered front-end x gcopter; the 'none' back-end is not in 'all').
    reg = runner.list_registry(fake_cli)
    n = 4 * len(reg["frontends"]) * len([b for b in reg["backends"] if b != "none"])
    assert s["episodes_run"] == n and s["maps_generated"] == 4
    # A map's episodes (up to budgets.episodes_per_process, 12) share one plan-batch process.
    assert read_calls(call_log, "plan") == []
    assert len(read_calls(call_log, "plan-batch")) == 4 * -(-(n // 4) // 12)
    assert len(read_calls(call_log, "generate")) == 4
    before = statuses(db_path)
    call_log.unlink()
    s = run(cfg, db_path, fake_cli)
    assert s["episodes_run"] == 0 and s["episodes_skipped"] == n and s["maps_generated"] == 0
    assert read_calls(call_log, "plan") == [] and read_calls(call_log, "generate") == []
    assert read_calls(call_log, "plan-batch") == []
    # An interrupted sweep: drop three runs, the re-run completes exactly those.
    conn = sqlite3.connect(str(db_path))
    conn.execute("DELETE FROM runs WHERE id IN (SELECT id FROM runs ORDER BY id DESC LIMIT 3)")
    conn.commit()
    conn.close()
    s = run(cfg, db_path, fake_cli)
    assert s["episodes_run"] == 3 and len(read_calls(call_log, "plan-batch")) == 1
    after = statuses(db_path)
    assert sorted((r[0], r[1]) for r in after) == sorted((r[0], r[1]) for r in before)


def test_retry_reruns_only_matching_statuses(tmp_path, fake_cli, call_log, fake_behaviour):
    probe = sweep.Sweep(small_config())
    crash_seed = probe.episode_seeds(probe.maps[0])[0]
    fake_behaviour({"crash": [crash_seed]})
    cfg = small_config(combos=["jps+gcopter"])
    run(cfg, tmp_path / "r.db", fake_cli)
    call_log.unlink()
    s = run(cfg, tmp_path / "r.db", fake_cli, retry=("crash",))
    assert s["episodes_run"] == 1 and len(read_calls(call_log, "plan")) == 1


def test_map_generation_failure_and_cache(tmp_path, fake_cli, call_log, fake_behaviour):
    probe = sweep.Sweep(small_config())
    bad = probe.maps[1].seed
    fake_behaviour({"gen_fail": [bad]})
    cfg = small_config(combos=["jps+gcopter"])
    s = run(cfg, tmp_path / "a.db", fake_cli)
    assert s["maps_failed"] == 1 and s["episodes_run"] == 3
    conn = sqlite3.connect(str(tmp_path / "a.db"))
    st, = conn.execute("SELECT status FROM maps WHERE map_seed = ?", (bad,)).fetchone()
    conn.close()
    assert st == "generation_failed"
    # A second database in the same folder reuses the cached maps: no generate calls ...
    call_log.unlink()
    s = run(cfg, tmp_path / "b.db", fake_cli)
    assert [c for c in read_calls(call_log, "generate") if str(bad) not in c] == []
    # ... and an episode whose map file vanished regenerates it instead of failing.
    for f in os.listdir(tmp_path / "maps"):
        if f.endswith(".pcd"):
            os.remove(tmp_path / "maps" / f)
    conn = sqlite3.connect(str(tmp_path / "b.db"))
    conn.execute("DELETE FROM runs")
    conn.commit()
    conn.close()
    s = run(cfg, tmp_path / "b.db", fake_cli)
    assert s["episodes_run"] == 3
    assert all(not st.startswith("map_") for _, st, *_ in statuses(tmp_path / "b.db"))


def test_flown_crash_or_missed_goal_is_never_success():
    # A document whose plan succeeded (e.g. the ROS orchestrator's) with a crashed flight.
    base = {"status": "success", "failed_stage": "",
            "stages": {"validation": {"status": "success", "time": 0.01},
                       "verify": {"status": "success", "time": 0.01,
                                  "stats": {"min_clearance": 0.31}}}}
    r = runner.record_from_plan({**base, "flight": {"crashed": True, "reached_goal": False}})
    assert (r["status"], r["failed_stage"], r["flight_status"]) == (
        "flight:crashed", "flight", "crashed")
    r = runner.record_from_plan({**base, "flight": {"crashed": False, "reached_goal": False}})
    assert r["status"] == "flight:goal_not_reached" and r["flight_status"] == "goal_not_reached"
    # A ROS flight the tracker did not finish within the wall-clock flight timeout.
    r = runner.record_from_plan({**base, "flight": {"crashed": False, "reached_goal": False,
                                                    "timed_out": True}})
    assert r["status"] == "flight:timeout" and r["flight_status"] == "timeout"
    r = runner.record_from_plan({**base, "flight": {"crashed": False, "reached_goal": True}})
    assert r["status"] == "success" and r["flight_status"] == "success"
    assert r["verify_status"] == "success" and r["verdicts_disagree"] == 0
    assert r["min_clearance"] == 0.31
    # Disagreement of the check and verify is recorded.
    doc = {"status": "verify:validation_failed", "failed_stage": "verify",
           "stages": {"validation": {"status": "success"},
                      "verify": {"status": "validation_failed"}}}
    r = runner.record_from_plan(doc)
    assert r["verdicts_disagree"] == 1 and r["status"] == "verify:validation_failed"
    # No verify stage (an old CLI, or ROS mode): unknown, not "agree".
    assert runner.record_from_plan({"status": "success", "stages": {
        "validation": {"status": "success"}}})["verdicts_disagree"] is None


def test_record_from_plan_maps_every_field():
    doc = {"status": "flight:crashed", "failed_stage": "flight",
           "stages": {"frontend": {"status": "success", "time": 0.004, "message": "",
                                   "stats": {"expansions": 12}},
                      "corridor": {"status": "success", "time": 0.001},
                      "backend": {"status": "success", "time": 0.2, "stats": {"iterations": 9}},
                      "validation": {"status": "success", "time": 0.01}},
           "metrics": {"traj_duration": 8.1, "jerk_integral": 4.2, "path_length": 21.0,
                       "num_polytopes": 5, "distance_to_goal": 0.1, "collision": False,
                       "max_speed": 2.9, "max_acc": 1.9},
           "flight": {"tracking_error_mean": 0.02, "tracking_error_max": 0.08,
                      "energy_rpm3": 7.8e10, "energy_wh": 0.61, "profile": "mocap",
                      "crashed": True, "reached_goal": False, "duration": 9.0}}
    r = runner.record_from_plan(doc)
    assert r["status"] == "flight:crashed" and r["failed_stage"] == "flight"
    assert r["frontend_ms"] == 4.0 and r["corridor_ms"] == 1.0 and r["backend_ms"] == 200.0
    assert abs(r["total_ms"] - 205.0) < 1e-9 and r["validation_ms"] == 10.0
    assert r["collision"] == 0 and r["crashed"] == 1 and r["reached_goal"] == 0
    assert r["flight_status"] == "crashed" and r["energy_rpm3"] == 7.8e10
    assert r["energy_wh"] == 0.61 and r["flight_profile"] == "mocap"
    assert r["stats"] == {"frontend": {"expansions": 12}, "backend": {"iterations": 9}}
    assert r["num_polytopes"] == 5 and r["traj_duration"] == 8.1
    r = runner.record_from_plan({"status": "frontend:no_solution",
                                 "stages": {"frontend": {"status": "no_solution", "time": 0.2,
                                                         "message": "timeout"}}})
    assert r["failed_stage"] == "frontend" and r["backend_status"] is None
    assert r["message"] == "frontend: timeout" and r["total_ms"] == 200.0


def test_parse_json_output_tolerates_log_lines():
    assert runner.parse_json_output(b'[info] x\n{"status": "success"}\n') == {"status": "success"}
    assert runner.parse_json_output(b"garbage {") is None
    assert runner.parse_json_output(b"") is None


def _comparable(db_path):
    """Run rows without what depends on the process layout (wall time, exit code, RSS)."""
    conn = sqlite3.connect(str(db_path))
    conn.row_factory = sqlite3.Row
    rows = [dict(r) for r in conn.execute("SELECT * FROM runs ORDER BY map_id, frontend, "
                                          "backend, seed")]
    conn.close()
    for r in rows:
        for k in ("id", "wall_s", "exit_code", "peak_rss_kb", "created", "worker"):
            r.pop(k, None)
    return rows


def test_batches_record_what_one_process_per_episode_records(tmp_path, fake_cli, call_log,
                                                             fake_behaviour):
    """A map's episodes in one plan-batch process give the same records as one process each,
    misbehaving episodes included: a batch that dies (crash) or prints garbage has the
    episodes it did not report run again alone."""
    maps = {"maze": {"count": 2}, "obstacles": {"count": 2}}
    probe = sweep.Sweep(small_config(maps=maps))
    seeds = [probe.episode_seeds(m)[0] for m in probe.maps]
    fake_behaviour({"crash": [seeds[0]], "bad_output": [seeds[1]],
                    "fail": {seeds[2]: "backend:validation_failed"}})
    combos = ["jps+gcopter", "astar+gcopter", "rrt_star+gcopter"]
    single = small_config(maps=maps, combos=combos,
                          budgets={"episode_timeout_s": 20.0, "generate_timeout_s": 20.0,
                                   "memory_mb": 1024, "episodes_per_process": 1})
    batched = dict(single, budgets=dict(single["budgets"], episodes_per_process=12))
    run(single, tmp_path / "single.db", fake_cli)
    assert read_calls(call_log, "plan-batch") == []
    call_log.unlink()
    s = run(batched, tmp_path / "batched.db", fake_cli)
    assert s["episodes_run"] == 12
    # One batch per map; the crashed and the garbage batch's episodes again alone (3 + 3).
    assert len(read_calls(call_log, "plan-batch")) == 4
    assert len(read_calls(call_log, "plan")) == 6
    a, b = _comparable(tmp_path / "single.db"), _comparable(tmp_path / "batched.db")
    assert [r["status"] for r in a].count("crash:SIGSEGV") == 3
    assert [r["status"] for r in a].count("bad_output") == 3
    assert a == b
    conn = sqlite3.connect(str(tmp_path / "batched.db"))
    walls = [w for w, in conn.execute("SELECT wall_s FROM runs")]
    conn.close()
    assert all(w is not None and w > 0 for w in walls)


def test_a_hanging_episode_in_a_batch_times_out_alone(tmp_path, fake_cli, call_log,
                                                      fake_behaviour):
    maps = {"maze": {"count": 1}}
    probe = sweep.Sweep(small_config(maps=maps))
    seed = probe.episode_seeds(probe.maps[0])[0]
    fake_behaviour({"hang": [seed]})
    cfg = small_config(maps=maps, combos=["jps+gcopter", "astar+gcopter"],
                       budgets={"episode_timeout_s": 1.0, "generate_timeout_s": 20.0,
                                "memory_mb": 1024})
    t0 = time.perf_counter()
    run(cfg, tmp_path / "r.db", fake_cli)
    # Killed 1 s after its last line (the batch's cap would be 2 s), then each alone: 1 + 2 s.
    assert time.perf_counter() - t0 < 10.0
    got = statuses(tmp_path / "r.db")
    assert [g[1] for g in got] == ["timeout", "timeout"]
    assert all(1.0 <= g[2] < 5.0 for g in got)


def test_batches_group_by_map_and_size():
    def task(map_id, fe):
        return {"cli": "q", "map": {"id": map_id, "file": f"m{map_id}.pcd", "origin": [0, 0, 0],
                                    "size": [1, 1, 1], "start": [0, 0, 0], "goal": [1, 1, 1]},
                "frontend": fe, "fly": True, "cache_dir": "c", "timeout_s": 5.0}
    tasks = [task(1, "a"), task(2, "a"), task(1, "b"), task(1, "c"), task(2, "b")]
    got = [[(t["map"]["id"], t["frontend"]) for t in b] for b in runner.make_batches(tasks, 2)]
    assert got == [[(1, "a"), (1, "b")], [(1, "c")], [(2, "a"), (2, "b")]]
    assert [len(b) for b in runner.make_batches(tasks, 1)] == [1] * 5
