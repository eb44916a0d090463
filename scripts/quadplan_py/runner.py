"""Isolated execution of the episode executable (quadplan_cli) and parsing of its output.

Every map generation and every episode is one subprocess with a wall-time cap (killed with
its whole process group when it runs over) and an address-space cap (RLIMIT_AS, set in the
child before exec). A crash, a timeout, running out of memory or unparseable output becomes
a record with that status; nothing here raises for a misbehaving child.

Task and record types are plain dicts so they pickle to process pools and Dask workers.
"""

import hashlib
import json
import math
import os
import resource
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

from . import db
from . import fileio

# Patterns in stderr that mean the child ran out of (address-space-capped) memory.
OOM_PATTERNS = ("MemoryError", "bad_alloc", "out of memory", "Cannot allocate memory")
# Longest stderr tail kept in a record's message.
MESSAGE_CHARS = 2000
# How long to wait for the pipes after the child exited (grandchildren may hold them).
PIPE_GRACE_S = 5.0
DEFAULT_ORIGIN = [-10.0, -5.0, 0.0]
DEFAULT_SIZE = [20.0, 10.0, 5.0]


class ProcResult:
    def __init__(self, rc, stdout, stderr, wall_s, peak_rss_kb, timed_out):
        self.rc, self.stdout, self.stderr = rc, stdout, stderr
        self.wall_s, self.peak_rss_kb, self.timed_out = wall_s, peak_rss_kb, timed_out


def _child_limits(memory_mb):
    def apply():
        # No core files from crashing planners; cap the address space if asked.
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        if memory_mb:
            limit = int(memory_mb) * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    return apply


def _drain(stream, chunks, on_line=None):
    try:
        for block in iter(lambda: stream.read1(65536) if on_line else stream.read(65536), b""):
            chunks.append(block)
            if on_line and b"\n" in block:
                on_line()
    except (OSError, ValueError):
        pass


def _kill_group(pid):
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_limited(cmd, timeout_s, memory_mb=None, env=None, line_timeout_s=None):
    """Runs cmd with caps; returns a ProcResult (rc < 0: killed by signal -rc).

    timeout_s caps the whole run; line_timeout_s, if given, also caps the time from the start
    to the first stdout line and between two lines (a batch that prints one line per episode:
    an episode that hangs is killed after line_timeout_s, not after the whole batch's cap).
    """
    t0 = time.perf_counter()
    try:
        proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, preexec_fn=_child_limits(memory_mb),
                                start_new_session=True, env=env, close_fds=True)
    except OSError as e:
        return ProcResult(127, b"", f"cannot start {cmd[0]}: {e}".encode(), 0.0, None, False)
    out, err = [], []
    last_line = [time.perf_counter()]

    def on_line():
        last_line[0] = time.perf_counter()

    readers = [threading.Thread(target=_drain, args=(proc.stdout, out,
                                                     on_line if line_timeout_s else None),
                                daemon=True),
               threading.Thread(target=_drain, args=(proc.stderr, err), daemon=True)]
    for t in readers:
        t.start()
    timed_out = threading.Event()
    finished = threading.Event()

    def watchdog():
        # Wakes at the earlier of the two deadlines; kills the group when one has passed.
        while not finished.is_set():
            now = time.perf_counter()
            deadline = t0 + timeout_s
            if line_timeout_s:
                deadline = min(deadline, last_line[0] + line_timeout_s)
            if now >= deadline:
                timed_out.set()
                _kill_group(proc.pid)
                return
            finished.wait(min(deadline - now, 0.5))

    timer = threading.Thread(target=watchdog, daemon=True)
    timer.start()
    status, rusage = 0, None
    try:
        # wait4 (not Popen.wait) to get this child's own peak RSS.
        _, status, rusage = os.wait4(proc.pid, 0)
    except BaseException:
        _kill_group(proc.pid)
        os.wait4(proc.pid, 0)
        proc.returncode = -signal.SIGKILL
        raise
    finally:
        finished.set()
    proc.returncode = os.waitstatus_to_exitcode(status)
    if timed_out.is_set():
        _kill_group(proc.pid)  # stragglers of the group
    for t in readers:
        t.join(PIPE_GRACE_S)
    for s in (proc.stdout, proc.stderr):
        try:
            s.close()
        except OSError:
            pass
    wall = time.perf_counter() - t0
    return ProcResult(proc.returncode, b"".join(out), b"".join(err), wall,
                      rusage.ru_maxrss if rusage else None, timed_out.is_set())


def _tail(b, n=MESSAGE_CHARS):
    s = b.decode("utf-8", "replace").strip()
    return s[-n:] if len(s) > n else s


def parse_json_output(stdout):
    """The JSON object the CLI printed: the whole stdout, or else its last '{' line."""
    text = stdout.decode("utf-8", "replace").strip()
    if not text:
        return None
    try:
        doc = json.loads(text)
        return doc if isinstance(doc, dict) else None
    except ValueError:
        pass
    for line in reversed(text.splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                doc = json.loads(line)
                return doc if isinstance(doc, dict) else None
            except ValueError:
                return None
    return None


def _looks_oom(res):
    err = res.stderr.decode("utf-8", "replace")
    return any(p in err for p in OOM_PATTERNS)


def classify_process_failure(res):
    """(status, message) for a process that did not produce a usable result, else None.

    Order: timeout (we killed it), out of memory (allocation failure in stderr), killed
    by a signal (crash:SIGSEGV, ...). Output parsing decides the rest.
    """
    if res.timed_out:
        return "timeout", f"killed after {res.wall_s:.1f} s wall time"
    if res.rc < 0 or res.rc > 2:
        if _looks_oom(res):
            return "oom", _tail(res.stderr)
    if res.rc < 0:
        try:
            name = signal.Signals(-res.rc).name
        except ValueError:
            name = f"SIG{-res.rc}"
        return f"crash:{name}", _tail(res.stderr)
    return None


def worker_name():
    host = socket.gethostname()
    if "distributed" in sys.modules:
        try:
            from distributed import get_worker

            return f"{host}/{get_worker().name}"
        except (ValueError, ImportError, AttributeError):
            pass
    return host


def list_registry(cli, required=True, out=sys.stderr):
    """The CLI's registered names ({"frontends": [...], "backends": [...], ...})."""
    res = run_limited([cli, "list", "--json"], 60.0)
    doc = parse_json_output(res.stdout) if res.rc == 0 else None
    if doc is None or not isinstance(doc.get("frontends"), list):
        msg = (f"'{cli} list --json' failed (exit {res.rc}): "
               f"{_tail(res.stderr, 300) or _tail(res.stdout, 300)}")
        if required:
            raise RuntimeError(msg)
        print(f"warning: {msg}; combination names not validated", file=out)
        return None
    return doc


# --------------------------------------------------------------------------------------------
# Maps: generated once into <cache>/maps/<type>_<seed>.pcd with a JSON sidecar.


def writable_cache(cache_dir):
    """cache_dir if usable here, else a per-user temp folder (remote Dask workers)."""
    for d in (cache_dir, os.path.join(tempfile.gettempdir(), f"quadplan_cache_{os.getuid()}")):
        try:
            os.makedirs(os.path.join(d, "maps"), exist_ok=True)
            os.makedirs(os.path.join(d, "configs"), exist_ok=True)
            if os.access(os.path.join(d, "maps"), os.W_OK):
                return d
        except OSError:
            continue
    raise RuntimeError(f"no writable cache folder ({cache_dir} or temp)")


def remove_stale_temp_files(cache_dir):
    """Temporary files of killed writers in the map and config cache (see fileio)."""
    removed = []
    for sub in ("maps", "configs"):
        removed += fileio.remove_stale_temp_files(os.path.join(cache_dir, sub))
    return removed


def _request_hash(request):
    return hashlib.sha1(json.dumps(request, sort_keys=True).encode()).hexdigest()[:8]


def _map_paths(cache_dir, request):
    """(pcd, sidecar) for a request; a name clash with another request gets a hash suffix."""
    base = os.path.join(cache_dir, "maps", f"{request['type']}_{request['seed']}")
    side = base + ".json"
    if os.path.exists(side):
        try:
            with open(side) as f:
                if json.load(f).get("request") != request:
                    base = f"{base}_{_request_hash(request)}"
        except (OSError, ValueError):
            pass
    return base + ".pcd", base + ".json"


def _read_sidecar(pcd, side, request):
    try:
        with open(side) as f:
            doc = json.load(f)
        if doc.get("request") == request and os.path.exists(pcd):
            return doc
    except (OSError, ValueError):
        pass
    return None


def ensure_map(cli, request, cache_dir, timeout_s, memory_mb):
    """Returns (sidecar dict {request, result, gen_wall_s, file}, None) or (None, (status, msg))."""
    cache_dir = writable_cache(cache_dir)
    pcd, side = _map_paths(cache_dir, request)
    doc = _read_sidecar(pcd, side, request)
    if doc is not None:
        doc["file"] = pcd
        return doc, None
    tmp = f"{pcd[:-4]}.tmp{os.getpid()}.pcd"
    cmd = [cli, "generate", request["type"], "--seed", str(request["seed"])]
    if request.get("p") is not None:
        cmd += ["--p", repr(float(request["p"]))]
    if request.get("cloud"):
        cmd += ["--cloud", request["cloud"]]
    if request.get("config"):
        cmd += ["--config", request["config"]]
    cmd += ["--out", tmp, "--json"]
    res = run_limited(cmd, timeout_s, memory_mb)
    fail = classify_process_failure(res)
    result = None if fail else parse_json_output(res.stdout)
    if fail is None:
        if res.rc != 0:
            kind = "bad_input" if res.rc == 2 else "generation_failed"
            fail = (kind, _tail(res.stderr) or (result or {}).get("message", ""))
        elif result is None:
            fail = ("bad_output", _tail(res.stdout, 300))
        elif not os.path.exists(tmp):
            fail = ("bad_output", f"generate reported success but wrote no {tmp}")
    if fail is not None:
        if os.path.exists(tmp):
            os.remove(tmp)
        return None, fail
    os.replace(tmp, pcd)
    result["out"] = pcd
    doc = {"request": request, "result": result, "gen_wall_s": res.wall_s}
    fileio.atomic_write(side, json.dumps(doc, indent=1, sort_keys=True))
    doc["file"] = pcd
    return doc, None


def failed_map_record(spec, status, message):
    return {"map_type": spec["type"], "map_index": spec.get("index"), "map_seed": spec["seed"],
            "status": status, "message": message,
            "params": {"request": {k: v for k, v in spec.items() if k != "index"}}}


def map_record(spec, doc):
    """maps-table columns from a generate sidecar."""
    r = doc["result"]
    ecs = r.get("ecs") or {}
    request = doc["request"]
    return {
        "map_type": spec["type"], "map_index": spec.get("index"), "map_seed": spec["seed"],
        "status": "ok", "message": None,
        "params": {"request": request, "parameters": r.get("parameters")},
        "density": ecs.get("density"), "clutter": ecs.get("clutter"),
        "structure": ecs.get("structure"), "occupied": ecs.get("occupied"),
        "voxels": ecs.get("voxels"), "max_free_distance": ecs.get("max_free_distance"),
        "resolution": ecs.get("resolution"), "robot_radius": ecs.get("robot_radius"),
        "origin": ecs.get("origin") or DEFAULT_ORIGIN, "size": ecs.get("size") or DEFAULT_SIZE,
        "start": r.get("start"), "goal": r.get("goal"), "file": doc["file"],
        "points": r.get("points"), "attempts": r.get("attempts"),
        "gen_wall_s": doc.get("gen_wall_s"), "info": r.get("info"),
    }


def generate_task(task):
    """Worker entry point for one map: {cli, spec, cache_dir, timeout_s, memory_mb}."""
    spec = task["spec"]
    request = {k: v for k, v in spec.items() if k != "index"}
    doc, fail = ensure_map(task["cli"], request, task["cache_dir"], task["timeout_s"],
                           task.get("memory_mb"))
    if fail is not None:
        return failed_map_record(spec, fail[0], fail[1])
    rec = map_record(spec, doc)
    if not (isinstance(rec["start"], list) and isinstance(rec["goal"], list)):
        return failed_map_record(spec, "bad_output", "generate printed no start/goal")
    return rec


# --------------------------------------------------------------------------------------------
# Episodes.


def _vec(v):
    return ",".join(repr(float(x)) for x in v)


def _write_config(cache_dir, config_hash, text):
    path = os.path.join(cache_dir, "configs", f"{config_hash}.yaml")
    try:
        with open(path) as f:
            if f.read() == text:
                return path
    except OSError:
        pass
    fileio.atomic_write(path, text)
    return path


def episode_task(cli, map_row, request, combo, seed, fly, cache_dir, timeout_s, memory_mb,
                 store_trajectory=False):
    """A picklable description of one episode."""
    def js(v):
        return json.loads(v) if isinstance(v, str) else v

    return {
        "cli": cli,
        "map": {"id": map_row["id"], "type": map_row["map_type"], "seed": map_row["map_seed"],
                "file": map_row["file"], "request": request, "origin": js(map_row["origin"]),
                "size": js(map_row["size"]), "start": js(map_row["start"]),
                "goal": js(map_row["goal"])},
        "frontend": combo.frontend, "backend": combo.backend, "seed": seed,
        "params": combo.params, "config_yaml": combo.config_yaml,
        "config_hash": combo.config_hash, "fly": fly, "cache_dir": cache_dir,
        "timeout_s": timeout_s, "memory_mb": memory_mb, "store_trajectory": store_trajectory,
    }


def plan_command(task, map_file, config_file):
    m = task["map"]
    cmd = [task["cli"], "plan", "--map", map_file, "--origin", _vec(m["origin"]),
           "--size", _vec(m["size"]), "--start", _vec(m["start"]), "--goal", _vec(m["goal"]),
           "--frontend", task["frontend"], "--backend", task["backend"],
           "--seed", str(task["seed"])]
    if config_file:
        cmd += ["--config", config_file]
    if task["fly"]:
        cmd.append("--fly")
    cmd.append("--json")
    return cmd


def _base_record(task):
    return {"frontend": task["frontend"], "backend": task["backend"], "seed": task["seed"],
            "params": task.get("params") or {}, "mode": "batch", "worker": worker_name(),
            "created": db.now_iso()}


def error_record(task, status, message, res=None):
    rec = _base_record(task)
    rec.update(status=status, failed_stage="", message=message)
    if res is not None:
        rec.update(exit_code=res.rc, wall_s=res.wall_s, peak_rss_kb=res.peak_rss_kb)
    return rec


def _num(v):
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, (int, float)) and math.isfinite(v):
        return v
    return None


def _flag(v):
    return None if v is None else int(bool(v))


def record_from_plan(doc):
    """runs-table columns from one `plan --json` object (usable by a ROS orchestrator too)."""
    stages = doc.get("stages") or {}
    rec = {"status": str(doc.get("status", "")) or "bad_output"}
    fs = doc.get("failed_stage")
    if fs is None:
        fs = "" if rec["status"] == "success" else rec["status"].split(":")[0]
    rec["failed_stage"] = fs
    stats, messages = {}, []
    for s in db.STAGES:
        rec[f"{s}_status"] = None
        if s != "flight":
            rec[f"{s}_ms"] = None
        st = stages.get(s)
        if not isinstance(st, dict):
            continue
        rec[f"{s}_status"] = st.get("status")
        t = _num(st.get("time"))
        if s != "flight":
            rec[f"{s}_ms"] = None if t is None else 1000.0 * t
        if st.get("stats"):
            stats[s] = st["stats"]
        if st.get("message"):
            messages.append(f"{s}: {st['message']}")
    times = [rec.get(f"{s}_ms") for s in ("frontend", "corridor", "backend")]
    rec["total_ms"] = sum(t for t in times if t is not None) if any(
        t is not None for t in times) else None
    m = doc.get("metrics") or {}
    traj = doc.get("trajectory") or {}
    rec["traj_duration"] = _num(m.get("traj_duration", traj.get("duration")))
    rec["jerk_integral"] = _num(m.get("jerk_integral", traj.get("jerk_integral")))
    for k in ("path_length", "num_polytopes", "distance_to_goal", "max_speed", "max_acc"):
        rec[k] = _num(m.get(k))
    if rec["num_polytopes"] is None and isinstance(doc.get("corridor"), dict):
        rec["num_polytopes"] = len(doc["corridor"].get("polytopes") or []) or None
    rec["collision"] = _flag(m.get("collision"))
    for k in ("tracking_error_mean", "tracking_error_max", "energy_rpm3", "energy_wh",
              "flight_profile", "flight_duration", "crashed", "reached_goal"):
        rec[k] = None
    fl = doc.get("flight")
    if isinstance(fl, dict):
        rec["tracking_error_mean"] = _num(fl.get("tracking_error_mean"))
        rec["tracking_error_max"] = _num(fl.get("tracking_error_max"))
        rec["energy_rpm3"] = _num(fl.get("energy_rpm3"))
        rec["energy_wh"] = _num(fl.get("energy_wh"))
        rec["flight_profile"] = fl.get("profile") if isinstance(fl.get("profile"), str) else None
        rec["flight_duration"] = _num(fl.get("duration"))
        rec["crashed"] = _flag(fl.get("crashed"))
        rec["reached_goal"] = _flag(fl.get("reached_goal"))
        outcome = ("crashed" if fl.get("crashed") else "timeout" if fl.get("timed_out")
                   else "success" if fl.get("reached_goal") else "goal_not_reached")
        if rec.get("flight_status") in (None, "success"):
            rec["flight_status"] = outcome
        # A flown run succeeds only if it neither crashed nor missed the goal, whoever produced
        # the document (the CLI says so itself; the ROS orchestrator's plan status does not).
        if rec["status"] == "success" and outcome != "success":
            rec["status"] = f"flight:{outcome}"
            rec["failed_stage"] = "flight"
    # Both verdicts: the check (stage validation) and the independent verify.
    check, ver = rec.get("validation_status"), rec.get("verify_status")
    rec["verdicts_disagree"] = (None if check is None or ver is None
                                else int((check == "success") != (ver == "success")))
    vst = (stages.get("verify") or {}).get("stats") or {}
    rec["min_clearance"] = _num(m.get("min_clearance", vst.get("min_clearance")))
    rec["stats"] = stats
    msg = doc.get("message") or "; ".join(messages)
    rec["message"] = msg or None
    return rec


def _prepare(task):
    """(map file, config file or None) on this worker; raises OSError/RuntimeError."""
    cache_dir = writable_cache(task["cache_dir"])
    m = task["map"]
    map_file = m["file"]
    if not os.path.exists(map_file):
        # A worker without the client's file system regenerates the map (deterministic).
        doc, fail = ensure_map(task["cli"], m["request"], cache_dir, task["timeout_s"],
                               task.get("memory_mb"))
        if fail is not None:
            raise _MapUnavailable(f"{fail[0]}: {fail[1]}")
        map_file = doc["file"]
    cfg = (_write_config(cache_dir, task["config_hash"], task["config_yaml"])
           if task.get("config_yaml") else None)
    return map_file, cfg


class _MapUnavailable(RuntimeError):
    pass


def _run_record(task, doc):
    """The run record of one `plan --json` document (process fields added by the caller)."""
    rec = _base_record(task)
    rec.update(record_from_plan(doc))
    # Record what ran (plan --json "parameters": every section's effective values, the planners
    # read back after configure()), not what the sweep asked for.
    if isinstance(doc.get("parameters"), dict):
        rec["params"] = doc["parameters"]
    if task.get("store_trajectory"):
        rec["_trajectory"] = {"path": doc.get("path"), "corridor": doc.get("corridor"),
                              "trajectory": doc.get("trajectory")}
    return rec


def episode_task_run(task):
    """Worker entry point for one episode; always returns a run record."""
    try:
        map_file, cfg = _prepare(task)
    except _MapUnavailable as e:
        return error_record(task, "map_unavailable", str(e))
    except (OSError, RuntimeError) as e:
        return error_record(task, "error:setup", str(e))
    res = run_limited(plan_command(task, map_file, cfg), task["timeout_s"], task.get("memory_mb"))
    fail = classify_process_failure(res)
    if fail is not None:
        return error_record(task, fail[0], fail[1], res)
    doc = parse_json_output(res.stdout)
    if doc is None or not isinstance(doc.get("status"), str):
        if _looks_oom(res):
            return error_record(task, "oom", _tail(res.stderr), res)
        if res.rc == 2:
            return error_record(task, "bad_input", _tail(res.stderr) or _tail(res.stdout), res)
        return error_record(task, "bad_output" if res.rc in (0, 1) else f"error:exit{res.rc}",
                            _tail(res.stdout, 300) + " | " + _tail(res.stderr, 300), res)
    rec = _run_record(task, doc)
    rec.update(exit_code=res.rc, wall_s=res.wall_s, peak_rss_kb=res.peak_rss_kb)
    expected = 0 if rec["status"] == "success" else (1, 2)
    if (res.rc != expected) if isinstance(expected, int) else (res.rc not in expected):
        note = f"exit code {res.rc} does not match status {rec['status']}"
        rec["message"] = f"{rec['message']}; {note}" if rec.get("message") else note
    return rec


# --------------------------------------------------------------------------------------------
# Batches: a map's episodes in one process (`plan-batch`).
#
# One process per episode pays the process start, the cloud's loading and the map preparation
# (voxelise, distance field, collision grid, kd-tree: about 0.1-0.3 s here) every time. A
# batch pays them once per map and prints one `plan --json` line per episode. Isolation is
# kept: an episode that hangs is killed after its own timeout (the timeout between two
# lines), and every episode a batch did not report (crash, timeout, out of memory, bad output)
# is run again alone, so its record is exactly what the one-process-per-episode runner gives.


def batch_key(task):
    """Episodes with equal keys may share a process: same map (its row fixes the file, box,
    start and goal), flight flag and caps."""
    return (task["cli"], task["map"]["id"], bool(task["fly"]), task["cache_dir"],
            task["timeout_s"], task.get("memory_mb"))


def make_batches(tasks, size):
    """Lists of at most `size` episode tasks with equal batch_key, in the order of first
    appearance."""
    groups = {}
    for t in tasks:
        groups.setdefault(batch_key(t) if size > 1 else len(groups), []).append(t)
    return [g[i:i + size] for g in groups.values() for i in range(0, len(g), max(1, size))]


def batch_command(tasks, map_file, episodes_file):
    m = tasks[0]["map"]
    cmd = [tasks[0]["cli"], "plan-batch", "--map", map_file, "--origin", _vec(m["origin"]),
           "--size", _vec(m["size"]), "--start", _vec(m["start"]), "--goal", _vec(m["goal"]),
           "--episodes", episodes_file]
    if tasks[0]["fly"]:
        cmd.append("--fly")
    return cmd


def episode_batch_run(tasks):
    """Worker entry point for a list of episodes of one map; returns one record per task, in
    order. A single task runs as `plan`; several as one `plan-batch` process."""
    if len(tasks) == 1:
        return [episode_task_run(tasks[0])]
    try:
        specs = []
        for t in tasks:
            map_file, cfg = _prepare(t)  # the same map file for every task of the batch
            spec = {"frontend": t["frontend"], "backend": t["backend"], "seed": int(t["seed"])}
            if cfg:
                spec["config"] = cfg
            specs.append(spec)
        fd, episodes_file = tempfile.mkstemp(prefix="episodes_", suffix=".json",
                                             dir=os.path.join(writable_cache(tasks[0]["cache_dir"]),
                                                              "configs"))
        with os.fdopen(fd, "w") as f:
            json.dump(specs, f)
    except (OSError, RuntimeError):
        # Whatever went wrong, each episode alone records it the way it always has.
        return [episode_task_run(t) for t in tasks]
    try:
        timeout = tasks[0]["timeout_s"]
        res = run_limited(batch_command(tasks, map_file, episodes_file), timeout * len(tasks),
                          tasks[0].get("memory_mb"), line_timeout_s=timeout)
    finally:
        try:
            os.remove(episodes_file)
        except OSError:
            pass
    docs = {}
    for line in res.stdout.decode("utf-8", "replace").splitlines():
        line = line.strip()
        if not line.startswith("{"):
            continue
        try:
            doc = json.loads(line)
        except ValueError:
            continue
        i = doc.get("episode") if isinstance(doc, dict) else None
        if (isinstance(i, int) and 0 <= i < len(tasks) and isinstance(doc.get("status"), str)
                and isinstance(doc.get("episode_wall"), (int, float))):
            docs[i] = doc
    # The process start and the cloud's loading are shared: each reported episode's wall time is
    # its own (map preparation included when it built the map) plus an equal share of the rest.
    own = sum(d["episode_wall"] for d in docs.values())
    share = max(0.0, res.wall_s - own) / len(docs) if docs else 0.0
    records = []
    for i, t in enumerate(tasks):
        d = docs.get(i)
        if d is None:
            records.append(episode_task_run(t))
            continue
        rec = _run_record(t, d)
        # exit_code and peak_rss_kb are the batch process's.
        rec.update(exit_code=res.rc, wall_s=d["episode_wall"] + share,
                   peak_rss_kb=res.peak_rss_kb)
        records.append(rec)
    return records
