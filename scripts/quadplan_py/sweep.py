"""Sweep configuration: map specs, planner combinations, seeds, budgets; and the sweep driver.

A sweep is a YAML file (config/sweeps/*.yaml, documented in docs/benchmark.md) or the
`--maps maze:N,... --combos ...` shorthand, both normalised by `normalize()` onto the
paper's settings. Seeds are derived from the base seed with SHA-256, so they do not depend
on Python's hash randomisation, on the order maps are run, or on the machine.
"""

import copy
import glob
import hashlib
import json
import os
import sqlite3
import sys
import time

import yaml

from . import db
from . import runner
from . import schema as schema_mod

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def shared_dir():
    """The shared folder with the real maps: $QUADPLAN_SHARED_DIR, else ../shared next to the
    repo (for a git worktree: also next to the main checkout). The one setting for the sweep
    configs' ${realmaps} (= <shared>/realmaps) and for every test that needs the real maps."""
    env = os.environ.get("QUADPLAN_SHARED_DIR")
    if env:
        return env
    candidates = [os.path.join(os.path.dirname(REPO), "shared")]
    common = os.path.join(REPO, ".git")
    if os.path.isfile(common):  # a worktree: .git is a file "gitdir: <main>/.git/worktrees/x"
        try:
            with open(common) as f:
                gitdir = f.read().split(":", 1)[1].strip()
            main_repo = os.path.dirname(os.path.dirname(os.path.dirname(gitdir)))
            candidates.append(os.path.join(os.path.dirname(main_repo), "shared"))
        except (OSError, IndexError):
            pass
    for c in candidates:
        if os.path.isdir(os.path.join(c, "realmaps")):
            return c
    return candidates[0]


def _realmaps_dir():
    return os.path.join(shared_dir(), "realmaps")


REALMAPS_DIR = _realmaps_dir()

# The paper's settings (§V-A) as far as the runner is concerned; the planners' own defaults
# (C++ parameter structs) already are the paper's values, so planner_config starts empty.
DEFAULTS = {
    "name": "sweep",
    "seed": 1,
    "maps": {},
    "generate_config": None,
    "combos": "all",
    "include_frontend_only": False,
    "planner_config": {},
    "combo_params": {},
    "episodes_per_map": 1,
    "fly": True,
    "store_trajectories": False,
    # episodes_per_process: a map's episodes run in one `plan-batch` process, up to this many
    # (1: one process per episode); see runner.episode_batch_run.
    "budgets": {"episode_timeout_s": 120.0, "generate_timeout_s": 300.0, "memory_mb": 4096,
                "episodes_per_process": 12},
}
# Per map type defaults. Maze: wall-deletion probability spread evenly over [min, max]
# (the paper does not give its range; 0 is a perfect maze, 0.5 removes half the walls).
MAP_DEFAULTS = {
    "maze": {"p": {"min": 0.0, "max": 0.5}},
    "obstacles": {},
    "real": {"clouds": "auto"},
}
# Back-end name meaning "front-end only" (no trajectory); left out of combos: all.
FRONTEND_ONLY_BACKENDS = ("none",)
# Keys that do not change results: excluded from the experiment key.
NON_SCIENTIFIC = ("name", "budgets", "store_trajectories")


def derive_seed(*parts):
    """A 31-bit seed from the parts (stable across runs, machines and Python versions)."""
    h = hashlib.sha256("|".join(str(p) for p in parts).encode()).hexdigest()
    return int(h[:8], 16) & 0x7FFFFFFF


def deep_merge(base, over):
    out = copy.deepcopy(base) if base else {}
    for k, v in (over or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def default_cli():
    env = os.environ.get("QUADPLAN_CLI")
    if env:
        return env
    build = os.environ.get("QUADPLAN_BUILD_DIR", os.path.join(REPO, "build"))
    return os.path.join(build, "devel", "lib", "quadplan", "quadplan_cli")


def resolve_path(p):
    """Paths in sweep configs: ${repo} and ${realmaps} expand; relative = from the repo root."""
    if p is None:
        return None
    p = str(p).replace("${realmaps}", REALMAPS_DIR).replace("${repo}", REPO)
    p = os.path.expanduser(p)
    return p if os.path.isabs(p) else os.path.normpath(os.path.join(REPO, p))


def auto_clouds():
    """The real clouds shipped next to the repo (one file per scene: the plain .pcd)."""
    files = sorted(glob.glob(os.path.join(REALMAPS_DIR, "*.pcd")))
    return [f for f in files if not f.endswith(".compressed.pcd")]


def parse_maps_arg(text):
    """'maze:2,obstacles:3,real:1' -> {'maze': {'count': 2}, ...}."""
    maps = {}
    for item in filter(None, (s.strip() for s in text.split(","))):
        name, sep, count = item.partition(":")
        if not sep:
            raise ValueError(f"--maps: expected TYPE:COUNT, got '{item}'")
        try:
            n = int(count)
        except ValueError:
            raise ValueError(f"--maps: count of '{name}' is not an integer: '{count}'")
        if n < 0:
            raise ValueError(f"--maps: negative count for '{name}'")
        maps[name.strip()] = {"count": n}
    if not maps:
        raise ValueError("--maps: no map types given")
    return maps


def parse_combos_arg(text):
    text = text.strip()
    if text == "all":
        return "all"
    out = []
    for item in filter(None, (s.strip() for s in text.split(","))):
        if "+" not in item:
            raise ValueError(f"--combos: expected FRONTEND+BACKEND, got '{item}'")
        out.append(item)
    if not out:
        raise ValueError("--combos: empty list")
    return out


def normalize(cfg):
    """Fills defaults and checks types; returns a new dict. Raises ValueError on bad input."""
    if not isinstance(cfg, dict):
        raise ValueError("sweep config must be a mapping")
    unknown = set(cfg) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"unknown sweep config keys: {', '.join(sorted(unknown))}")
    out = deep_merge(DEFAULTS, cfg)
    if not isinstance(out["maps"], dict) or not out["maps"]:
        raise ValueError("sweep config: 'maps' must map map types to {count: N, ...}")
    maps = {}
    for mtype, spec in out["maps"].items():
        if isinstance(spec, int):
            spec = {"count": spec}
        if not isinstance(spec, dict) or "count" not in spec:
            raise ValueError(f"maps.{mtype}: expected {{count: N, ...}}")
        spec = deep_merge(MAP_DEFAULTS.get(mtype, {}), spec)
        if not isinstance(spec["count"], int) or spec["count"] < 0:
            raise ValueError(f"maps.{mtype}.count must be a non-negative integer")
        maps[mtype] = spec
    out["maps"] = maps
    if not isinstance(out["seed"], int):
        raise ValueError("seed must be an integer")
    if not isinstance(out["episodes_per_map"], int) or out["episodes_per_map"] < 1:
        raise ValueError("episodes_per_map must be a positive integer")
    c = out["combos"]
    if c != "all" and not (isinstance(c, list) and c):
        raise ValueError("combos must be 'all' or a non-empty list")
    for k in ("planner_config", "combo_params"):
        if not isinstance(out[k] or {}, dict):
            raise ValueError(f"{k} must be a mapping")
        out[k] = out[k] or {}
    b = out["budgets"]
    for k in ("episode_timeout_s", "generate_timeout_s"):
        if not (isinstance(b.get(k), (int, float)) and b[k] > 0):
            raise ValueError(f"budgets.{k} must be a positive number of seconds")
    if b.get("memory_mb") is not None and not (isinstance(b["memory_mb"], int) and
                                               b["memory_mb"] > 0):
        raise ValueError("budgets.memory_mb must be a positive integer (MB) or null")
    if not (isinstance(b.get("episodes_per_process"), int) and
            not isinstance(b["episodes_per_process"], bool) and b["episodes_per_process"] >= 1):
        raise ValueError("budgets.episodes_per_process must be a positive integer")
    return out


def load_config(path):
    with open(path) as f:
        cfg = yaml.safe_load(f)
    return normalize(cfg or {})


def config_from_args(maps_text, combos_text="all", **over):
    cfg = {"name": "cli", "maps": parse_maps_arg(maps_text),
           "combos": parse_combos_arg(combos_text)}
    cfg.update({k: v for k, v in over.items() if v is not None})
    return normalize(cfg)


class MapSpec:
    """One map of the sweep: what to pass to `generate`."""

    def __init__(self, mtype, index, seed, p=None, cloud=None, config=None):
        self.type, self.index, self.seed, self.p, self.cloud = mtype, index, seed, p, cloud
        self.config = config

    def request(self):
        r = {"type": self.type, "seed": self.seed}
        if self.p is not None:
            r["p"] = self.p
        if self.cloud is not None:
            r["cloud"] = self.cloud
        if self.config is not None:
            r["config"] = self.config
        return r

    def __repr__(self):
        return f"MapSpec({self.request()})"


class Combo:
    def __init__(self, frontend, backend, params):
        self.frontend, self.backend, self.params = frontend, backend, params or {}
        self.config_yaml = (yaml.safe_dump(self.params, sort_keys=True) if self.params else None)
        self.config_hash = (hashlib.sha1(self.config_yaml.encode()).hexdigest()[:12]
                            if self.config_yaml else None)

    @property
    def name(self):
        return f"{self.frontend}+{self.backend}"

    def __repr__(self):
        return f"Combo({self.name})"


def maze_p_values(spec, n):
    p = spec.get("p")
    if p is None:
        return [None] * n
    if isinstance(p, (int, float)):
        return [float(p)] * n
    if isinstance(p, list):
        if not p:
            raise ValueError("maps.maze.p: empty list")
        return [float(p[i % len(p)]) for i in range(n)]
    if isinstance(p, dict) and "min" in p and "max" in p:
        lo, hi = float(p["min"]), float(p["max"])
        if n == 1:
            return [lo]
        return [round(lo + (hi - lo) * i / (n - 1), 6) for i in range(n)]
    raise ValueError("maps.maze.p: a number, a list, or {min, max}")


def cloud_index(i, count, n_clouds):
    """Real map i of count: spread over the clouds when there are fewer maps than clouds,
    else cycle through them."""
    return (i * n_clouds) // count if count < n_clouds else i % n_clouds


def real_clouds(spec):
    clouds = spec.get("clouds", "auto")
    if clouds == "auto" or clouds is None:
        return auto_clouds()
    if isinstance(clouds, str):
        clouds = [clouds]
    files = [resolve_path(c) for c in clouds]
    missing = [f for f in files if not os.path.exists(f)]
    if missing:
        raise ValueError(f"real maps: cloud files not found: {', '.join(missing)}")
    return files


class Sweep:
    """A normalised sweep config with its map specs; combos resolved against the CLI."""

    def __init__(self, cfg):
        self.cfg = normalize(cfg)
        self.name = self.cfg["name"]
        self.seed = self.cfg["seed"]
        self.fly = bool(self.cfg["fly"])
        self.budgets = self.cfg["budgets"]
        self.gen_config = resolve_path(self.cfg["generate_config"])
        self.warnings = []
        self.maps = self._map_specs()

    def _map_specs(self):
        specs = []
        for mtype, spec in self.cfg["maps"].items():
            n = spec["count"]
            ps = maze_p_values(spec, n) if mtype == "maze" else [spec.get("p")] * n
            clouds = real_clouds(spec) if (mtype == "real" and n > 0) else None
            if clouds == []:
                self.warnings.append(f"real maps: no clouds in {REALMAPS_DIR} (clouds: auto); "
                                     f"skipping {n} real map(s)")
                continue
            for i in range(n):
                seed = derive_seed(self.seed, mtype, i)
                cloud = clouds[cloud_index(i, n, len(clouds))] if clouds else None
                specs.append(MapSpec(mtype, i, seed, ps[i], cloud, self.gen_config))
        return specs

    def key(self):
        """Experiment key: hash of everything that changes results (not budgets, not name)."""
        science = {k: v for k, v in self.cfg.items() if k not in NON_SCIENTIFIC}
        science["maps_resolved"] = [
            {**s.request(), "cloud": os.path.basename(s.cloud) if s.cloud else None,
             "config": _file_digest(s.config)}
            for s in sorted(self.maps, key=lambda s: (s.type, s.index))]
        science["generate_config"] = _file_digest(self.gen_config)
        text = json.dumps(science, sort_keys=True, default=str)
        return hashlib.sha1(text.encode()).hexdigest()

    def episode_seeds(self, spec):
        return [derive_seed(self.seed, "episode", spec.type, spec.index, k)
                for k in range(self.cfg["episodes_per_map"])]

    def combos(self, registry):
        """Planner combinations; registry = the CLI's `list --json` (or None if no 'all')."""
        c = self.cfg["combos"]
        pairs = []
        fes = list(registry.get("frontends", [])) if registry else []
        bes = list(registry.get("backends", [])) if registry else []
        if c == "all":
            if not registry:
                raise ValueError("combos: all needs the CLI's registry (list --json)")
            use_be = [b for b in bes if self.cfg["include_frontend_only"] or
                      b not in FRONTEND_ONLY_BACKENDS]
            pairs = [(f, b, {}) for f in fes for b in use_be]
        else:
            for item in c:
                if isinstance(item, dict):
                    if "frontend" not in item or "backend" not in item:
                        raise ValueError(f"combo {item}: needs frontend and backend")
                    f_, b_, extra = item["frontend"], item["backend"], item.get("params", {})
                else:
                    f_, _, b_ = str(item).partition("+")
                    extra = {}
                fs = fes if f_ == "*" else [f_]
                bs = ([b for b in bes if b not in FRONTEND_ONLY_BACKENDS] if b_ == "*" else [b_])
                for f in fs:
                    for b in bs:
                        pairs.append((f, b, extra))
            if registry:
                bad = [f"{f}+{b}" for f, b, _ in pairs if f not in fes or b not in bes]
                if bad:
                    raise ValueError(
                        f"unknown combination(s) {', '.join(bad)}; registered front-ends: "
                        f"{', '.join(fes)}; back-ends: {', '.join(bes)}")
        out, seen = [], set()
        for f, b, extra in pairs:
            if (f, b) in seen:
                continue
            seen.add((f, b))
            params = deep_merge(self.cfg["planner_config"],
                                self.cfg["combo_params"].get(f"{f}+{b}"))
            params = deep_merge(params, extra)
            out.append(Combo(f, b, params))
        return out

    def config_yaml(self):
        return yaml.safe_dump(self.cfg, sort_keys=False)


def _file_digest(path):
    if not path:
        return None
    try:
        with open(path, "rb") as f:
            return hashlib.sha1(f.read()).hexdigest()
    except OSError:
        return path


def cache_dir_for(db_path):
    return os.path.dirname(os.path.abspath(db_path))


# --------------------------------------------------------------------------------------------
# The sweep driver.


class BadInput(ValueError):
    """A sweep that cannot run as given (unknown map type or combination): exit 2."""


def check_map_types(sweep, registry):
    """Raises BadInput naming map types the CLI does not register (needs `list --json`)."""
    known = (registry or {}).get("map_types")
    if not isinstance(known, list):
        return
    bad = sorted(t for t in sweep.cfg["maps"] if t not in known)
    if bad:
        raise BadInput(f"unknown map type(s) {', '.join(bad)}; registered: {', '.join(known)}")


def run_sweep(sweep, db_path, executor, cli, cache_dir=None, progress=True, retry=(),
              store_trajectories=None, out=sys.stdout):
    """Generates missing maps and runs missing episodes; returns a summary dict.

    Episodes run through `executor` (distributed.SerialExecutor etc.); this process writes
    every record. Each episode is claimed in the database before it is dispatched
    (db.Claimer), so several sweep clients on one database split the episodes instead of
    running each one twice; with a lazy executor (serial, process pool) claims are taken as
    workers become free, with Dask all at once.
    """
    from . import distributed

    cache_dir = cache_dir or cache_dir_for(db_path)
    conn = db.connect(db_path)
    t_start = time.perf_counter()
    claimer = None
    try:
        # The registry names the combos for 'all' and validates listed ones and map types.
        registry = runner.list_registry(cli, required=True, out=out)
        check_map_types(sweep, registry)
        # Every planner parameter is checked against the CLI's schema before anything runs.
        try:
            combos = schema_mod.validate_sweep(sweep, registry)
        except BadInput:
            raise
        except ValueError as e:
            raise BadInput(str(e))
        try:
            stale = runner.remove_stale_temp_files(runner.writable_cache(cache_dir))
        except RuntimeError:
            stale = []
        if stale:
            print(f"removed {len(stale)} temporary file(s) of killed runs from the cache",
                  file=out)
        exp_id = db.get_or_create_experiment(conn, sweep.key(), sweep.name, sweep.config_yaml(),
                                             REPO, cli)
        if retry:
            n = db.delete_runs_with_status(conn, exp_id, retry)
            if n:
                print(f"retrying {n} run(s) with status {', '.join(retry)}", file=out)
        budgets = sweep.budgets
        # 1. Maps (each generated once; the DB row and the cache make it idempotent).
        gen_tasks = []
        for spec in sweep.maps:
            row = db.get_map(conn, exp_id, spec.type, spec.seed)
            if row is not None and (row["status"] == "ok" or not retry):
                continue
            gen_tasks.append({"cli": cli, "spec": {**spec.request(), "index": spec.index},
                              "cache_dir": cache_dir, "timeout_s": budgets["generate_timeout_s"],
                              "memory_mb": budgets.get("memory_mb")})
        n_failed_maps = 0
        if gen_tasks:
            bar = distributed.progress_bar(len(gen_tasks), "maps", progress)
            for task, rec, err in executor.map_unordered(runner.generate_task, gen_tasks):
                if err is not None:
                    rec = runner.failed_map_record(task["spec"], f"error:{type(err).__name__}",
                                                   str(err))
                if rec["status"] != "ok":
                    n_failed_maps += 1
                db.upsert_map(conn, exp_id, rec)
                bar.update(1)
            bar.close()
        # Maps of this sweep without a usable row (failed now or in an earlier run).
        map_failures = []
        for spec in sweep.maps:
            row = db.get_map(conn, exp_id, spec.type, spec.seed)
            if row is None or row["status"] != "ok":
                st = row["status"] if row else "missing"
                msg = (row or {}).get("message") or ""
                map_failures.append(f"{spec.type} seed {spec.seed}: {st}: {msg}".strip())
        # 2. Episodes.
        done = db.completed_runs(conn, exp_id)
        candidates = []
        store = (sweep.cfg["store_trajectories"] if store_trajectories is None
                 else store_trajectories)
        for spec in sweep.maps:
            m = db.get_map(conn, exp_id, spec.type, spec.seed)
            if m is None or m["status"] != "ok":
                continue
            for seed in sweep.episode_seeds(spec):
                for combo in combos:
                    if (m["id"], combo.frontend, combo.backend, seed) in done:
                        continue
                    candidates.append(runner.episode_task(
                        cli, m, spec.request(), combo, seed, sweep.fly, cache_dir,
                        budgets["episode_timeout_s"], budgets.get("memory_mb"), store))
        claimer = db.Claimer(conn, db_path, exp_id)
        elsewhere = [0]

        def claimed(batches):
            # A batch's episodes are claimed when the batch is pulled; those stored or being run
            # by another client are left out of it.
            for batch in batches:
                mine = []
                for t in batch:
                    if claimer.claim(t["map"]["id"], t["frontend"], t["backend"], t["seed"]):
                        mine.append(t)
                    else:
                        elsewhere[0] += 1
                if mine:
                    yield mine

        batches = claimed(runner.make_batches(candidates, budgets["episodes_per_process"]))
        if not getattr(executor, "lazy", False):
            batches = list(batches)
        counts = {}
        n_run = 0
        bar = distributed.progress_bar(len(candidates), "episodes", progress)
        t_eps = time.perf_counter()
        try:
            for batch, recs, err in executor.map_unordered(runner.episode_batch_run, batches):
                if err is not None:
                    recs = [runner.error_record(t, f"error:{type(err).__name__}", str(err))
                            for t in batch]
                for task, rec in zip(batch, recs):
                    db.insert_run(conn, exp_id, task["map"]["id"], rec)
                    n_run += 1
                    key = rec["status"].split(":")[0] if rec["status"] != "success" else "success"
                    counts[key] = counts.get(key, 0) + 1
                    bar.update(1)
                bar.set_postfix(counts, refresh=False)
        finally:
            bar.close()
        eps_wall = time.perf_counter() - t_eps
        total = conn.execute("SELECT COUNT(*) FROM runs WHERE experiment_id = ?",
                             (exp_id,)).fetchone()[0]
        return {"experiment_id": exp_id, "maps": len(sweep.maps), "maps_generated": len(gen_tasks),
                "maps_failed": n_failed_maps, "map_failures": map_failures,
                "combos": [c.name for c in combos],
                "episodes_run": n_run, "episodes_skipped": len(done),
                "episodes_elsewhere": elsewhere[0], "claims_taken_over": claimer.taken_over,
                "runs_in_db": total, "status_counts": counts, "episodes_wall_s": eps_wall,
                "wall_s": time.perf_counter() - t_start}
    finally:
        if claimer is not None:
            claimer.release()
        conn.close()


# --------------------------------------------------------------------------------------------
# `quadplan bench`


def build_arg_parser():
    import argparse

    ap = argparse.ArgumentParser(
        prog="quadplan bench",
        description="Run a benchmark sweep (maps x planner combinations) into a SQLite "
                    "database. Re-running the same command completes only missing runs.")
    src = ap.add_argument_group("what to run")
    src.add_argument("--config", help="sweep YAML (see config/sweeps/ and docs/benchmark.md)")
    src.add_argument("--maps", help="map counts without a config, e.g. maze:10,obstacles:10,real:10"
                     " (paper settings otherwise); with --config: overrides its map counts")
    src.add_argument("--combos", help="'all' (every registered front-end x back-end) or "
                     "FRONT+BACK,... ('*' matches any); overrides the config")
    src.add_argument("--seed", type=int, help="base seed (maps and episodes derive from it)")
    src.add_argument("--name", help="experiment name")
    src.add_argument("--episodes-per-map", type=int, help="episode seeds per map and combination")
    fly = src.add_mutually_exclusive_group()
    fly.add_argument("--fly", dest="fly", action="store_true", default=None,
                     help="fly successful trajectories on the simulator (default)")
    fly.add_argument("--no-fly", dest="fly", action="store_false", help="plan only")
    src.add_argument("--store-trajectories", action="store_true", default=None,
                     help="also store path, corridor and trajectory JSON per run")
    ex = ap.add_argument_group("how to run")
    ex.add_argument("--out", help="results database (created if missing)")
    ex.add_argument("--cli", help="episode executable (default: $QUADPLAN_CLI or "
                    "build/devel/lib/quadplan/quadplan_cli)")
    ex.add_argument("--jobs", type=int, default=1,
                    help="local worker processes, each running one episode at a time "
                    "(default 1: no CPU contention in the measured times)")
    ex.add_argument("--local-cluster", action="store_true",
                    help="use a Dask LocalCluster of --jobs workers (also for --jobs 1) instead "
                    "of a process pool or this process")
    ex.add_argument("--scheduler", help="tcp://HOST:PORT of an existing Dask scheduler")
    ex.add_argument("--timeout", type=float, help="wall-time cap per episode (s)")
    ex.add_argument("--memory-mb", type=int, help="address-space cap per episode (MB)")
    ex.add_argument("--episodes-per-process", type=int,
                    help="a map's episodes per plan-batch process (default 12; 1: one process "
                    "per episode)")
    ex.add_argument("--cache", help="map/config cache folder (default: next to the database)")
    ex.add_argument("--retry", help="re-run runs whose status starts with these prefixes, "
                    "e.g. crash,timeout,oom (also retries failed map generations)")
    ex.add_argument("--no-progress", action="store_true", help="no progress bar")
    pr = ap.add_argument_group("throughput")
    pr.add_argument("--projection", action="store_true",
                    help="print episodes/min/core and the projected time of the paper's sweep "
                    "(after the sweep, or from --out alone)")
    pr.add_argument("--projection-workers", default="4,16,64",
                    help="Dask worker counts for the projection (default 4,16,64)")
    return ap


def _config_from_cli(a):
    if a.config:
        with open(a.config) as f:
            cfg = yaml.safe_load(f) or {}
        if a.maps:
            cfg["maps"] = {**(cfg.get("maps") or {}), **parse_maps_arg(a.maps)}
    else:
        cfg = {"name": "cli", "maps": parse_maps_arg(a.maps)}
    if a.combos:
        cfg["combos"] = parse_combos_arg(a.combos)
    for k, v in (("seed", a.seed), ("name", a.name), ("episodes_per_map", a.episodes_per_map),
                 ("fly", a.fly), ("store_trajectories", a.store_trajectories)):
        if v is not None:
            cfg[k] = v
    budgets = dict(cfg.get("budgets") or {})
    if a.timeout is not None:
        budgets["episode_timeout_s"] = a.timeout
    if a.memory_mb is not None:
        budgets["memory_mb"] = a.memory_mb
    if a.episodes_per_process is not None:
        budgets["episodes_per_process"] = a.episodes_per_process
    if budgets:
        cfg["budgets"] = budgets
    return cfg


def print_projection(db_path, workers, out=sys.stdout):
    from . import report

    conn = db.open_readonly(db_path)
    try:
        runs, maps = db.load_runs(conn), db.load_maps(conn)
    finally:
        conn.close()
    print("\n".join(report.throughput_lines(report.throughput(runs, maps, workers=workers))),
          file=out)


def _error(msg):
    """The one error line of a failed `quadplan bench`."""
    print(f"quadplan: error: bench: {msg}", file=sys.stderr)


def main(argv=None):
    from . import distributed

    ap = build_arg_parser()
    a = ap.parse_args(argv)
    if not a.out:
        ap.error("--out results.db is required")
    try:
        workers = tuple(int(x) for x in a.projection_workers.split(",") if x.strip())
    except ValueError:
        ap.error("--projection-workers: comma-separated integers")
    if not (a.config or a.maps):
        if a.projection:
            try:
                print_projection(a.out, workers)
            except FileNotFoundError as e:
                _error(str(e))
                return 2
            except sqlite3.DatabaseError as e:
                _error(f"{a.out}: not a quadplan results database ({e})")
                return 2
            return 0
        ap.error("give --config YAML or --maps TYPE:N,...")
    if a.jobs < 1:
        ap.error("--jobs must be >= 1")
    try:
        sweep = Sweep(_config_from_cli(a))
    except (OSError, ValueError, yaml.YAMLError) as e:
        _error(" ".join(str(e).split()))
        return 2
    cli = os.path.abspath(a.cli) if a.cli else default_cli()
    if not (os.path.isfile(cli) and os.access(cli, os.X_OK)):
        _error(f"episode executable not found or not executable: {cli} "
               "(build first or pass --cli PATH)")
        return 2
    try:
        db.connect(a.out).close()  # a file that is not a results database: refuse up front
    except db.BadDatabase as e:
        _error(str(e))
        return 2
    try:
        # Unknown keys and out-of-range values are bad input: refused before any map is made.
        schema_mod.validate_sweep(sweep, runner.list_registry(cli, required=True))
    except (RuntimeError, ValueError) as e:
        print(f"quadplan: error: bench: {e}", file=sys.stderr)
        return 2
    retry = tuple(s.strip() for s in a.retry.split(",") if s.strip()) if a.retry else ()
    try:
        executor = distributed.make_executor(a.jobs, a.scheduler, a.local_cluster)
    except Exception as e:  # noqa: BLE001 - e.g. scheduler unreachable
        _error(f"cannot start executor: {e}")
        return 1
    for w in sweep.warnings:
        print(f"warning: {w}", file=sys.stderr)
    print(f"sweep '{sweep.name}': {len(sweep.maps)} maps, {executor.description}, "
          f"results -> {a.out}", file=sys.stderr)
    try:
        summary = run_sweep(sweep, a.out, executor, cli, a.cache, not a.no_progress, retry)
    except (BadInput, db.BadDatabase) as e:
        _error(str(e))
        return 2
    except (RuntimeError, ValueError, sqlite3.Error) as e:
        _error(" ".join(str(e).split()))
        return 1
    except KeyboardInterrupt:
        print("\ninterrupted: completed runs are in the database; re-run to resume",
              file=sys.stderr)
        return 130
    finally:
        executor.close()
    counts = ", ".join(f"{k}: {v}" for k, v in sorted(summary["status_counts"].items()))
    print(f"experiment {summary['experiment_id']}: {summary['maps']} maps "
          f"({summary['maps_generated']} generated, {summary['maps_failed']} failed), "
          f"combinations {', '.join(summary['combos'])}; ran {summary['episodes_run']} episodes "
          f"({counts or 'none'}), skipped {summary['episodes_skipped']} already done"
          + (f", {summary['episodes_elsewhere']} run by another process"
             if summary["episodes_elsewhere"] else "")
          + f"; {summary['runs_in_db']} runs in the database; {summary['wall_s']:.1f} s"
          + f" ({summary['episodes_wall_s']:.1f} s running episodes)")
    if a.projection:
        print_projection(a.out, workers)
    if summary["map_failures"]:
        # The sweep went on without them, but the result is incomplete: exit 1 (ran, failed).
        first = " ".join(summary["map_failures"][0].split())[:300]
        _error(f"{len(summary['map_failures'])} of {summary['maps']} map(s) failed to "
               f"generate, their episodes were not run (first: {first}); fix the cause and "
               "re-run with --retry to complete the sweep")
        return 1
    return 0
