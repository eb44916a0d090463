"""Results database: schema, unique keys, inserts."""
import sqlite3
import time

import pytest

from quadplan_py import db


def test_schema_creation(tmp_path):
    path = tmp_path / "r.db"
    conn = db.connect(str(path))
    tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert {"meta", "experiments", "maps", "runs", "trajectories"} <= tables
    indexes = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='index'")}
    assert {"runs_combo", "runs_status", "runs_map", "maps_type"} <= indexes
    cols = {r[1] for r in conn.execute("PRAGMA table_info(runs)")}
    for c in ["frontend", "backend", "seed", "status", "failed_stage", "frontend_status",
              "corridor_status", "backend_status", "validation_status", "flight_status",
              "frontend_ms", "corridor_ms", "backend_ms", "total_ms", "traj_duration",
              "jerk_integral", "path_length", "num_polytopes", "tracking_error_mean",
              "tracking_error_max", "energy_rpm3", "collision", "crashed", "reached_goal",
              "distance_to_goal", "stats", "params", "message", "wall_s", "peak_rss_kb", "mode",
              "worker", "verify_status", "verify_ms", "verdicts_disagree", "min_clearance",
              "energy_wh", "flight_profile"]:
        assert c in cols, c
    assert set(db.RUN_COLUMNS) <= cols
    assert set(db.MAP_COLUMNS) <= {r[1] for r in conn.execute("PRAGMA table_info(maps)")}
    ecols = {r[1] for r in conn.execute("PRAGMA table_info(experiments)")}
    assert {"id", "name", "created", "config", "git_revision", "hostname", "cpu", "cores",
            "cli", "key"} <= ecols
    assert conn.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()[0] == str(db.SCHEMA_VERSION)
    conn.close()
    # Re-opening keeps everything (idempotent schema).
    db.connect(str(path)).close()


def _map(seed=5):
    return {"map_type": "maze", "map_index": 0, "map_seed": seed, "status": "ok",
            "density": 0.1, "clutter": 0.2, "structure": 0.3, "start": [0, 0, 1],
            "goal": [1, 1, 1], "origin": [-10, -5, 0], "size": [20, 10, 5]}


def test_unique_keys_and_resume_set(tmp_path):
    conn = db.connect(str(tmp_path / "r.db"))
    e1 = db.get_or_create_experiment(conn, "k1", "a", "x: 1", "/nonexistent", "cli")
    assert db.get_or_create_experiment(conn, "k1", "other", "", "/", "cli") == e1
    e2 = db.get_or_create_experiment(conn, "k2", "b", "", "/", "cli")
    assert e2 != e1
    m1 = db.upsert_map(conn, e1, _map())
    assert db.upsert_map(conn, e1, {**_map(), "density": 0.5}) == m1  # same key, updated
    assert db.get_map(conn, e1, "maze", 5)["density"] == 0.5
    rec = {"frontend": "jps", "backend": "gcopter", "seed": 3, "status": "success",
           "collision": False, "stats": {"frontend": {"expansions": 3}}}
    db.insert_run(conn, e1, m1, rec)
    db.insert_run(conn, e1, m1, {**rec, "status": "timeout"})  # replaces, never duplicates
    assert tuple(conn.execute("SELECT COUNT(*), MAX(status) FROM runs").fetchone()) == (
        1, "timeout")
    assert db.completed_runs(conn, e1) == {(m1, "jps", "gcopter", 3)}
    assert db.completed_runs(conn, e2) == set()
    with pytest.raises(sqlite3.IntegrityError):
        conn.execute("INSERT INTO runs (experiment_id, map_id, frontend, backend, seed, status)"
                     " VALUES (?, ?, 'jps', 'gcopter', 3, 'x')", (e1, m1))
    assert db.delete_runs_with_status(conn, e1, ["time"]) == 1
    runs = db.load_runs(conn)
    assert runs == []
    conn.close()


def test_load_runs_joins_maps(tmp_path):
    conn = db.connect(str(tmp_path / "r.db"))
    e = db.get_or_create_experiment(conn, "k", "n", "", "/", "cli")
    m = db.upsert_map(conn, e, _map())
    db.insert_run(conn, e, m, {"frontend": "jps", "backend": "gcopter", "seed": 1,
                               "status": "success", "collision": True})
    (r,) = db.load_runs(conn)
    assert r["map_type"] == "maze" and r["start"] == [0, 0, 1] and r["collision"] == 1
    assert r["experiment"] == "n"
    conn.close()


def test_v1_database_is_migrated_and_crashed_successes_corrected(tmp_path):
    # A v1 database (no verify columns) that stored crashed / goal-missing flights as success.
    path = str(tmp_path / "v1.db")
    v1 = sqlite3.connect(path)
    v1.executescript(db.SCHEMA.replace("  verify_status       TEXT,", "")
                     .replace("  verify_ms           REAL,\n", "")
                     .replace("  verdicts_disagree   INTEGER,", "")
                     .replace("  min_clearance       REAL,", ""))
    v1.execute("INSERT INTO meta VALUES ('schema_version', '1')")
    v1.execute("INSERT INTO experiments (id, key, name, created) VALUES (1, 'k', 'n', 'now')")
    v1.execute("INSERT INTO maps (id, experiment_id, map_type, map_index, map_seed, status)"
               " VALUES (1, 1, 'maze', 0, 5, 'ok')")
    for seed, crashed, reached in ((1, 1, 0), (2, 0, 0), (3, 0, 1), (4, None, None)):
        v1.execute("INSERT INTO runs (experiment_id, map_id, frontend, backend, seed, status,"
                   " crashed, reached_goal) VALUES (1, 1, 'jps', 'none', ?, 'success', ?, ?)",
                   (seed, crashed, reached))
    v1.commit()
    assert "verify_status" not in {r[1] for r in v1.execute("PRAGMA table_info(runs)")}
    v1.close()
    conn = db.connect(path)
    assert set(db.RUN_COLUMNS) <= {r[1] for r in conn.execute("PRAGMA table_info(runs)")}
    got = dict(conn.execute("SELECT seed, status FROM runs").fetchall())
    assert got == {1: "flight:crashed", 2: "flight:goal_not_reached", 3: "success",
                   4: "success"}
    assert conn.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()[0] == \
        str(db.SCHEMA_VERSION)
    conn.close()


def test_v2_database_without_flight_columns_gets_them(tmp_path):
    # A v2 database written before energy_wh / flight_profile existed: opened, the columns are
    # added (NULL for the old rows) and new runs store them.
    path = str(tmp_path / "old_v2.db")
    old = sqlite3.connect(path)
    old.executescript(db.SCHEMA.replace("  energy_wh           REAL,", "")
                      .replace("  flight_profile      TEXT,", ""))
    old.execute("INSERT INTO meta VALUES ('schema_version', '2')")
    old.commit()
    assert "energy_wh" not in {r[1] for r in old.execute("PRAGMA table_info(runs)")}
    old.close()
    conn = db.connect(path)
    assert {"energy_wh", "flight_profile"} <= {r[1] for r in
                                               conn.execute("PRAGMA table_info(runs)")}
    conn.close()


def _open_at(path, start):
    while time.time() < start:
        pass
    try:
        db.connect(path).close()
        return ""
    except db.BadDatabase as e:
        return str(e)


def test_clients_starting_together_on_a_new_database_all_open_it(tmp_path):
    # Two sweep clients on one new file both read, then both tried to write the schema, and
    # SQLite answered one "database is locked" at once (4 processes x 30: 14 failures before).
    import multiprocessing

    ctx = multiprocessing.get_context("forkserver")
    with ctx.Pool(4) as pool:
        for k in range(8):
            path = str(tmp_path / f"r{k}.db")
            start = time.time() + 0.3
            errors = [e for e in pool.starmap(_open_at, [(path, start)] * 4) if e]
            assert not errors, errors
