"""Report tables on a hand-made database, CSV and OMPL exports, GMM determinism."""
import csv
import json
import os

import numpy as np
import pytest

from quadplan_py import db, report

# The columns the issue requires at the start of every CSV row, in this order.
REQUIRED_CSV = ["map_type", "map_seed", "density", "clutter", "structure", "start", "goal",
                "frontend", "backend", "seed", "status", "failed_stage", "frontend_ms",
                "corridor_ms", "backend_ms", "traj_duration", "jerk_integral",
                "tracking_error_mean", "energy_rpm3", "collision"]


def ok(fe_ms, total, traj, jerk, track, energy):
    return {"status": "success", "failed_stage": "", "frontend_status": "success",
            "backend_status": "success", "frontend_ms": fe_ms, "total_ms": total,
            "traj_duration": traj, "jerk_integral": jerk, "tracking_error_mean": track,
            "energy_rpm3": energy, "collision": 0, "wall_s": 0.5}


def be_fail(fe_ms):
    return {"status": "backend:not_converged", "failed_stage": "backend",
            "frontend_status": "success", "backend_status": "not_converged",
            "frontend_ms": fe_ms, "total_ms": fe_ms + 5, "wall_s": 0.5}


FE_FAIL = {"status": "frontend:no_solution", "failed_stage": "frontend",
           "frontend_status": "no_solution", "frontend_ms": 200.0, "wall_s": 0.5}
FE_ONLY = {"status": "success", "failed_stage": "", "frontend_status": "success",
           "frontend_ms": 30.0, "wall_s": 0.5}

# (map, frontend, backend) -> run fields. Maps A, B, D: maze; C: obstacles.
RUNS = {
    ("A", "jps", "gcopter"): ok(10.0, 100.0, 8.0, 4.0, 0.02, 6e10),
    ("A", "jps", "altro"): be_fail(20.0),
    ("A", "jps", "none"): FE_ONLY,
    ("B", "jps", "gcopter"): FE_FAIL,
    ("B", "jps", "altro"): FE_FAIL,
    ("B", "jps", "none"): FE_FAIL,
    ("A", "rrt_star", "gcopter"): ok(50.0, 200.0, 8.0, 5.0, 0.03, 7e10),
    ("B", "rrt_star", "gcopter"): ok(70.0, 400.0, 9.0, 5.0, 0.03, 7e10),
    ("D", "rrt_star", "gcopter"): be_fail(60.0),
    ("C", "jps", "gcopter"): {"status": "crash:SIGSEGV", "failed_stage": "", "wall_s": 0.1},
    ("C", "jps", "altro"): ok(40.0, 50.0, 10.0, 3.0, 0.01, 1.2e11),
    ("C", "rrt_star", "gcopter"): {"status": "timeout", "failed_stage": "", "wall_s": 120.0},
}
MAPS = {"A": ("maze", 11, 0.30, 0.40, 0.5), "B": ("maze", 12, 0.25, 0.35, 0.6),
        "D": ("maze", 13, 0.20, 0.30, 0.7), "C": ("obstacles", 21, 0.05, 0.10, 0.2)}


def make_db(path, runs=RUNS, maps=MAPS):
    conn = db.connect(str(path))
    e = db.get_or_create_experiment(conn, "key", "handmade", "budgets: {episode_timeout_s: 60}\n",
                                    "/nonexistent", "fake")
    ids = {}
    for i, (name, (mt, seed, d, c, s)) in enumerate(maps.items()):
        ids[name] = db.upsert_map(conn, e, {
            "map_type": mt, "map_index": i, "map_seed": seed, "status": "ok", "density": d,
            "clutter": c, "structure": s, "start": [-9, -4, 1], "goal": [9, 4, 1],
            "origin": [-10, -5, 0], "size": [20, 10, 5], "file": f"/maps/{name}.pcd",
            "gen_wall_s": 0.05, "params": {"request": {"type": mt, "seed": seed}}})
    for (m, f, b), fields in runs.items():
        db.insert_run(conn, e, ids[m], {"frontend": f, "backend": b, "seed": 1,
                                        "stats": {"frontend": {"expansions": 7}}, **fields})
    conn.close()
    return ids


def test_table1_exact_percentages(tmp_path):
    make_db(tmp_path / "h.db")
    conn = db.open_readonly(str(tmp_path / "h.db"))
    runs = db.load_runs(conn)
    conn.close()
    t1 = report.table1(runs)
    assert list(t1) == ["maze", "obstacles"]  # paper order, real absent
    assert t1["maze"]["jps"]["fe"] == (3, 6)
    assert t1["maze"]["jps"]["total"] == {"gcopter": (1, 2), "altro": (0, 2)}
    assert t1["maze"]["rrt_star"]["fe"] == (3, 3)
    assert t1["maze"]["rrt_star"]["total"]["gcopter"] == (2, 3)
    assert t1["obstacles"]["jps"]["fe"] == (1, 2)  # the crash counts as a front-end failure
    assert t1["obstacles"]["jps"]["total"] == {"gcopter": (0, 1), "altro": (1, 1)}
    t2 = report.table2(runs)
    assert t2["jps"]["frontend_ms"] == (25.0, 4)  # over front-end successes, every back-end
    assert t2["jps"]["total_ms"] == {"gcopter": 100.0, "altro": 50.0}
    assert t2["rrt_star"]["total_ms"]["gcopter"] == 300.0
    assert t2["rrt_star"]["traj_duration"]["gcopter"] == 8.5
    assert t2["jps"]["tracking_error_cm"]["altro"] == pytest.approx(1.0)
    assert t2["jps"]["rpm3_e10"]["altro"] == pytest.approx(12.0)
    ranked = report.rank_combos([r for r in runs if r["map_type"] == "maze"])
    assert ranked[0][0] == ("rrt_star", "gcopter")


def test_report_files_and_numbers(tmp_path):
    make_db(tmp_path / "h.db")
    out = tmp_path / "rep"
    r = report.build_report(str(tmp_path / "h.db"), str(out))
    for name in ("report.md", "report.html", "fig4_ecs.png", "success_vs_ecs.png"):
        assert (out / name).stat().st_size > 0, name
    md = (out / "report.md").read_text()
    assert ("| Maze | JPS | 50.0% (3/6) | 100.0% | 50.0% (1/2) | 87.1% | 0.0% (0/2) | 75.2% |"
            in md)
    assert "| Maze | RRT* | 100.0% (3/3) | 99.8% | 66.7% (2/3) | 99.1% | – | 81.2% |" in md
    assert ("| Obstacle | JPS | 50.0% (1/2) | 100.0% | 0.0% (0/1) | 69.8% | 100.0% (1/1) | 89.5% |"
            in md)
    assert ("| JPS | 1 | 25.0 | 77 | 100 | 815 | 8.00 | 8.60 | 4.00 | 4.55 | 2.0 | 2.1 | 6.00 | "
            "7.79 |" in md)
    assert "| map type: Maze | RRT*+GCOPTER | 66.7% (2/3) |" in md
    assert "Not enough real maps" in md  # no real maps: message, no crash
    html = (out / "report.html").read_text()
    assert "data:image/png;base64," in html and "66.7% (2/3)" in html
    assert r["runs"] == len(RUNS)


def test_report_on_empty_and_real_only_databases(tmp_path):
    db.connect(str(tmp_path / "empty.db")).close()
    r = report.build_report(str(tmp_path / "empty.db"), str(tmp_path / "e"))
    assert r["runs"] == 0
    assert "No runs in this database" in (tmp_path / "e" / "report.md").read_text()
    rng = np.random.default_rng(3)
    maps, runs = {}, {}
    for i in range(8):
        flat = i < 4
        maps[f"R{i}"] = ("real", 100 + i, 0.07 + 0.002 * rng.random() if flat else 0.2 + 0.05 *
                         rng.random(), 0.04 + 0.002 * rng.random() if flat else 0.3 + 0.05 *
                         rng.random(), rng.random())
        runs[(f"R{i}", "jps", "gcopter")] = ok(10, 20, 8, 4, 0.02, 6e10) if flat else FE_FAIL
    make_db(tmp_path / "real.db", runs, maps)
    report.build_report(str(tmp_path / "real.db"), str(tmp_path / "r"))
    md = (tmp_path / "r" / "report.md").read_text()
    assert (tmp_path / "r" / "fig5_gmm.png").exists()
    assert "| 0 | 4 | 50.0% | 0.071 | 0.040 |" in md  # the flat cluster, all successful
    assert "100.0% (4/4) |" in md
    assert "| real-map ECS cluster 0 | JPS+GCOPTER | 100.0% (4/4) |" in md


def test_csv_columns_and_rows(tmp_path):
    make_db(tmp_path / "h.db")
    assert report.main([str(tmp_path / "h.db"), "--csv", str(tmp_path / "runs.csv")]) == 0
    with open(tmp_path / "runs.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0][:len(REQUIRED_CSV)] == REQUIRED_CSV
    assert len(rows) == 1 + len(RUNS)
    body = [dict(zip(rows[0], r)) for r in rows[1:]]
    crash = next(r for r in body if r["status"] == "crash:SIGSEGV")
    assert crash["map_type"] == "obstacles" and crash["frontend_ms"] == ""
    assert {r["start"] for r in body} == {"[-9, -4, 1]"}


def read_ompl_log(path):
    """A reader written from OMPL's documented log grammar (not OMPL's script)."""
    with open(path) as f:
        lines = f.read().split("\n")
    it = iter(lines)
    out = {"version": next(it)}
    assert next(it).split()[0] == "Experiment"
    out["name"] = lines[1].split()[-1]
    line = next(it)
    out["props"] = {}
    if line.split()[-2:] == ["experiment", "properties"]:
        for _ in range(int(line.split()[0])):
            lhs, val = next(it).split(" = ")
            name, typ = lhs.rsplit(" ", 1)
            assert typ in ("INTEGER", "REAL", "BOOLEAN")
            out["props"][name] = float(val)
        line = next(it)
    assert line.startswith("Running on ")
    assert next(it).startswith("Starting at ")
    for _ in range(2):  # setup, cpuinfo
        assert next(it) == "<<<|"
        while next(it) != "|>>>":
            pass
    assert next(it).endswith(" is the random seed")
    assert next(it).endswith(" seconds per run")
    assert next(it).endswith(" MB per run")
    assert next(it).endswith(" runs per planner")
    assert next(it).endswith(" seconds spent to collect the data")
    line = next(it)
    enums = {}
    assert line.split()[1] == "enum"
    for _ in range(int(line.split()[0])):
        e = next(it).split("|")
        enums[e[0]] = e[1:]
    out["enums"] = enums
    line = next(it)
    assert line.endswith(" planners")
    out["planners"] = {}
    for _ in range(int(line.split()[0])):
        name = next(it)
        ncommon = int(next(it).split()[0])
        common = dict(next(it).split(" = ") for _ in range(ncommon))
        nprops = int(next(it).split()[0])
        props = [next(it).rsplit(" ", 1) for _ in range(nprops)]
        nruns = int(next(it).split()[0])
        runs = []
        for _ in range(nruns):
            vals = next(it).split("; ")
            assert vals[-1] == ""  # every value is followed by "; "
            runs.append({p[0]: (v if v else None) for p, v in zip(props, vals[:-1])})
            assert len(vals) - 1 == nprops
        assert next(it) == "."
        out["planners"][name] = {"common": common, "props": dict(props), "runs": runs}
    return out


def test_ompl_log_parse_back(tmp_path):
    ids = make_db(tmp_path / "h.db")
    assert report.main([str(tmp_path / "h.db"), "--ompl-log", str(tmp_path / "ompl")]) == 0
    files = sorted(os.listdir(tmp_path / "ompl"))
    assert files == ["maze_11.log", "maze_12.log", "maze_13.log", "obstacles_21.log"]
    log = read_ompl_log(tmp_path / "ompl" / "maze_11.log")
    assert log["name"] == "maze_11"
    assert log["props"]["map_seed"] == 11 and log["props"]["density"] == 0.30
    assert set(log["planners"]) == {"jps", "rrt_star"}
    jps = log["planners"]["jps"]
    assert jps["props"]["time"] == "REAL" and jps["props"]["solved"] == "BOOLEAN"
    assert jps["props"]["solution length"] == "REAL"
    assert jps["props"]["frontend status"] == "ENUM"
    assert jps["props"]["frontend expansions"] == "INTEGER"
    (run,) = jps["runs"]
    assert run["solved"] == "1" and float(run["time"]) == pytest.approx(0.030)  # 'none' run
    assert run["gcopter solved"] == "1" and run["altro solved"] == "0"
    assert float(run["gcopter total time"]) == pytest.approx(0.1)
    assert log["enums"]["frontend_status"][int(run["frontend status"])] == "success"
    log = read_ompl_log(tmp_path / "ompl" / "obstacles_21.log")
    (run,) = log["planners"]["rrt_star"]["runs"]
    assert run["solved"] == "0" and run["time"] is None
    assert log["enums"]["frontend_status"][int(run["frontend status"])] == "none"
    assert ids  # maps were created


def test_gmm_is_deterministic_by_seed():
    rng = np.random.default_rng(0)
    X = np.vstack([rng.normal([0.07, 0.04, 0.3], 0.005, (20, 3)),
                   rng.normal([0.2, 0.3, 0.6], 0.03, (40, 3))])
    a = report.gmm_clusters(X, 2, seed=5)
    b = report.gmm_clusters(X, 2, seed=5)
    assert np.array_equal(a[0], b[0]) and np.allclose(a[1], b[1])
    # Clusters are ordered by mean density: the flat cluster is 0 whatever the seed.
    for seed in (0, 1, 2):
        labels = report.gmm_clusters(X, 2, seed=seed)[0]
        assert list(labels[:20]) == [0] * 20 and list(labels[20:]) == [1] * 40
    assert report.gmm_clusters(X[:1], 2) is None
    assert report.gmm_clusters(np.repeat(X[:1], 5, axis=0), 2) is None


def test_report_cli_errors(tmp_path, capsys):
    assert report.main([str(tmp_path / "missing.db"), "--out", str(tmp_path / "x")]) == 2
    assert "no such results database" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        report.main([str(tmp_path / "missing.db")])  # nothing to do


def test_verdict_line_counts_check_verify_disagreements():
    runs = [{"status": "success", "validation_status": "success", "verify_status": "success",
             "verdicts_disagree": 0},
            {"status": "verify:validation_failed", "validation_status": "success",
             "verify_status": "validation_failed", "verdicts_disagree": 1},
            {"status": "validation:validation_failed", "validation_status": "validation_failed",
             "verify_status": "success", "verdicts_disagree": 1},
            {"status": "flight:crashed", "validation_status": "success",
             "verify_status": "success", "verdicts_disagree": 0},
            {"status": "frontend:no_solution", "verdicts_disagree": None}]
    line = report.verdict_line(runs)
    assert "2 disagreement(s) in 4 run(s)" in line
    assert "1 passed by the check only, 1 by verify only" in line
    assert "missed the goal: 1" in line


def test_node_graph_table_medians_and_absence():
    def run(fe_ms, fe_lat, be_ms, be_lat):
        return {"frontend_ms": fe_ms, "backend_ms": be_ms, "stats": json.dumps({
            "frontend": {"latency": fe_lat, "node_overhead": fe_lat - fe_ms / 1e3},
            "backend": {"latency": be_lat, "node_overhead": be_lat - be_ms / 1e3}})}

    runs = [run(10.0, 0.012, 5.0, 0.006), run(20.0, 0.023, 7.0, 0.010),
            run(30.0, 0.031, 9.0, 0.012), {"frontend_ms": 3.0, "stats": "{}"}]
    t = report.node_graph_table(runs)
    rows = {r[0]: r for r in t.rows}
    assert set(rows) == {"frontend", "backend"}  # no corridor latency recorded
    assert rows["frontend"][1] == 3
    assert rows["frontend"][2:5] == ["20.0", "23.0", "2.0"]  # compute, latency, overhead
    assert rows["backend"][2:5] == ["7.0", "10.0", "3.0"]
    assert report.node_graph_table([{"frontend_ms": 3.0, "stats": None}]) is None
