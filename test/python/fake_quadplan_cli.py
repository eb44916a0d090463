#!/usr/bin/python3
"""A stand-in for quadplan_cli (list / generate / plan) for testing the Python runner.

It follows the CLI contract in docs/benchmark.md: one JSON object on stdout, exit 0 on
success, 1 when a stage failed, 2 on bad input. Every number is a deterministic function of
the map (type, seed) and the episode (front-end, back-end, seed); no clocks, no randomness.

Misbehaviour on purpose, selected by the episode seed through the --config YAML:

    fake:
      crash: [3]            # SIGSEGV (os.kill)
      hang: [4]             # sleep for an hour
      oom: [5]              # allocate up to oom_mb MB (fails under an address-space cap)
      oom_mb: 4096
      bad_output: [6]       # prints garbage, exit 0
      bad_input: [7]        # exit 2 with a message
      fail: {8: "backend:validation_failed"}   # seed -> status
      gen_fail: [11]        # `generate` fails (exit 1) for these map seeds
      sleep_s: 0.0          # extra time per plan call
      success_scale: 1.0    # multiplies every success probability (tuning tests)
      rho_optimum: 20.0     # with gcopter.rho in the config: success peaks at this rho

Environment: FAKE_QP_CALL_LOG=file appends one line per call ("<sub> <args>");
FAKE_QP_FRONTENDS / FAKE_QP_BACKENDS override the registered names printed by `list`.
"""

import hashlib
import json
import math
import os
import signal
import sys
import time

MAZE_START = [-9.0, -4.0, 1.0]
MAZE_GOAL = [9.0, 4.0, 1.0]
ORIGIN = [-10.0, -5.0, 0.0]
SIZE = [20.0, 10.0, 5.0]
FRONTEND_P = {"jps": 0.97, "rrt_star": 0.93}
BACKEND_P = {"gcopter": 0.85, "altro": 0.8}


def u01(*parts):
    """Deterministic uniform number in [0, 1) from the parts."""
    h = hashlib.sha256("|".join(str(p) for p in parts).encode()).hexdigest()
    return int(h[:12], 16) / float(16 ** 12)


def die(msg, code=2):
    sys.stderr.write(f"fake_quadplan_cli: error: {msg}\n")
    sys.exit(code)


def parse(argv, flags=()):
    """Hand-rolled option parser like the C++ one: '--name value', values may start with '-'."""
    pos, opts = [], {}
    i = 0
    while i < len(argv):
        a = argv[i]
        if a.startswith("--"):
            name = a[2:]
            if name in flags:
                opts[name] = True
                i += 1
                continue
            if i + 1 >= len(argv):
                die(f"option --{name} needs a value")
            opts[name] = argv[i + 1]
            i += 2
        else:
            pos.append(a)
            i += 1
    return pos, opts


def vec(s, name):
    try:
        v = [float(x) for x in s.split(",")]
    except ValueError:
        die(f"--{name}: expected x,y,z, got '{s}'")
    if len(v) != 3 or not all(math.isfinite(x) for x in v):
        die(f"--{name}: expected three finite numbers, got '{s}'")
    return v


def load_config(opts):
    if "config" not in opts:
        return {}
    import yaml  # only when needed: keeps the fake's start-up fast

    try:
        with open(opts["config"]) as f:
            return yaml.safe_load(f) or {}
    except (OSError, yaml.YAMLError) as e:
        die(f"--config: {e}")


def seeds(fake, key):
    return {int(s) for s in fake.get(key, []) or []}


def cmd_list(opts):
    fe = os.environ.get("FAKE_QP_FRONTENDS", "jps,rrt_star").split(",")
    be = os.environ.get("FAKE_QP_BACKENDS", "gcopter,none").split(",")
    print(json.dumps({"frontends": fe, "backends": be, "corridors": ["ellipsoid"],
                      "map_types": ["maze", "obstacles", "real"]}))
    return 0


def cmd_generate(pos, opts):
    if not pos or pos[0] not in ("maze", "obstacles", "real"):
        die(f"unknown map type '{pos[0] if pos else ''}' (maze|obstacles|real)")
    mtype = pos[0]
    if "out" not in opts:
        die("--out FILE.pcd is required")
    seed = int(opts.get("seed", 0))
    p = float(opts["p"]) if "p" in opts else None
    if p is not None and not 0.0 <= p <= 1.0:
        die(f"--p must be in [0, 1], got {p}")
    cloud = opts.get("cloud")
    if mtype == "real":
        if not cloud:
            die("real maps need --cloud FILE")
        if not os.path.exists(cloud):
            die(f"--cloud: no such file {cloud}")
    fake = load_config(opts).get("fake", {})
    if seed in seeds(fake, "gen_fail"):
        sys.stderr.write("fake_quadplan_cli: no feasible start/goal after 50 attempts\n")
        return 1
    ident = (mtype, seed, p, os.path.basename(cloud) if cloud else "")
    base = {"maze": (0.15, 0.35), "obstacles": (0.02, 0.2), "real": (0.03, 0.12)}[mtype]
    density = base[0] + (base[1] - base[0]) * u01("density", *ident)
    if mtype == "maze" and p is not None:
        density *= 1.0 - 0.5 * p
    clutter = None if u01("empty", *ident) < 0.02 else 0.05 + 0.45 * u01("clutter", *ident)
    structure = 0.1 + 0.8 * u01("structure", *ident)
    if mtype == "maze":
        start, goal = list(MAZE_START), list(MAZE_GOAL)
    else:
        start = [-8.0 + u01("sx", *ident), -4.0 + 8 * u01("sy", *ident), 1.0 + u01("sz", *ident)]
        goal = [7.0 + u01("gx", *ident), -4.0 + 8 * u01("gy", *ident), 1.0 + u01("gz", *ident)]
    voxels = 200 * 100 * 50
    occupied = int(density * voxels)
    points = 5
    out = opts["out"]
    with open(out, "w") as f:
        f.write(f"# fake map {mtype} {seed} {density!r} {clutter!r}\n")
        f.write("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
        f.write(f"WIDTH {points}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {points}\nDATA ascii\n")
        for i in range(points):
            f.write(f"{i * 0.5} 0 1\n")
    doc = {
        "type": mtype, "seed": seed, "out": out, "points": points, "start": start,
        "goal": goal, "attempts": 1 + int(3 * u01("attempts", *ident)),
        "ecs": {"density": density, "clutter": clutter, "structure": structure,
                "occupied": occupied, "voxels": voxels, "max_free_distance":
                None if clutter is None else 0.2 / clutter, "resolution": 0.1,
                "robot_radius": 0.2, "origin": ORIGIN, "size": SIZE},
        "info": {"generator": "fake"},
        "parameters": {"p": p, "cloud": cloud},
    }
    print(json.dumps(doc))
    return 0


def read_map_header(path):
    try:
        with open(path) as f:
            first = f.readline().split()
    except OSError as e:
        die(f"--map: {e}")
    if len(first) < 6 or first[:3] != ["#", "fake", "map"]:
        die(f"--map: {path} is not a fake map")
    clutter = None if first[6] == "None" else float(first[6])
    return first[3], int(first[4]), float(first[5]), clutter


def stage(status, t, **stats):
    return {"status": status, "time": t, "message": "" if status == "success" else
            f"fake {status}", "stats": stats}


def cmd_plan(pos, opts):
    for k in ("map", "origin", "size", "start", "goal", "frontend", "backend", "seed"):
        if k not in opts:
            die(f"--{k} is required")
    origin, size = vec(opts["origin"], "origin"), vec(opts["size"], "size")
    start, goal = vec(opts["start"], "start"), vec(opts["goal"], "goal")
    del origin, size
    fe, be, seed = opts["frontend"], opts["backend"], int(opts["seed"])
    fes = os.environ.get("FAKE_QP_FRONTENDS", "jps,rrt_star").split(",")
    bes = os.environ.get("FAKE_QP_BACKENDS", "gcopter,none").split(",")
    if fe not in fes:
        die(f"unknown front-end '{fe}' (registered: {', '.join(fes)})")
    if be not in bes:
        die(f"unknown back-end '{be}' (registered: {', '.join(bes)})")
    mtype, mseed, density, clutter = read_map_header(opts["map"])
    cfg = load_config(opts)
    fake = cfg.get("fake", {}) or {}
    if fake.get("sleep_s"):
        time.sleep(float(fake["sleep_s"]))
    if seed in seeds(fake, "crash"):
        os.kill(os.getpid(), signal.SIGSEGV)
    if seed in seeds(fake, "hang"):
        time.sleep(3600)
    if seed in seeds(fake, "oom"):
        hog = []
        for _ in range(int(fake.get("oom_mb", 4096)) // 64):
            hog.append(bytearray(64 << 20))
    if seed in seeds(fake, "bad_output"):
        print("planner says hello {not json")
        return 0
    if seed in seeds(fake, "bad_input"):
        die("start is inside an obstacle")
    forced = {int(k): v for k, v in (fake.get("fail") or {}).items()}

    ep = (mtype, mseed, fe, seed)
    hardness = (clutter if clutter is not None else 0.0) + density
    scale = float(fake.get("success_scale", 1.0))
    rho = (cfg.get("gcopter") or {}).get("rho")
    if rho is not None and "rho_optimum" in fake:
        scale *= math.exp(-abs(math.log(float(rho) / float(fake["rho_optimum"]))))
    p_fe = FRONTEND_P.get(fe, 0.75) * (1.0 - 0.3 * hardness) * scale
    p_be = BACKEND_P.get(be, 0.7) * (1.0 - 0.3 * hardness) * scale
    doc = {"status": "success", "failed_stage": "", "frontend": fe, "backend": be, "seed": seed,
           "stages": {}, "path": [], "metrics": {}}
    fe_ok = u01("fe", *ep) < p_fe
    path_len = math.dist(start, goal) * (1.05 + 0.3 * u01("len", *ep))
    fe_t = 0.002 + 0.2 * u01("fet", *ep)
    doc["stages"]["frontend"] = stage("success" if fe_ok else "no_solution", fe_t,
                                      expansions=int(1000 * u01("exp", *ep)))
    if not fe_ok:
        doc.update(status="frontend:no_solution", failed_stage="frontend")
    else:
        doc["path"] = [start, [(a + b) / 2 for a, b in zip(start, goal)], goal]
        doc["metrics"]["path_length"] = path_len
    if fe_ok and be != "none":
        epb = ep + (be,)
        npoly = 2 + int(6 * u01("np", *epb))
        doc["stages"]["corridor"] = stage("success", 0.001 + 0.01 * u01("ct", *epb),
                                          polytopes=npoly)
        be_ok = u01("be", *epb) < p_be
        doc["stages"]["backend"] = stage("success" if be_ok else "not_converged",
                                         0.01 + 0.5 * u01("bet", *epb), iterations=int(
                                             200 * u01("it", *epb)))
        doc["corridor"] = {"polytopes": [{"A": [[1, 0, 0]], "b": [1.0]}] * npoly,
                           "time_windows": [[i, i + 1.0] for i in range(npoly)]}
        if not be_ok:
            doc.update(status="backend:not_converged", failed_stage="backend")
        else:
            dur = path_len / (2.0 + u01("v", *epb))
            doc["stages"]["validation"] = stage("success", 0.001)
            doc["trajectory"] = {"duration": dur, "jerk_integral": 2 + 4 * u01("j", *epb),
                                 "samples": [[0.0] + start + [0.0] * 6,
                                             [dur] + goal + [0.0] * 6]}
            doc["metrics"].update(
                traj_duration=dur, jerk_integral=doc["trajectory"]["jerk_integral"],
                num_polytopes=npoly, distance_to_goal=0.0, collision=False,
                max_speed=2.0 + u01("ms", *epb), max_acc=1.0 + u01("ma", *epb))
            if "fly" in opts:
                crashed = u01("crash", *epb) < 0.05
                doc["flight"] = {"tracking_error_mean": 0.01 + 0.03 * u01("te", *epb),
                                 "tracking_error_max": 0.05 + 0.1 * u01("tm", *epb),
                                 "energy_rpm3": 5e10 + 5e10 * u01("en", *epb),
                                 "crashed": crashed, "reached_goal": not crashed,
                                 "duration": dur + 0.5}
                if crashed:
                    doc.update(status="flight:crashed", failed_stage="flight")
    if seed in forced:
        st = forced[seed]
        doc["status"] = st
        doc["failed_stage"] = "" if st == "success" else st.split(":")[0]
    print(json.dumps(doc))
    return 0 if doc["status"] == "success" else 1


def main(argv):
    log = os.environ.get("FAKE_QP_CALL_LOG")
    if log:
        with open(log, "a") as f:
            f.write(" ".join(argv) + "\n")
    if not argv:
        die("usage: fake_quadplan_cli list|generate|plan ...")
    sub, rest = argv[0], argv[1:]
    if sub == "list":
        return cmd_list(parse(rest, ("json",))[1])
    if sub == "generate":
        pos, opts = parse(rest, ("json",))
        return cmd_generate(pos, opts)
    if sub == "plan":
        pos, opts = parse(rest, ("json", "fly"))
        return cmd_plan(pos, opts)
    die(f"unknown subcommand '{sub}'")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
