"""SQLite results database: experiments, maps, runs (schema in docs/benchmark.md).

Each sweep client writes its own results; readers (reports) may run at the same time (WAL).
Resume works through the UNIQUE keys: an experiment is identified by its `key` (a hash of
the scientific part of the sweep config), a map by (experiment, type, seed), a run by
(experiment, map, front-end, back-end, seed).

Several sweep clients on one database share the work through `claims`: a client claims an
episode in a write transaction before running it (refused when the run exists or another live
client holds the claim) and the claim is dropped in the transaction that stores the run. A
claim is live while its owner refreshes its heartbeat (a thread, every HEARTBEAT_S) and, on
this host, while its pid exists; a killed client's claims are therefore taken over at once on
the same host and after STALE_S from another host.
"""

import datetime
import json
import os
import platform
import socket
import sqlite3
import subprocess
import threading
import time
import uuid

SCHEMA_VERSION = 2

# Stages reported by the CLI, in pipeline order.
STAGES = ["frontend", "corridor", "backend", "validation", "verify", "flight"]

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
  key   TEXT PRIMARY KEY,
  value TEXT
);
CREATE TABLE IF NOT EXISTS experiments (
  id           INTEGER PRIMARY KEY,
  key          TEXT NOT NULL UNIQUE,   -- sha1 of the canonical scientific config
  name         TEXT,
  created      TEXT,                   -- ISO 8601, UTC
  config       TEXT,                   -- the sweep config as YAML
  git_revision TEXT,                   -- HEAD (+ '-dirty')
  hostname     TEXT,
  cpu          TEXT,
  cores        INTEGER,
  cli          TEXT                    -- path of the episode executable
);
CREATE TABLE IF NOT EXISTS maps (
  id                INTEGER PRIMARY KEY,
  experiment_id     INTEGER NOT NULL REFERENCES experiments(id) ON DELETE CASCADE,
  map_type          TEXT NOT NULL,     -- maze | obstacles | real | ...
  map_index         INTEGER,           -- position in the sweep
  map_seed          INTEGER NOT NULL,
  status            TEXT NOT NULL,     -- 'ok' or the generation failure
  message           TEXT,
  params            TEXT,              -- JSON: request (p, cloud, ...) + generator parameters
  density           REAL,
  clutter           REAL,              -- NULL when undefined (no free or no occupied voxel)
  structure         REAL,
  occupied          INTEGER,
  voxels            INTEGER,
  max_free_distance REAL,
  resolution        REAL,
  robot_radius      REAL,
  origin            TEXT,              -- JSON [x, y, z]
  size              TEXT,              -- JSON [sx, sy, sz]
  start             TEXT,              -- JSON [x, y, z]
  goal              TEXT,              -- JSON [x, y, z]
  file              TEXT,              -- PCD in the map cache
  points            INTEGER,
  attempts          INTEGER,
  gen_wall_s        REAL,
  info              TEXT,              -- JSON: generator info
  UNIQUE (experiment_id, map_type, map_seed)
);
CREATE INDEX IF NOT EXISTS maps_type ON maps (map_type);
CREATE TABLE IF NOT EXISTS runs (
  id                  INTEGER PRIMARY KEY,
  experiment_id       INTEGER NOT NULL REFERENCES experiments(id) ON DELETE CASCADE,
  map_id              INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  frontend            TEXT NOT NULL,
  backend             TEXT NOT NULL,
  seed                INTEGER NOT NULL,
  status              TEXT NOT NULL,   -- success | <stage>:<status> | crash:SIG.. | timeout
                                       -- | oom | bad_output | bad_input | error:exit<N>
  failed_stage        TEXT,            -- '' | frontend | corridor | backend | validation
                                       -- | verify | flight
  frontend_status     TEXT,
  corridor_status     TEXT,
  backend_status      TEXT,
  validation_status   TEXT,            -- the check (checkTrajectory on the collision grid)
  verify_status       TEXT,            -- the independent verdict (raw points, module verify)
  flight_status       TEXT,            -- success | crashed | goal_not_reached | <status>
  frontend_ms         REAL,
  corridor_ms         REAL,
  backend_ms          REAL,
  validation_ms       REAL,
  verify_ms           REAL,
  total_ms            REAL,            -- frontend_ms + corridor_ms + backend_ms
  traj_duration       REAL,            -- s
  jerk_integral       REAL,            -- m^2/s^5
  path_length         REAL,            -- m
  num_polytopes       INTEGER,
  distance_to_goal    REAL,            -- m
  max_speed           REAL,
  max_acc             REAL,
  tracking_error_mean REAL,            -- m
  tracking_error_max  REAL,            -- m
  energy_rpm3         REAL,            -- mean RPM^3 over rotors and time
  energy_wh           REAL,            -- Wh, electrical energy over the trajectory
  flight_profile      TEXT,            -- disturbance profile flown (ideal | mocap)
  flight_duration     REAL,            -- s
  collision           INTEGER,         -- 0/1
  crashed             INTEGER,         -- 0/1
  reached_goal        INTEGER,         -- 0/1
  verdicts_disagree   INTEGER,         -- 0/1: check and verify both ran and disagreed
  min_clearance       REAL,            -- m, verify's bound from the raw points
  stats               TEXT,            -- JSON {stage: planner statistics}
  params              TEXT,            -- JSON: the --config passed to the planners
  message             TEXT,
  exit_code           INTEGER,
  wall_s              REAL,            -- wall time of the episode subprocess
  peak_rss_kb         INTEGER,
  mode                TEXT,            -- 'batch' | 'ros'
  worker              TEXT,            -- host (and worker) that ran the episode
  created             TEXT,
  UNIQUE (experiment_id, map_id, frontend, backend, seed)
);
CREATE INDEX IF NOT EXISTS runs_combo ON runs (frontend, backend);
CREATE INDEX IF NOT EXISTS runs_status ON runs (status);
CREATE INDEX IF NOT EXISTS runs_map ON runs (map_id);
CREATE TABLE IF NOT EXISTS claims (
  experiment_id INTEGER NOT NULL REFERENCES experiments(id) ON DELETE CASCADE,
  map_id        INTEGER NOT NULL REFERENCES maps(id) ON DELETE CASCADE,
  frontend      TEXT NOT NULL,
  backend       TEXT NOT NULL,
  seed          INTEGER NOT NULL,
  owner         TEXT NOT NULL,         -- hostname:pid:token of the sweep client
  hostname      TEXT,
  pid           INTEGER,
  claimed       REAL,                  -- unix time
  heartbeat     REAL,                  -- unix time, refreshed while the owner lives
  PRIMARY KEY (experiment_id, map_id, frontend, backend, seed)
);
CREATE INDEX IF NOT EXISTS claims_owner ON claims (owner);
CREATE TABLE IF NOT EXISTS trajectories (
  run_id     INTEGER PRIMARY KEY REFERENCES runs(id) ON DELETE CASCADE,
  path       TEXT,                     -- JSON [[x, y, z], ...]
  corridor   TEXT,                     -- JSON as printed by the CLI
  trajectory TEXT                      -- JSON as printed by the CLI
);
"""

MAP_COLUMNS = [
    "experiment_id", "map_type", "map_index", "map_seed", "status", "message", "params",
    "density", "clutter", "structure", "occupied", "voxels", "max_free_distance",
    "resolution", "robot_radius", "origin", "size", "start", "goal", "file", "points",
    "attempts", "gen_wall_s", "info",
]

RUN_COLUMNS = [
    "experiment_id", "map_id", "frontend", "backend", "seed", "status", "failed_stage",
    "frontend_status", "corridor_status", "backend_status", "validation_status",
    "verify_status", "flight_status", "frontend_ms", "corridor_ms", "backend_ms",
    "validation_ms", "verify_ms", "total_ms",
    "traj_duration", "jerk_integral", "path_length", "num_polytopes", "distance_to_goal",
    "max_speed", "max_acc", "tracking_error_mean", "tracking_error_max", "energy_rpm3",
    "energy_wh", "flight_profile",
    "flight_duration", "collision", "crashed", "reached_goal", "verdicts_disagree",
    "min_clearance", "stats", "params", "message",
    "exit_code", "wall_s", "peak_rss_kb", "mode", "worker", "created",
]


def now_iso():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


class BadDatabase(ValueError):
    """The --out path cannot be a results database (not SQLite, a directory, wrong schema)."""


def connect(path):
    """Opens (and creates) a results database with the current schema.

    Raises BadDatabase with a one-line reason when `path` is a directory, not an SQLite file,
    or a database of another schema version.
    """
    if os.path.isdir(path):
        raise BadDatabase(f"{path}: is a directory, not a results database")
    parent = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as e:
        raise BadDatabase(f"{path}: cannot create its folder: {e.strerror or e}")
    conn = None
    try:
        conn = sqlite3.connect(path, timeout=60.0)
        conn.row_factory = sqlite3.Row
        conn.execute("PRAGMA foreign_keys = ON")
        _retry_locked(lambda: conn.execute("PRAGMA journal_mode = WAL"))
        conn.execute("PRAGMA synchronous = NORMAL")
        # The schema is set up under the write lock from the start: two clients starting on a
        # new file would otherwise both read, then both try to write, and SQLite answers one
        # of them "database is locked" at once (no busy wait on a lock upgrade that could
        # deadlock).
        _retry_locked(lambda: conn.executescript("BEGIN IMMEDIATE;\n" + SCHEMA))
        row = conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
        if row is None:
            conn.execute("INSERT INTO meta VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),))
        elif str(row[0]) == "1":
            _migrate_v1(conn)
        elif str(row[0]) != str(SCHEMA_VERSION):
            raise BadDatabase(f"{path}: schema version {row[0]}, this tool writes "
                              f"{SCHEMA_VERSION}")
        _add_flight_columns(conn)
        conn.commit()
    except sqlite3.DatabaseError as e:
        # "file is not a database", a foreign SQLite file whose tables clash, ...
        if conn is not None:
            conn.close()
        raise BadDatabase(f"{path}: not a quadplan results database ({e})")
    except BadDatabase:
        conn.close()
        raise
    return conn


def _retry_locked(fn, attempts=60, wait_s=0.5):
    """fn() again while SQLite reports the database locked (another client initialising it)."""
    for k in range(attempts):
        try:
            return fn()
        except sqlite3.OperationalError as e:
            if "locked" not in str(e) or k == attempts - 1:
                raise
            time.sleep(wait_s)


def _migrate_v1(conn):
    """v1 -> v2: verify columns, and flown runs that crashed or missed the goal are no longer
    successes (v1 stored them as 'success')."""
    have = {r[1] for r in conn.execute("PRAGMA table_info(runs)")}
    for col, typ in (("verify_status", "TEXT"), ("verify_ms", "REAL"),
                     ("verdicts_disagree", "INTEGER"), ("min_clearance", "REAL")):
        if col not in have:
            conn.execute(f"ALTER TABLE runs ADD COLUMN {col} {typ}")
    conn.execute("UPDATE runs SET status = 'flight:crashed', failed_stage = 'flight', "
                 "flight_status = 'crashed' WHERE status = 'success' AND crashed = 1")
    conn.execute("UPDATE runs SET status = 'flight:goal_not_reached', failed_stage = 'flight', "
                 "flight_status = 'goal_not_reached' WHERE status = 'success' AND "
                 "reached_goal = 0")
    conn.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", (str(SCHEMA_VERSION),))


def _add_flight_columns(conn):
    """Columns added within schema v2 (NULL in older rows): electrical energy and the
    disturbance profile of the flight."""
    have = {r[1] for r in conn.execute("PRAGMA table_info(runs)")}
    for col, typ in (("energy_wh", "REAL"), ("flight_profile", "TEXT")):
        if col not in have:
            conn.execute(f"ALTER TABLE runs ADD COLUMN {col} {typ}")


def open_readonly(path):
    """Opens an existing database for reading; raises FileNotFoundError if absent."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"no such results database: {path}")
    conn = sqlite3.connect(f"file:{os.path.abspath(path)}?mode=ro", uri=True, timeout=60.0)
    conn.row_factory = sqlite3.Row
    return conn


def git_revision(repo):
    try:
        rev = subprocess.run(["git", "-C", repo, "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=10).stdout.strip()
        if not rev:
            return None
        dirty = subprocess.run(["git", "-C", repo, "status", "--porcelain", "-uno"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return None


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info():
    return {"hostname": socket.gethostname(), "cpu": cpu_model(), "cores": os.cpu_count()}


def get_or_create_experiment(conn, key, name, config_yaml, repo, cli):
    """Returns the id of the experiment with this key, creating it if new."""
    row = conn.execute("SELECT id FROM experiments WHERE key = ?", (key,)).fetchone()
    if row is not None:
        return row[0]
    m = machine_info()
    # Another bench process on the same database may create it at the same moment: insert if
    # absent, then read whichever row won.
    conn.execute(
        "INSERT OR IGNORE INTO experiments (key, name, created, config, git_revision, hostname,"
        " cpu, cores, cli) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
        (key, name, now_iso(), config_yaml, git_revision(repo), m["hostname"], m["cpu"],
         m["cores"], cli))
    conn.commit()
    return conn.execute("SELECT id FROM experiments WHERE key = ?", (key,)).fetchone()[0]


def _json(v):
    return None if v is None else json.dumps(v, sort_keys=True)


def upsert_map(conn, experiment_id, rec):
    """Inserts or replaces a map row from a runner map record; returns the map id."""
    values = dict(rec)
    values["experiment_id"] = experiment_id
    for k in ("params", "origin", "size", "start", "goal", "info"):
        if not isinstance(values.get(k), (str, type(None))):
            values[k] = _json(values[k])
    cols = [c for c in MAP_COLUMNS if c in values]
    conn.execute(
        f"INSERT INTO maps ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))}) "
        "ON CONFLICT (experiment_id, map_type, map_seed) DO UPDATE SET "
        + ", ".join(f"{c} = excluded.{c}" for c in cols if c not in
                    ("experiment_id", "map_type", "map_seed")),
        [values[c] for c in cols])
    row = conn.execute("SELECT id FROM maps WHERE experiment_id = ? AND map_type = ? AND "
                       "map_seed = ?", (experiment_id, rec["map_type"], rec["map_seed"])).fetchone()
    conn.commit()
    return row[0]


def get_map(conn, experiment_id, map_type, map_seed):
    row = conn.execute("SELECT * FROM maps WHERE experiment_id = ? AND map_type = ? AND "
                       "map_seed = ?", (experiment_id, map_type, map_seed)).fetchone()
    return dict(row) if row is not None else None


def insert_run(conn, experiment_id, map_id, rec, commit=True):
    """Inserts one run record (see runner.record_from_plan); an existing run is replaced."""
    values = {c: rec.get(c) for c in RUN_COLUMNS}
    values["experiment_id"] = experiment_id
    values["map_id"] = map_id
    for k in ("stats", "params"):
        if not isinstance(values.get(k), (str, type(None))):
            values[k] = _json(values[k])
    for k in ("collision", "crashed", "reached_goal", "verdicts_disagree"):
        if isinstance(values.get(k), bool):
            values[k] = int(values[k])
    if values.get("created") is None:
        values["created"] = now_iso()
    # Delete first (not INSERT OR REPLACE) so the foreign-key cascade drops a stale trajectory.
    conn.execute("DELETE FROM runs WHERE experiment_id = ? AND map_id = ? AND frontend = ? AND "
                 "backend = ? AND seed = ?", (experiment_id, map_id, values["frontend"],
                                              values["backend"], values["seed"]))
    cur = conn.execute(
        f"INSERT INTO runs ({', '.join(RUN_COLUMNS)}) "
        f"VALUES ({', '.join('?' * len(RUN_COLUMNS))})", [values[c] for c in RUN_COLUMNS])
    run_id = cur.lastrowid
    # Stored: whoever claimed the episode is done with it (same transaction).
    conn.execute("DELETE FROM claims WHERE experiment_id = ? AND map_id = ? AND frontend = ? "
                 "AND backend = ? AND seed = ?", (experiment_id, map_id, values["frontend"],
                                                  values["backend"], values["seed"]))
    traj = rec.get("_trajectory")
    if traj:
        conn.execute("INSERT OR REPLACE INTO trajectories VALUES (?, ?, ?, ?)",
                     (run_id, _json(traj.get("path")), _json(traj.get("corridor")),
                      _json(traj.get("trajectory"))))
    if commit:
        conn.commit()
    return run_id


def completed_runs(conn, experiment_id):
    """Set of (map_id, frontend, backend, seed) already in the database."""
    rows = conn.execute("SELECT map_id, frontend, backend, seed FROM runs WHERE "
                        "experiment_id = ?", (experiment_id,))
    return {tuple(r) for r in rows}


def delete_runs_with_status(conn, experiment_id, prefixes):
    """Deletes runs whose status starts with one of the prefixes (for --retry)."""
    n = 0
    for p in prefixes:
        n += conn.execute("DELETE FROM runs WHERE experiment_id = ? AND status LIKE ?",
                          (experiment_id, p + "%")).rowcount
    conn.commit()
    return n


def load_runs(conn, experiment_ids=None):
    """All runs joined with their map, as a list of dicts (JSON columns decoded)."""
    q = ("SELECT r.*, m.map_type, m.map_seed, m.map_index, m.density, m.clutter, m.structure,"
         " m.start, m.goal, m.params AS map_params, e.name AS experiment "
         "FROM runs r JOIN maps m ON m.id = r.map_id JOIN experiments e ON e.id = r.experiment_id")
    args = []
    if experiment_ids:
        q += f" WHERE r.experiment_id IN ({', '.join('?' * len(experiment_ids))})"
        args = list(experiment_ids)
    q += (" ORDER BY r.experiment_id, m.map_type, m.map_index, m.map_seed, r.frontend,"
          " r.backend, r.seed")
    out = []
    for row in conn.execute(q, args):
        d = dict(row)
        for k in ("start", "goal"):
            d[k] = json.loads(d[k]) if d[k] else None
        out.append(d)
    return out


def load_maps(conn, experiment_ids=None, only_ok=True):
    q = "SELECT * FROM maps"
    cond, args = [], []
    if experiment_ids:
        cond.append(f"experiment_id IN ({', '.join('?' * len(experiment_ids))})")
        args += list(experiment_ids)
    if only_ok:
        cond.append("status = 'ok'")
    if cond:
        q += " WHERE " + " AND ".join(cond)
    q += " ORDER BY experiment_id, map_type, map_index, map_seed"
    out = []
    for row in conn.execute(q, args):
        d = dict(row)
        for k in ("start", "goal", "origin", "size", "params", "info"):
            d[k] = json.loads(d[k]) if d[k] else None
        out.append(d)
    return out


def load_experiments(conn):
    return [dict(r) for r in conn.execute("SELECT * FROM experiments ORDER BY id")]


def resolve_experiments(conn, selectors):
    """Maps --experiment selectors (id or name) to ids; None/empty selects all."""
    if not selectors:
        return None
    ids = []
    for s in selectors:
        s = str(s)
        rows = conn.execute("SELECT id FROM experiments WHERE CAST(id AS TEXT) = ? OR name = ?",
                            (s, s)).fetchall()
        if not rows:
            raise ValueError(f"no experiment with id or name '{s}'")
        ids += [r[0] for r in rows]
    return ids


# --------------------------------------------------------------------------------------------
# Episode claims: several sweep clients on one database (see the module docstring).

# Seconds between heartbeats of a client's claims, and the age after which a claim whose
# owner cannot be checked (another host) is taken over.
HEARTBEAT_S = 10.0
STALE_S = 60.0


def pid_alive(pid):
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except (PermissionError, ValueError, TypeError, OverflowError):
        return True  # exists (another user's) or unknown: assume alive
    return True


def claim_is_live(row, now=None, hostname=None):
    """Whether a claims row (dict-like) still belongs to a running client."""
    now = time.time() if now is None else now
    if row["heartbeat"] is None or now - float(row["heartbeat"]) > STALE_S:
        return False
    if row["hostname"] == (hostname or socket.gethostname()):
        return pid_alive(row["pid"])
    return True


class Claimer:
    """One sweep client's claims on a database: claim(), heartbeat thread, release()."""

    def __init__(self, conn, db_path, experiment_id):
        self.conn, self.db_path, self.experiment_id = conn, db_path, experiment_id
        self.hostname, self.pid = socket.gethostname(), os.getpid()
        self.owner = f"{self.hostname}:{self.pid}:{uuid.uuid4().hex[:8]}"
        self.taken_over = 0  # stale claims of dead clients taken over
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat, daemon=True)
        self._thread.start()

    def _beat(self):
        # Own connection: sqlite3 connections are not shared across threads.
        try:
            conn = sqlite3.connect(self.db_path, timeout=60.0)
        except sqlite3.Error:
            return
        try:
            while not self._stop.wait(HEARTBEAT_S):
                try:
                    conn.execute("UPDATE claims SET heartbeat = ? WHERE owner = ?",
                                 (time.time(), self.owner))
                    conn.commit()
                except sqlite3.Error:
                    pass  # busy for 60 s: the next beat retries
        finally:
            conn.close()

    def claim(self, map_id, frontend, backend, seed):
        """True when this client may run the episode (now claimed by it)."""
        c = self.conn
        if c.in_transaction:
            c.commit()
        key = (self.experiment_id, map_id, frontend, backend, seed)
        c.execute("BEGIN IMMEDIATE")  # one claimer at a time: check-then-insert is atomic
        try:
            if c.execute("SELECT 1 FROM runs WHERE experiment_id = ? AND map_id = ? AND "
                         "frontend = ? AND backend = ? AND seed = ?", key).fetchone():
                c.rollback()
                return False
            row = c.execute("SELECT * FROM claims WHERE experiment_id = ? AND map_id = ? AND "
                            "frontend = ? AND backend = ? AND seed = ?", key).fetchone()
            now = time.time()
            if row is not None and row["owner"] != self.owner:
                if claim_is_live(row, now, self.hostname):
                    c.rollback()
                    return False
                self.taken_over += 1
            c.execute("INSERT OR REPLACE INTO claims VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                      (*key, self.owner, self.hostname, self.pid, now, now))
            c.commit()
            return True
        except BaseException:
            c.rollback()
            raise

    def release(self):
        """Stops the heartbeat and drops this client's unfinished claims."""
        self._stop.set()
        self._thread.join(5.0)
        try:
            if self.conn.in_transaction:
                self.conn.commit()
            self.conn.execute("DELETE FROM claims WHERE owner = ?", (self.owner,))
            self.conn.commit()
        except sqlite3.Error:
            pass  # the claims go stale and are taken over
