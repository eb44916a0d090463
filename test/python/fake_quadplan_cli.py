#!/usr/bin/python3
"""A fast stand-in for quadplan_cli (list / generate / plan / plan-batch) for testing the Python runner.

It does not invent an interface: what it accepts comes from the real CLI. `list --json` is the
real program's answer verbatim (planner names, map types and, when present, the parameter
schema); --config sections and keys are checked against it; the options, the seed parsing,
the exit codes (0 success, 1 a stage failed, 2 bad input with one `quadplan: error:` line), the
stages emitted (corridor, backend, validation and flight also for back-end `none`) and the
flight statuses (`flight:crashed`, `flight:goal_not_reached`) are the real CLI's.
test_fake_cli_matches_real.py runs both on the same inputs so the two cannot drift.

What it fakes: the planning itself. Every number is a deterministic function of the map
(type, seed) and the episode (front-end, back-end, seed); no clocks, no randomness.

The real CLI's schema: $FAKE_QP_SCHEMA (a file holding `quadplan_cli list --json`, written once
per test session by conftest.py), else the output of $QUADPLAN_CLI / the build's quadplan_cli.

Misbehaviour on purpose comes from a file named by $FAKE_QP_BEHAVIOUR (never from --config:
the real CLI would reject such a section, so the fake does too):

    crash: [3]            # episode seeds: SIGSEGV (os.kill)
    hang: [4]             # sleep for an hour
    oom: [5]              # allocate up to oom_mb MB (fails under an address-space cap)
    oom_mb: 4096
    bad_output: [6]       # prints garbage, exit 0
    bad_input: [7]        # exit 2 with a message
    fail: {8: "backend:validation_failed"}   # seed -> status
    flight_crash: [9]     # the flight crashes (status flight:crashed)
    gen_fail: [11]        # `generate` fails (exit 1) for these map seeds
    sleep_s: 0.0          # extra time per plan call
    success_scale: 1.0    # multiplies every success probability (tuning tests)
    optimum: {gcopter.time_weight: 20.0}  # success peaks where this --config value is

Environment: FAKE_QP_CALL_LOG=file appends one line per call ("<sub> <args>") and, for
plan-batch, one line per episode ("episode --map M --frontend F --backend B --seed S").
"""

import hashlib
import json
import math
import os
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
FRONTEND_P = {"jps": 0.97, "astar": 0.97, "rrt_star": 0.93}
BACKEND_P = {"gcopter": 0.85, "none": 0.95}
# The real CLI's option specs (src/cli/cmd_*.cpp): with a value, and flags.
OPTIONS = {
    "list": ((), ("json",)),
    "generate": (("seed", "p", "cloud", "config", "out"), ("json",)),
    "plan": (("map", "origin", "size", "resolution", "start", "goal", "frontend", "backend",
              "seed", "config", "samples-dt", "start-vel", "start-acc", "goal-vel"), ("json", "fly")),
    "plan-batch": (("map", "origin", "size", "resolution", "start", "goal", "samples-dt",
                    "start-vel", "start-acc", "goal-vel", "episodes"), ("fly",)),
}
# Parameter groups of `plan --config` besides the registered planners (PipelineConfig).
PLAN_SECTIONS = ("pipeline", "time_parametrization", "check", "limits", "vehicle", "tracker",
                 "flight")
# Top-level keys of `generate --config` (MapGenParams).
GENERATE_SECTIONS = ("box", "point_spacing", "maze", "obstacles", "real", "start_goal", "feasibility")


def u01(*parts):
    """Deterministic uniform number in [0, 1) from the parts."""
    h = hashlib.sha256("|".join(str(p) for p in parts).encode()).hexdigest()
    return int(h[:12], 16) / float(16 ** 12)


def die(msg, code=2):
    sys.stderr.write(f"quadplan: error: {msg}\n")
    sys.exit(code)


def real_cli():
    env = os.environ.get("QUADPLAN_CLI")
    if env:
        return env
    build = os.environ.get("QUADPLAN_BUILD_DIR", os.path.join(REPO, "build"))
    return os.path.join(build, "devel", "lib", "quadplan", "quadplan_cli")


def load_registry():
    """The real CLI's `list --json` (names, map types, parameter schema)."""
    path = os.environ.get("FAKE_QP_SCHEMA")
    try:
        if path:
            with open(path) as f:
                return json.load(f)
        out = subprocess.run([real_cli(), "list", "--json"], capture_output=True, timeout=60,
                             check=True).stdout
        return json.loads(out)
    except (OSError, ValueError, subprocess.SubprocessError) as e:
        die(f"fake_quadplan_cli: cannot read the real CLI's schema ({real_cli()} list --json, "
            f"or $FAKE_QP_SCHEMA): {e}")


def parse(sub, argv):
    """The real CLI's parser: '--name value' or '--name=value', values may start with '-'."""
    with_value, flags = OPTIONS[sub]
    pos, opts = [], {}
    i = 0
    while i < len(argv):
        a = argv[i]
        if len(a) > 2 and a.startswith("--"):
            name, eq, value = a[2:].partition("=")
            if name in flags:
                if eq:
                    die(f"option --{name} takes no value")
                opts[name] = True
            elif name in with_value:
                if not eq:
                    if i + 1 >= len(argv):
                        die(f"option --{name} needs a value")
                    i += 1
                    value = argv[i]
                opts[name] = value
            else:
                die(f"{sub}: unknown option or argument: --{name}")
        else:
            pos.append(a)
        i += 1
    return pos, opts


def number(opts, name, default=None):
    if name not in opts:
        return default
    try:
        v = float(opts[name])
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        die(f"--{name}: expected a number, got '{opts[name]}'")
    return v


def seed_of(opts):
    s = opts.get("seed", "0")
    if not s or not s.isdigit() or int(s) >= 2 ** 64:
        die(f"--seed: expected a non-negative integer, got '{s}'")
    return int(s)


def vec(opts, name, default=None):
    if name not in opts:
        return default
    s = opts[name]
    try:
        v = [float(x) for x in s.split(",")]
    except ValueError:
        v = []
    if len(v) != 3 or not all(math.isfinite(x) for x in v):
        die(f"--{name}: expected x,y,z (three finite numbers), got '{s}'")
    return v


def flatten(node, prefix=""):
    """{"a": {"b": 1}} -> {"a.b": 1}."""
    out = {}
    for k, v in node.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def check_value(where, spec, v):
    """One --config value against its schema entry (type, min/max, exclusive bounds, inf)."""
    t = spec.get("type")
    is_num = isinstance(v, (int, float)) and not isinstance(v, bool)
    if t in ("number", "int"):
        if not is_num or (t == "int" and float(v) != int(v)):
            die(f"config: {where}: expected {'an integer' if t == 'int' else 'a number'}, "
                f"got {v!r}")
        if math.isnan(v) or (math.isinf(v) and not spec.get("allow_inf", True)):
            die(f"config: {where}: must be finite (got {v})")
        lo, hi = spec.get("min"), spec.get("max")
        if lo is not None and (v <= lo if spec.get("min_exclusive") else v < lo):
            die(f"config: {where} must be {'>' if spec.get('min_exclusive') else '>='} {lo} "
                f"(got {v})")
        if hi is not None and (v >= hi if spec.get("max_exclusive") else v > hi):
            die(f"config: {where} must be {'<' if spec.get('max_exclusive') else '<='} {hi} "
                f"(got {v})")
    elif t == "bool" and not isinstance(v, bool):
        die(f"config: {where}: expected true or false, got {v!r}")
    elif t == "vec3" and not (isinstance(v, list) and len(v) == 3 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        die(f"config: {where}: expected [x, y, z], got {v!r}")
    elif t == "string" and not isinstance(v, str):
        die(f"config: {where}: expected a string, got {v!r}")


def nest(flat):
    out = {}
    for key, v in flat.items():
        node = out
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = v
    return out


def effective_parameters(registry, cfg, sections):
    """What plan --json records under "parameters": the schema's defaults with --config over
    them, for the parameter groups and the planners that ran."""
    schema = registry.get("schema") or {}
    out = {}
    for sec in sections:
        flat = {k: spec.get("default") for k, spec in (schema.get(sec) or {}).items()}
        flat.update(flatten(cfg.get(sec) or {}))
        out[sec] = nest(flat)
    return out


def load_config(opts, registry, sections):
    """--config YAML checked as the real CLI checks it: known sections and, with the schema,
    known keys within range."""
    if "config" not in opts:
        return {}
    import yaml  # only when needed: keeps the fake's start-up fast

    path = opts["config"]
    if os.path.isdir(path):
        die(f"cannot read config '{path}': is a directory")
    try:
        with open(path) as f:
            docs = list(yaml.safe_load_all(f))
    except (OSError, yaml.YAMLError) as e:
        die(f"cannot read config '{path}': {e}")
    if len(docs) > 1:
        die(f"config '{path}': more than one YAML document")
    cfg = docs[0] if docs else None
    if cfg is None:
        return {}
    if not isinstance(cfg, dict):
        die("config: expected a mapping")
    planners = set(registry.get("frontends", [])) | set(registry.get("backends", [])) | set(
        registry.get("corridors", []))
    planners.discard("none")
    schema = registry.get("schema") or {}
    if sections is PLAN_SECTIONS:
        # The real CLI's schema names every --config section of `plan` (parameter groups and
        # planners); without one (an older CLI) the fixed groups and the registered planners.
        allowed = set(schema) if schema else set(sections) | planners
    else:
        allowed = set(sections)
    for key, val in cfg.items():
        if key not in allowed:
            die(f"config: unknown section '{key}' (not a parameter group or a registered "
                "planner)")
        spec = schema.get(key)
        if not isinstance(spec, dict) or not isinstance(val, dict):
            continue
        for sub, v in flatten(val).items():
            # A vector parameter is one key; a nested group may be flattened in the schema.
            s = spec.get(sub)
            if s is None:
                parts = sub.split(".")
                for n in range(len(parts) - 1, 0, -1):
                    s = spec.get(".".join(parts[:n]))
                    if s is not None:
                        break
            if s is None:
                die(f"config: {key}: unknown parameter '{sub}'")
            if isinstance(s, dict) and "type" in s:
                check_value(f"{key}.{sub}", s, v)
    return cfg


def behaviour():
    path = os.environ.get("FAKE_QP_BEHAVIOUR")
    if not path or not os.path.exists(path):
        return {}
    import yaml

    with open(path) as f:
        return yaml.safe_load(f) or {}


def seeds(fake, key):
    return {int(s) for s in fake.get(key, []) or []}


def cmd_list(registry, opts):
    if opts.get("json"):
        print(json.dumps(registry, indent=2))
    else:
        for k, v in registry.items():
            if isinstance(v, list):
                print(f"{k}: " + " ".join(v))
    return 0


def cmd_generate(registry, pos, opts):
    types = registry.get("map_types", ["maze", "obstacles", "real"])
    if len(pos) != 1:
        die(f"generate: expected one map type ({'|'.join(types)})")
    mtype = pos[0]
    if "out" not in opts:
        die("generate: --out FILE.pcd is required")
    cfg = load_config(opts, registry, GENERATE_SECTIONS)
    seed = seed_of(opts)
    p = number(opts, "p")
    if p is not None and not 0.0 <= p <= 1.0:
        die(f"generate: maze.p must be in [0, 1], got {p}")
    if mtype not in types:
        die(f"generate {mtype}: unknown map type '{mtype}' (known: {', '.join(types)})")
    cloud = opts.get("cloud") or (cfg.get("real") or {}).get("cloud")
    if mtype == "real":
        if not cloud:
            die("generate real: --cloud FILE is required")
        if not os.path.exists(cloud):
            die(f"cannot open '{cloud}': no such file")
    if seed in seeds(behaviour(), "gen_fail"):
        die(f"generate {mtype}: no feasible start/goal after 50 attempts", 1)
    box = cfg.get("box") or {}
    origin = [float(x) for x in box.get("origin", [-10.0, -5.0, 0.0])]
    size = [float(x) for x in box.get("size", [20.0, 10.0, 5.0])]
    res = float(box.get("resolution", 0.1))
    ident = (mtype, seed, p, os.path.basename(cloud) if cloud else "")
    base = {"maze": (0.15, 0.35), "obstacles": (0.02, 0.2), "real": (0.03, 0.12)}[mtype]
    density = base[0] + (base[1] - base[0]) * u01("density", *ident)
    if mtype == "maze" and p is not None:
        density *= 1.0 - 0.5 * p
    clutter = 0.05 + 0.45 * u01("clutter", *ident)
    structure = 0.1 + 0.8 * u01("structure", *ident)

    def at(fx, fy, fz):
        return [o + s * f for o, s, f in zip(origin, size, (fx, fy, fz))]

    start = at(0.05 + 0.05 * u01("sx", *ident), 0.1 + 0.8 * u01("sy", *ident),
               0.2 + 0.2 * u01("sz", *ident))
    goal = at(0.9 + 0.05 * u01("gx", *ident), 0.1 + 0.8 * u01("gy", *ident),
              0.2 + 0.2 * u01("gz", *ident))
    voxels = int(round(size[0] / res)) * int(round(size[1] / res)) * int(round(size[2] / res))
    occupied = int(density * voxels)
    points = 5
    out = opts["out"]
    with open(out, "w") as f:
        f.write(f"# fake map {mtype} {seed} {density!r} {clutter!r}\n")
        f.write("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
        f.write(f"WIDTH {points}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {points}\nDATA ascii\n")
        for i in range(points):
            f.write(f"{origin[0] + i * 0.5} {origin[1]} {origin[2] + 1}\n")
    doc = {
        "type": mtype, "seed": seed, "out": out, "points": points, "start": start,
        "goal": goal, "attempts": 1 + int(3 * u01("attempts", *ident)),
        "ecs": {"density": density, "clutter": clutter, "structure": structure,
                "occupied": occupied, "voxels": voxels, "max_free_distance": 0.2 / clutter,
                "resolution": res, "robot_radius": 0.2, "origin": origin, "size": size},
        "info": {"generator": 0.0},
        "parameters": {mtype: {"p": p} if mtype == "maze" else {}},
    }
    if opts.get("json"):
        print(json.dumps(doc, indent=2))
    else:
        print(f"{mtype} seed {seed}: {points} points -> {out}")
    return 0


def read_map_header(path):
    try:
        with open(path) as f:
            first = f.readline().split()
    except OSError as e:
        die(f"cannot open '{path}': {e.strerror.lower() if e.strerror else e}")
    if len(first) < 7 or first[:3] != ["#", "fake", "map"]:
        die(f"{path}: not a map written by fake_quadplan_cli")
    return first[3], int(first[4]), float(first[5]), float(first[6])


def stage(status, t, message="", **stats):
    return {"status": status, "time": t, "message": message, "stats": stats}


def cmd_plan(registry, pos, opts):
    if pos:
        die(f"plan: unexpected argument '{pos[0]}'")
    for k in ("map", "start", "goal", "frontend"):
        if k not in opts:
            die(f"plan: --{k} is required")
    cfg = load_config(opts, registry, PLAN_SECTIONS)
    vec(opts, "origin")
    vec(opts, "size")
    number(opts, "resolution")
    start, goal = vec(opts, "start"), vec(opts, "goal")
    seed = seed_of(opts)
    samples_dt = number(opts, "samples-dt", 0.01)
    if not samples_dt > 0.0:
        die("--samples-dt must be positive")
    fe, be = opts["frontend"], opts.get("backend", "none")
    fes = registry.get("frontends", [])
    bes = [b for b in registry.get("backends", []) if b != "none"]
    if fe not in fes:
        die(f"plan: unknown front-end '{fe}' (known: {', '.join(fes)})")
    if be != "none" and be not in bes:
        die(f"plan: unknown back-end '{be}' (known: {', '.join(bes)}, none)")
    mtype, mseed, density, clutter = read_map_header(opts["map"])
    fake = behaviour()
    if fake.get("sleep_s"):
        time.sleep(float(fake["sleep_s"]))
    if seed in seeds(fake, "crash"):
        os.kill(os.getpid(), signal.SIGSEGV)
    if seed in seeds(fake, "hang"):
        time.sleep(3600)
    if seed in seeds(fake, "oom"):
        hog = bytearray(int(fake.get("oom_mb", 4096)) << 20)  # one allocation: fails at once
        del hog
    if seed in seeds(fake, "bad_output"):
        print("planner says hello {not json")
        return 0
    if seed in seeds(fake, "bad_input"):
        die("plan: start is inside an obstacle")
    forced = {int(k): v for k, v in (fake.get("fail") or {}).items()}

    ep = (mtype, mseed, fe, seed)
    hardness = clutter + density
    scale = float(fake.get("success_scale", 1.0))
    flat = flatten(cfg)
    for key, best in (fake.get("optimum") or {}).items():
        if key in flat:
            scale *= math.exp(-abs(math.log(float(flat[key]) / float(best))))
    p_fe = FRONTEND_P.get(fe, 0.75) * (1.0 - 0.3 * hardness) * scale
    p_be = BACKEND_P.get(be, 0.7) * (1.0 - 0.3 * hardness) * scale
    doc = {"status": "success", "failed_stage": "", "frontend": fe, "backend": be, "seed": seed,
           "start": start, "goal": goal, "start_velocity": [0.0, 0.0, 0.0],
           "start_acceleration": [0.0, 0.0, 0.0], "goal_velocity": [0.0, 0.0, 0.0],
           "stages": {}, "path": [], "path_times": [],
           "map_preparation": {"load": 0.001, "voxelise": 0.002, "distance_field": 0.004,
                               "collision_grid": 0.003, "point_index": 0.002, "total": 0.012},
           "corridor": {"polytopes": [], "time_windows": []},
           "metrics": {"path_length": 0.0, "num_polytopes": 0, "distance_to_goal": None}}
    if registry.get("schema"):
        corridor = ((cfg.get("pipeline") or {}).get("corridor") or
                    (registry["schema"].get("pipeline", {}).get("corridor") or {}).get("default"))
        ran = list(PLAN_SECTIONS) + [fe, corridor] + ([be] if be != "none" else [])
        doc["parameters"] = effective_parameters(registry, cfg, [x for x in ran if x])

    def failed(stage_name, status):
        doc.update(status=f"{stage_name}:{status}", failed_stage=stage_name)

    fe_ok = u01("fe", *ep) < p_fe
    path_len = math.dist(start, goal) * (1.05 + 0.3 * u01("len", *ep))
    doc["stages"]["frontend"] = stage("success" if fe_ok else "no_solution",
                                      0.002 + 0.2 * u01("fet", *ep),
                                      "" if fe_ok else "no path within the budget",
                                      expansions=int(1000 * u01("exp", *ep)))
    if not fe_ok:
        failed("frontend", "no_solution")
    else:
        doc["path"] = [start, [(a + b) / 2 for a, b in zip(start, goal)], goal]
        doc["path_times"] = [0.0, path_len / 4.0, path_len / 2.0]
        doc["metrics"].update(path_length=path_len, distance_to_goal=0.0)
        epb = ep + (be,)
        npoly = 2 + int(6 * u01("np", *epb))
        # The real pipeline builds the corridor for back-end `none` too (the timed reference
        # is flown as it is, but the corridor stage still runs).
        doc["stages"]["corridor"] = stage("success", 0.001 + 0.01 * u01("ct", *epb),
                                          polytopes=npoly)
        doc["corridor"] = {"polytopes": [{"A": [[1, 0, 0]], "b": [1.0]}] * npoly,
                           "time_windows": [[i, i + 1.0] for i in range(npoly)]}
        doc["metrics"]["num_polytopes"] = npoly
        be_ok = u01("be", *epb) < p_be
        doc["stages"]["backend"] = stage(
            "success" if be_ok else "not_converged",
            (0.01 + 0.5 * u01("bet", *epb)) if be != "none" else 1e-5,
            "" if be_ok else "no feasible trajectory", iterations=int(200 * u01("it", *epb)))
        if not be_ok:
            failed("backend", "not_converged")
        else:
            dur = path_len / (2.0 + u01("v", *epb))
            n = max(1, int(math.floor(dur / samples_dt + 1e-9)))
            samples = [[dur * i / n] + [a + (b - a) * i / n for a, b in zip(start, goal)] +
                       [0.0] * 6 for i in range(n + 1)]
            doc["stages"]["validation"] = stage("success", 0.001, samples=len(samples))
            clearance = 0.3 + 0.5 * u01("cl", *epb)
            doc["stages"]["verify"] = stage(
                "success", 0.005, "ok", disagrees_with_check=0.0, max_arc_step=0.006,
                min_clearance=clearance, min_floor_clearance=0.5, samples=len(samples))
            doc["trajectory"] = {"duration": dur, "jerk_integral": 2 + 4 * u01("j", *epb),
                                 "kind": "polynomial", "pieces": npoly,
                                 "samples_dt": samples_dt, "samples": samples}
            doc["metrics"].update(
                traj_duration=dur, jerk_integral=doc["trajectory"]["jerk_integral"],
                collision=False, max_speed=2.0 + u01("ms", *epb), max_acc=1.0 + u01("ma", *epb),
                min_clearance=clearance, verdicts_disagree=False)
            if opts.get("fly"):
                profile = (cfg.get("flight") or {}).get("profile") or "mocap"
                crashed = u01("crash", *epb) < 0.05 or seed in seeds(fake, "flight_crash")
                reached = not crashed and u01("reach", *epb) < 0.98
                doc["flight"] = {"tracking_error_mean": 0.01 + 0.03 * u01("te", *epb),
                                 "tracking_error_max": 0.05 + 0.1 * u01("tm", *epb),
                                 "energy_rpm3": 5e10 + 5e10 * u01("en", *epb),
                                 "energy_wh": 0.5 + 0.5 * u01("wh", *epb),
                                 "mean_power_w": 250.0 + 50.0 * u01("pw", *epb),
                                 "profile": profile,
                                 "disturbance": dict((cfg.get("flight") or {}).get(profile) or {}),
                                 "crashed": crashed,
                                 "crash_reason": "collision with the map" if crashed else "",
                                 "reached_goal": reached, "duration": dur + 0.5,
                                 "flight_time": dur + 1.0}
                doc["stages"]["flight"] = stage(
                    "success", 0.01, "crashed: collision with the map" if crashed else "")
                if crashed:
                    failed("flight", "crashed")
                elif not reached:
                    failed("flight", "goal_not_reached")
    if seed in forced:
        st = forced[seed]
        doc["status"] = st
        doc["failed_stage"] = "" if st == "success" else st.split(":")[0]
    if opts.get("json"):
        print(json.dumps(doc))
    else:
        print(f"status: {doc['status']}")
    return 0 if doc["status"] == "success" else 1


def cmd_plan_batch(registry, pos, opts):
    """The real plan-batch: every episode checked first, then one plan --json line each (with
    episode, map_shared and episode_wall), flushed as it is done."""
    import contextlib
    import io

    if "episodes" not in opts:
        die("plan-batch: --episodes is required")
    try:
        with open(opts["episodes"]) as f:
            spec = json.load(f)
    except (OSError, ValueError):
        die(f"plan-batch: cannot read --episodes {opts['episodes']}")
    if not isinstance(spec, list) or not spec:
        die("plan-batch: --episodes must hold a non-empty JSON array")
    fes = registry.get("frontends", [])
    bes = [b for b in registry.get("backends", []) if b != "none"]
    for i, e in enumerate(spec):
        where = f"plan-batch: episode {i}: "
        if not isinstance(e, dict) or not isinstance(e.get("frontend"), str):
            die(where + 'needs a "frontend" name')
        if e["frontend"] not in fes:
            die(where + f"plan: unknown front-end '{e['frontend']}'")
        if e.get("backend", "none") != "none" and e["backend"] not in bes:
            die(where + f"plan: unknown back-end '{e['backend']}'")
    base = {k: v for k, v in opts.items() if k != "episodes"}
    log = os.environ.get("FAKE_QP_CALL_LOG")
    for i, e in enumerate(spec):
        if log:  # one line per episode too: tests count episodes, whatever the process layout
            with open(log, "a") as f:
                f.write(f"episode --map {opts['map']} --frontend {e['frontend']} --backend "
                        f"{e.get('backend', 'none')} --seed {e.get('seed', 0)}\n")
        one = dict(base, frontend=e["frontend"], backend=e.get("backend", "none"),
                   seed=str(e.get("seed", 0)), json=True)
        if e.get("config"):
            one["config"] = e["config"]
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            cmd_plan(registry, pos, one)
        doc = json.loads(buf.getvalue())
        # No clocks in the fake: an episode's wall time is the sum of its stage times.
        doc.update(episode=i, map_shared=i > 0,
                   episode_wall=sum(st["time"] for st in doc["stages"].values()))
        print(json.dumps(doc), flush=True)
    return 0


def main(argv):
    log = os.environ.get("FAKE_QP_CALL_LOG")
    if log:
        with open(log, "a") as f:
            f.write(" ".join(argv) + "\n")
    if not argv or argv[0] not in OPTIONS:
        die(f"unknown command '{argv[0] if argv else ''}'")
    sub = argv[0]
    pos, opts = parse(sub, argv[1:])
    registry = load_registry()
    if sub == "list":
        return cmd_list(registry, opts)
    if sub == "generate":
        return cmd_generate(registry, pos, opts)
    if sub == "plan-batch":
        return cmd_plan_batch(registry, pos, opts)
    return cmd_plan(registry, pos, opts)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
