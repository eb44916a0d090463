"""Results in other tools (issue 16): OMPL's own benchmark reader (the `ompl` wheel from PyPI in
a virtual environment under the build folder), rosbag, and pandas with the CSV schema."""
import json
import os
import sqlite3
import subprocess
import sys

import pytest

from conftest import REPO
from quadplan_py import db, report
from test_report import RUNS, make_db

BUILD = os.environ.get("QUADPLAN_BUILD_DIR") or os.path.join(REPO, "build")
CLI = os.path.join(BUILD, "devel", "lib", "quadplan", "quadplan_cli")
SWEEP = os.path.join(REPO, "test", "data", "sweep_tiny.yaml")
OMPL_WHEEL = "ompl==2.0.1"
needs_cli = pytest.mark.skipif(not os.path.exists(CLI), reason="quadplan_cli not built")


# --------------------------------------------------------------------------------------------
# CSV + schema, read by pandas.


def test_csv_schema_gives_pandas_dtypes_and_units(tmp_path):
    pd = pytest.importorskip("pandas")
    make_db(tmp_path / "h.db")
    out = tmp_path / "runs.csv"
    assert report.main([str(tmp_path / "h.db"), "--csv", str(out)]) == 0
    with open(tmp_path / "runs.schema.json") as f:
        schema = json.load(f)
    fields = {f["name"]: f for f in schema["fields"]}
    header = list(pd.read_csv(out, nrows=0).columns)
    assert header == [f["name"] for f in schema["fields"]]  # every column, in order
    assert all(set(f) == {"name", "type", "unit", "description"} and f["description"]
               for f in schema["fields"])
    assert fields["frontend_ms"]["unit"] == "ms" and fields["traj_duration"]["unit"] == "s"
    assert fields["energy_rpm3"]["unit"] == "RPM^3" and fields["peak_rss_kb"]["unit"] == "KiB"
    # pandas from the schema alone (type names -> nullable dtypes).
    to_pandas = {"string": "string", "integer": "Int64", "number": "float64",
                 "boolean": "boolean"}
    dtypes = {f["name"]: to_pandas[f["type"]] for f in schema["fields"]}
    assert dtypes == report.pandas_dtypes(schema)
    df = pd.read_csv(out, dtype=dtypes, keep_default_na=False, na_values=schema["missingValues"])
    assert len(df) == len(RUNS)
    assert str(df["map_seed"].dtype) == "Int64" and str(df["seed"].dtype) == "Int64"
    assert str(df["frontend_ms"].dtype) == "float64"
    assert str(df["collision"].dtype) == "boolean"
    assert str(df["status"].dtype) == "string" and str(df["failed_stage"].dtype) == "string"
    crash = df[df["status"] == "crash:SIGSEGV"].iloc[0]
    assert pd.isna(crash["frontend_ms"]) and pd.isna(crash["collision"])
    ok = df[(df["status"] == "success") & (df["backend"] == "gcopter")]
    assert ok["collision"].eq(False).all() and ok["energy_rpm3"].min() == pytest.approx(6e10)
    assert sorted(df["map_seed"].unique().tolist()) == [11, 12, 13, 21]


# --------------------------------------------------------------------------------------------
# OMPL log names and types (our side of the contract; OMPL's reader below).


def test_ompl_log_planner_statistics_are_prefixed_and_unique(tmp_path):
    make_db(tmp_path / "h.db")
    conn = sqlite3.connect(tmp_path / "h.db")
    # A front-end statistic named like OMPL's own columns (the issue: JPS reports `time`).
    conn.execute("""UPDATE runs SET stats = '{"frontend": {"time": 0.01, "memory": 3,
                    "Solved": 1, "id": 2, "1st-iter": 0.5}}'""")
    conn.commit()
    conn.close()
    assert report.main([str(tmp_path / "h.db"), "--ompl-log", str(tmp_path / "ompl")]) == 0
    with open(tmp_path / "ompl" / "maze_11.log") as f:
        lines = f.read().split("\n")
    i = lines.index("jps")
    nprops = int(lines[i + 2].split()[0])
    props = [lines[i + 3 + k].rsplit(" ", 1) for k in range(nprops)]
    cols = [name.replace(" ", "_") for name, _ in props]
    assert len(cols) == len(set(cols))
    assert {"time", "memory", "solved", "frontend_time", "frontend_memory", "frontend_solved",
            "frontend_id", "frontend_n1st_iter"} <= set(cols)
    assert all(c.replace("_", "").isalnum() and not c[0].isdigit() for c in cols)
    assert not {"id", "experimentid", "plannerid"} & set(cols)
    assert {t for _, t in props} <= {"REAL", "INTEGER", "BOOLEAN", "ENUM"}
    types = dict(props)
    assert types["frontend memory"] == "INTEGER" and types["frontend time"] == "REAL"


def test_ompl_log_names_span_experiments(tmp_path):
    """Two experiments with the same map: one log each, not one overwriting the other."""
    path = tmp_path / "two.db"
    make_db(path)
    conn = db.connect(str(path))
    e2 = db.get_or_create_experiment(conn, "key2", "second", "", "/nonexistent", "fake")
    m = db.upsert_map(conn, e2, {"map_type": "maze", "map_index": 0, "map_seed": 11,
                                 "status": "ok", "start": [0, 0, 1], "goal": [1, 1, 1],
                                 "origin": [-10, -5, 0], "size": [20, 10, 5]})
    db.insert_run(conn, e2, m, {"frontend": "jps", "backend": "none", "seed": 1,
                                "status": "success", "frontend_status": "success"})
    conn.close()
    assert report.main([str(path), "--ompl-log", str(tmp_path / "ompl")]) == 0
    files = sorted(os.listdir(tmp_path / "ompl"))
    assert len(files) == 5 and "e2_maze_11.log" in files and "e1_maze_11.log" in files


# --------------------------------------------------------------------------------------------
# export-bag helpers without ROS.


def test_polytope_edges_of_a_box():
    from quadplan_py import export_bag

    A = [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]
    b = [1, 1, 2, 2, 3, 3]
    edges = export_bag.polytope_edges(A, b)
    assert len(edges) == 12
    lengths = sorted(round(float(((p - q) ** 2).sum() ** 0.5), 9) for p, q in edges)
    assert lengths == [2.0] * 4 + [4.0] * 4 + [6.0] * 4
    # A redundant face adds no vertex and no edge.
    assert len(export_bag.polytope_edges(A + [[1, 1, 0]], b + [10])) == 12


def test_read_pcd_ascii_and_binary(tmp_path):
    import numpy as np

    from quadplan_py import export_bag

    pts = np.array([[0.5, -1.25, 2.0], [3.0, 4.0, -5.5]])
    head = ("VERSION .7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
            "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n")
    (tmp_path / "a.pcd").write_text(head + "DATA ascii\n" +
                                    "".join(f"{x} {y} {z} 7\n" for x, y, z in pts))
    body = np.hstack([pts, np.full((2, 1), 7.0)]).astype("<f4").tobytes()
    (tmp_path / "b.pcd").write_bytes((head + "DATA binary\n").encode() + body)
    for name in ("a.pcd", "b.pcd"):
        assert export_bag.read_pcd(str(tmp_path / name)).tolist() == pts.tolist()
    (tmp_path / "c.pcd").write_bytes((head + "DATA binary\n").encode() + body[:20])
    with pytest.raises(export_bag.ExportError, match="shorter"):
        export_bag.read_pcd(str(tmp_path / "c.pcd"))


# --------------------------------------------------------------------------------------------
# The real CLI: a tiny sweep, its OMPL logs in OMPL's reader, a run as a rosbag.


def ompl_reader_python():
    """Python of BUILD/venv-ompl with the `ompl` wheel (installed once, then reused)."""
    venv = os.path.join(BUILD, "venv-ompl")
    py = os.path.join(venv, "bin", "python")
    stamp = os.path.join(venv, ".installed-" + OMPL_WHEEL.replace("==", "-"))
    if os.path.exists(py) and os.path.exists(stamp):
        return py
    if not os.path.exists(py):
        # No --system-site-packages: the reader needs only the standard library, and a plain
        # venv is what a user of the wheel has.
        r = subprocess.run(["/usr/bin/python3", "-m", "venv", venv], capture_output=True,
                           text=True, timeout=120)
        if r.returncode != 0:
            pytest.fail(f"python3 -m venv {venv} failed (Debian package python3-venv?): "
                        f"{r.stderr.strip()[-400:]}")
    try:
        r = subprocess.run([py, "-m", "pip", "install", "--disable-pip-version-check",
                            "--no-input", "--timeout", "30", "--retries", "2", OMPL_WHEEL],
                           capture_output=True, text=True, timeout=300)
    except subprocess.TimeoutExpired:
        pytest.fail(f"pip install {OMPL_WHEEL} into {venv} took more than 300 s")
    if r.returncode != 0:
        pytest.fail(f"pip install {OMPL_WHEEL} into {venv} failed (exit {r.returncode}): "
                    f"{(r.stderr or r.stdout).strip()[-600:]}")
    with open(stamp, "w") as f:
        f.write(OMPL_WHEEL + "\n")
    return py


@pytest.fixture(scope="module")
def tiny_db(tmp_path_factory):
    import yaml

    d = tmp_path_factory.mktemp("tiny")
    with open(SWEEP) as f:
        cfg = yaml.safe_load(f)
    # Stage budgets no loaded CI machine reaches (JPS takes ~0.2 s on the maze, the default
    # budget): the outcome is then a function of the seed, as export-bag's re-plan needs.
    cfg["planner_config"] = {"pipeline": {"frontend_timeout": 10.0, "corridor_timeout": 10.0,
                                          "backend_timeout": 30.0}}
    with open(d / "sweep.yaml", "w") as f:
        yaml.safe_dump(cfg, f)
    out = d / "tiny.db"
    r = subprocess.run(["/usr/bin/python3", os.path.join(REPO, "scripts", "quadplan_bench.py"),
                        "--config", str(d / "sweep.yaml"), "--out", str(out), "--cli", CLI,
                        "--no-progress"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return out


@needs_cli
def test_ompl_logs_load_in_ompls_own_reader(tiny_db, tmp_path):
    py = ompl_reader_python()
    logs = tmp_path / "logs"
    assert report.main([str(tiny_db), "--ompl-log", str(logs)]) == 0
    files = sorted(str(logs / f) for f in os.listdir(logs))
    arena = tmp_path / "arena.db"
    r = subprocess.run([py, "-m", "ompl.ompl_benchmark_statistics", *files, "-d", str(arena)],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stdout[-1000:] + r.stderr[-2000:]
    conn = db.open_readonly(str(tiny_db))
    runs, maps = db.load_runs(conn), db.load_maps(conn)
    conn.close()
    a = sqlite3.connect(arena)
    # One experiment per map, named after it.
    names = sorted(n for (n,) in a.execute("SELECT name FROM experiments"))
    assert names == sorted(f"{m['map_type']}_{m['map_seed']}" for m in maps)
    assert len(names) == len(files) == 2
    # Runs and solved counts per planner equal ours (front-end success per map and seed).
    got = {n: (k, s) for n, k, s in a.execute(
        "SELECT p.name, COUNT(*), SUM(r.solved) FROM runs r JOIN plannerConfigs p "
        "ON p.id = r.plannerid GROUP BY p.name")}
    want = {}
    for f in {r["frontend"] for r in runs}:
        episodes = {(r["map_id"], r["seed"]): r["frontend_status"] == "success"
                    for r in runs if r["frontend"] == f}
        want[f] = (len(episodes), sum(episodes.values()))
    assert got == want and want["jps"] == (2, 2)
    # The back-end's total success per planner too, and the prefixed planner statistics.
    (gsolved,) = a.execute("SELECT SUM(gcopter_solved) FROM runs").fetchone()
    assert gsolved == sum(r["status"] == "success" for r in runs if r["backend"] == "gcopter")
    cols = {c[1]: c[2] for c in a.execute("PRAGMA table_info(runs)")}
    assert cols["time"] == "REAL" and cols["solved"] == "BOOLEAN"
    assert cols["frontend_status"] == "ENUM"
    assert any(c.startswith("frontend_") and c != "frontend_status" for c in cols)
    enum = [d for (d,) in a.execute(
        "SELECT description FROM enums WHERE name = 'frontend_status' ORDER BY value")]
    assert "success" in enum
    # Planner Arena's views exist (the reader computes them after loading).
    (nviews,) = a.execute("SELECT COUNT(*) FROM sqlite_master WHERE type = 'view'").fetchone()
    assert nviews == 2
    a.close()


def _run_id(db_path, frontend, backend, map_type):
    c = sqlite3.connect(db_path)
    (rid,) = c.execute("SELECT r.id FROM runs r JOIN maps m ON m.id = r.map_id WHERE "
                       "r.frontend = ? AND r.backend = ? AND m.map_type = ?",
                       (frontend, backend, map_type)).fetchone()
    c.close()
    return rid


def _stored_trajectory(db_path, rid):
    c = sqlite3.connect(db_path)
    (t,) = c.execute("SELECT trajectory FROM trajectories WHERE run_id = ?", (rid,)).fetchone()
    (flight_time,) = c.execute("SELECT flight_duration FROM runs WHERE id = ?", (rid,)).fetchone()
    c.close()
    return json.loads(t), flight_time


def _bag_info(path):
    r = subprocess.run(["rosbag", "info", "--yaml", str(path)], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    import yaml

    doc = yaml.safe_load(r.stdout)
    return {t["topic"]: (t["type"], t["messages"]) for t in doc["topics"]}, doc


@needs_cli
def test_export_bag_topics_and_trajectory(tiny_db, tmp_path):
    pytest.importorskip("rosbag")
    from quadplan_py import export_bag

    rid = _run_id(tiny_db, "jps", "gcopter", "maze")
    out = tmp_path / "run.bag"
    r = subprocess.run([os.path.join(REPO, "scripts", "quadplan"), "export-bag", str(tiny_db),
                        "--run", str(rid), str(out)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout[-1000:] + r.stderr[-2000:]
    assert "plan stored, flight re-flown" in r.stdout
    topics, info = _bag_info(out)
    traj, _ = _stored_trajectory(tiny_db, rid)
    n = len(traj["samples"])
    assert n > 10
    assert topics["/map/cloud"] == ("sensor_msgs/PointCloud2", 1)
    assert topics["/planning/path"] == ("nav_msgs/Path", 1)
    assert topics["/planning/planned_path"] == ("quadplan/PlannedPath", 1)
    assert topics["/planning/corridor"] == ("visualization_msgs/MarkerArray", 1)
    assert topics["/planning/trajectory"] == ("nav_msgs/Path", 1)
    assert topics["/planning/reference"] == ("nav_msgs/Odometry", n)
    assert topics["/planning/reference_accel"] == ("geometry_msgs/AccelStamped", n)
    # The flight trace at 100 Hz over the whole flight (the trajectory, then the hover).
    k = topics["/quadrotor/odom"][1]
    assert topics["/quadrotor/odom"][0] == "nav_msgs/Odometry"
    assert info["duration"] > traj["duration"]
    assert abs(k - (100 * info["duration"] + 1)) <= 1
    assert topics["/quadrotor/rotor_speeds"] == ("quadplan/RotorSpeeds", k)
    assert topics["/tf"] == ("tf2_msgs/TFMessage", k)
    assert topics["/clock"][0] == "rosgraph_msgs/Clock" and topics["/clock"][1] >= k
    # A reader gets the stored trajectory back: same samples.
    back = export_bag.read_trajectory(str(out))
    assert len(back) == n
    for a, b in zip(back, traj["samples"]):
        assert a[0] == pytest.approx(b[0], abs=1e-8)
        assert a[1:] == b[1:]
    import rosbag

    with rosbag.Bag(str(out)) as bag:
        _, cloud, _ = next(bag.read_messages(topics=["/map/cloud"]))
        _, corr, _ = next(bag.read_messages(topics=["/planning/corridor"]))
        _, rpm, _ = next(bag.read_messages(topics=["/quadrotor/rotor_speeds"]))
        conns = {c.topic: c for c in bag._get_connections()}
    assert cloud.width > 100 and cloud.point_step == 12
    assert len(corr.markers) > 1 and all(len(m.points) >= 24 for m in corr.markers[1:])
    assert len(rpm.rpm) == 4 and min(rpm.rpm) > 1000  # hovering at the start
    assert conns["/map/cloud"].header.get("latching") in ("1", b"1")


@needs_cli
def test_export_bag_replans_without_stored_trajectories(tiny_db, tmp_path):
    """No trajectories row: the re-plan (same config, map, seed) gives the same samples; and
    --no-flight writes no flight topics."""
    pytest.importorskip("rosbag")
    import shutil

    from quadplan_py import export_bag

    rid = _run_id(tiny_db, "jps", "gcopter", "obstacles")
    traj, _ = _stored_trajectory(tiny_db, rid)
    copy = tmp_path / "nostore.db"
    shutil.copy(tiny_db, copy)
    c = sqlite3.connect(copy)
    c.execute("DELETE FROM trajectories")
    c.commit()
    c.close()
    env = dict(os.environ, QUADPLAN_CLI=CLI)
    for args, flight in (([], True), (["--no-flight"], False)):
        out = tmp_path / f"r{len(args)}.bag"
        r = subprocess.run(["/usr/bin/python3", os.path.join(REPO, "scripts",
                                                             "quadplan_export_bag.py"),
                            str(copy), "--run", str(rid), str(out), *args],
                           capture_output=True, text=True, timeout=600, env=env)
        assert r.returncode == 0, r.stderr
        assert "plan re-planned" in r.stdout
        topics, _ = _bag_info(out)
        assert ("/quadrotor/odom" in topics) == flight and ("/tf" in topics) == flight
        back = export_bag.read_trajectory(str(out))
        assert [b[1:] for b in back] == [s[1:] for s in traj["samples"]]


@needs_cli
def test_export_bag_errors(tiny_db, tmp_path):
    r = subprocess.run(["/usr/bin/python3", os.path.join(REPO, "scripts",
                                                         "quadplan_export_bag.py"),
                        str(tiny_db), "--run", "999999", str(tmp_path / "x.bag")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.startswith("quadplan: error:")
    assert len(r.stderr.strip().splitlines()) == 1 and "999999" in r.stderr
    assert not (tmp_path / "x.bag").exists()


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
