"""The real C++ CLI (build/devel/lib/quadplan/quadplan_cli) as users call it: generate and ecs,
option parsing with negative numbers, determinism, and bad input (one-line error, exit 2)."""
import hashlib
import json
import math
import os
import struct
import subprocess

import pytest

from conftest import REAL_CLI as CLI, REPO, require_real_cli


@pytest.fixture(autouse=True)
def _built():
    require_real_cli()  # $QUADPLAN_BUILD_DIR's quadplan_cli; in CI a failure when missing


def cli(*args):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=120)


def sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def write_xyz(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write(" ".join(repr(float(v)) for v in r) + "\n")


@pytest.mark.parametrize("kind", ["maze", "obstacles"])
def test_generate_is_deterministic_by_seed(tmp_path, kind):
    a, b, c = tmp_path / "a.pcd", tmp_path / "b.pcd", tmp_path / "c.pcd"
    for out, seed in ((a, 7), (b, 7), (c, 8)):
        r = cli("generate", kind, "--seed", seed, "--out", out)
        assert r.returncode == 0, r.stderr
    assert sha(a) == sha(b)
    assert sha(a) != sha(c)


def test_generate_json_fields_and_maze_start_goal(tmp_path):
    r = cli("generate", "maze", "--seed", 3, "--p", "0.2", "--out", tmp_path / "m.pcd", "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert j["seed"] == 3 and j["type"] == "maze"
    assert j["start"] == [-9.0, -4.0, 1.0] and j["goal"] == [9.0, 4.0, 1.0]
    for k in ("density", "clutter", "structure", "occupied", "voxels"):
        assert k in j["ecs"]
    assert j["parameters"]["maze"]["p"] == pytest.approx(0.2)
    # The ECS of the written file equals the one reported at generation.
    e = json.loads(cli("ecs", tmp_path / "m.pcd", "--json").stdout)
    assert e["occupied"] == j["ecs"]["occupied"]
    assert e["clutter"] == pytest.approx(j["ecs"]["clutter"])


def test_negative_numbers_are_values(tmp_path):
    path = tmp_path / "p.xyz"
    write_xyz(path, [(-9.95, -4.95, 0.05), (0.05, 0.05, 0.05)])
    outs = []
    for args in (["--origin", "-10,-5,0", "--size", "20,10,5"],
                 ["--origin=-10,-5,0", "--size=20,10,5"], []):
        r = cli("ecs", path, *args, "--json")
        assert r.returncode == 0, r.stderr
        outs.append(json.loads(r.stdout))
    assert outs[0]["occupied"] == outs[1]["occupied"] == outs[2]["occupied"] == 2
    # A box that excludes both points: they are dropped and counted.
    r = cli("ecs", path, "--origin", "-1,-1,-1", "--size", "0.5,0.5,0.5", "--json")
    j = json.loads(r.stdout)
    assert j["occupied"] == 0 and j["points_outside"] == 2 and j["clutter"] == 0.0


def test_empty_cloud_is_an_empty_map(tmp_path):
    path = tmp_path / "empty.xyz"
    path.write_text("# no points\n")
    r = cli("ecs", path, "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert j["density"] == 0.0 and j["structure"] == 0.0 and j["clutter"] == 0.0


def test_non_finite_points_dropped_and_counted(tmp_path):
    path = tmp_path / "nan.bin"
    with open(path, "wb") as f:
        for p in ((0.05, 0.05, 0.05), (math.nan, 0, 0), (0, math.inf, 0)):
            f.write(struct.pack("<4f", *p, 0.0))
    r = cli("ecs", path, "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert j["occupied"] == 1 and j["points_non_finite"] == 2


@pytest.mark.parametrize("args,needle", [
    (["ecs", "/nonexistent/x.pcd"], "no such file"),
    (["ecs", "ZEROBYTE.pcd"], "ZEROBYTE"),
    (["ecs", "BAD.foo"], "foo"),
    (["ecs", "OK.xyz", "--resolution", "0"], "resolution"),
    (["ecs", "OK.xyz", "--robot-radius", "-1"], "radius"),
    (["ecs", "OK.xyz", "--origin", "1,2"], "origin"),
    (["ecs", "OK.xyz", "--size", "1e6,1e6,1e3"], "too large"),
    (["ecs", "OK.xyz", "--bogus"], "unknown option"),
    (["generate", "maze", "--p", "1.5", "--out", "X.pcd"], "[0, 1]"),
    (["generate", "volcano", "--out", "X.pcd"], "volcano"),
    (["generate", "maze", "--seed", "-3", "--out", "X.pcd"], "seed"),
    (["generate", "real", "--out", "X.pcd"], "cloud"),
    (["generate", "maze"], "--out"),
])
def test_bad_input_one_line_error_exit_2(tmp_path, args, needle):
    (tmp_path / "ZEROBYTE.pcd").write_bytes(b"")
    (tmp_path / "BAD.foo").write_text("1 2 3\n")
    write_xyz(tmp_path / "OK.xyz", [(0, 0, 1)])
    args = [str(tmp_path / a) if a in ("ZEROBYTE.pcd", "BAD.foo", "OK.xyz", "X.pcd") else a
            for a in args]
    r = cli(*args)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = [l for l in r.stderr.splitlines() if l.startswith("quadplan: error:")]
    assert len(lines) == 1, r.stderr
    assert needle in lines[0]


# --- parameters: one file, a schema, what ran is what is recorded (issue 9 §5, 10.3/4/7/8) ---

import shutil  # noqa: E402

import yaml  # noqa: E402

PIPELINE_YAML = os.path.join(REPO, "config", "pipeline.yaml")


def schema():
    r = cli("list", "--json")
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)["schema"]


def flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def same_value(a, b):
    if isinstance(a, str) and isinstance(b, (int, float)) and not isinstance(b, bool):
        a, b = b, a
    if isinstance(b, str) and b in (".inf", "-.inf"):
        return isinstance(a, float) and math.isinf(a) and (a > 0) == (b == ".inf") or a == b
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == pytest.approx(b, rel=1e-12, abs=0)
    return a == b


@pytest.mark.parametrize("sub", ["generate", "ecs", "plan", "plan-batch", "list", "config"])
def test_every_subcommand_has_help(sub):
    r = cli(sub, "--help")
    assert r.returncode == 0, r.stderr
    assert "--help" in r.stdout and r.stderr == ""
    assert len(r.stdout.splitlines()) >= 3


def test_schema_lists_every_section_with_types_ranges_units():
    s = schema()
    for sec in ("pipeline", "time_parametrization", "check", "limits", "vehicle", "tracker",
                "flight", "jps", "astar", "rrt_star", "ellipsoid", "gcopter"):
        assert sec in s, sec
    tb = s["rrt_star"]["time_budget"]
    assert tb["type"] == "number" and tb["unit"] == "s" and tb["default"] == 0.2
    assert tb["min"] == 0 and tb["min_exclusive"] and tb["description"]
    assert s["gcopter"]["time_weight"]["min"] == 0
    assert s["gcopter"]["max_piece_length"]["default"] == ".inf"
    assert s["gcopter"]["max_iterations"]["type"] == "int"
    assert s["pipeline"]["grid.origin"]["type"] == "vec3"  # nested keys: dotted
    assert "rho" not in s["gcopter"]


def test_schema_ranges_are_what_validation_enforces(tmp_path):
    """Every stated bound of a planner section: just outside is refused by the CLI (exit 2,
    naming the key), the bound itself (if inclusive) is accepted."""
    s = schema()
    checked = 0
    for sec in ("jps", "astar", "rrt_star", "ellipsoid", "gcopter", "time_parametrization"):
        for key, e in s[sec].items():
            if e["type"] not in ("int", "number") or "." in key:
                continue
            for bound, sign in (("min", -1), ("max", 1)):
                if e[bound] is None:
                    continue
                step = 1 if e["type"] == "int" else max(1e-6, abs(e[bound]) * 1e-3)
                bad = e[bound] + sign * (0 if e[f"{bound}_exclusive"] else step)
                cfg = tmp_path / "c.yaml"
                cfg.write_text(yaml.safe_dump({sec: {key: bad}}))
                r = cli("config", "--config", cfg)
                assert r.returncode == 2, (sec, key, bad, r.stderr)
                assert key in r.stderr, r.stderr
                checked += 1
                if not e[f"{bound}_exclusive"]:
                    cfg.write_text(yaml.safe_dump({sec: {key: e[bound]}}))
                    r = cli("config", "--config", cfg)
                    if r.returncode != 0:  # a cross-field rule may still refuse it
                        assert key not in r.stderr.split(":")[-1], r.stderr
    assert checked >= 30


def test_pipeline_yaml_equals_the_struct_defaults():
    """config/pipeline.yaml has every key of every section at the struct default (the speed
    limit is stated once: limits.v_max is pipeline.limits.v_max)."""
    s = schema()
    with open(PIPELINE_YAML) as f:
        doc = yaml.safe_load(f)
    assert set(doc) == set(s)
    for sec, keys in s.items():
        got = flatten(doc[sec] or {})
        want = {k: e["default"] for k, e in keys.items()}
        if sec == "limits":
            want.pop("v_max")
        assert set(got) == set(want), (sec, set(got) ^ set(want))
        for k, v in want.items():
            assert same_value(got[k], v), (sec, k, got[k], v)
    # ... and it is exactly what `config --defaults` generates.
    r = cli("config", "--defaults")
    with open(PIPELINE_YAML) as f:
        assert r.stdout == f.read()


def maze_map(tmp_path):
    out = tmp_path / "m.pcd"
    r = cli("generate", "maze", "--seed", 3, "--out", out, "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    return out, ",".join(map(str, j["start"])), ",".join(map(str, j["goal"]))


def plan(tmp_path, *extra, env=None):
    m, start, goal = maze_map(tmp_path)
    return subprocess.run([CLI, "plan", "--map", m, "--start", start, "--goal", goal,
                           "--frontend", "jps", "--json", *map(str, extra)],
                          capture_output=True, text=True, timeout=300,
                          env={**os.environ, **(env or {})})


def test_editing_pipeline_yaml_changes_the_plan(tmp_path):
    base = plan(tmp_path)
    assert base.returncode == 0, base.stderr
    cfg_dir = tmp_path / "config"
    shutil.copytree(os.path.join(REPO, "config"), cfg_dir)
    text = (cfg_dir / "pipeline.yaml").read_text()
    doc = yaml.safe_load(text)
    assert doc["pipeline"]["limits"]["v_max"] == 3
    doc["pipeline"]["limits"]["v_max"] = 1.5
    (cfg_dir / "pipeline.yaml").write_text(yaml.safe_dump(doc))
    slow = plan(tmp_path, env={"QUADPLAN_CONFIG_DIR": str(cfg_dir)})
    assert slow.returncode == 0, slow.stderr
    a, b = json.loads(base.stdout), json.loads(slow.stdout)
    assert b["trajectory"]["duration"] > 1.2 * a["trajectory"]["duration"]
    assert a["parameters"]["pipeline"]["limits"]["v_max"] == 3
    assert b["parameters"]["pipeline"]["limits"]["v_max"] == 1.5
    # A --config file is merged over it: one key changes, the rest stays.
    over = tmp_path / "over.yaml"
    over.write_text("jps:\n  heuristic: euclidean\n")
    c = plan(tmp_path, "--config", over, env={"QUADPLAN_CONFIG_DIR": str(cfg_dir)})
    j = json.loads(c.stdout)
    assert j["parameters"]["jps"]["heuristic"] == "euclidean"
    assert j["parameters"]["pipeline"]["limits"]["v_max"] == 1.5


def test_plan_records_the_parameters_that_ran(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("jps:\n  max_expansions: 1000000\ntime_parametrization:\n  max_jerk: 7\n")
    r = plan(tmp_path, "--config", cfg, "--backend", "gcopter")
    j = json.loads(r.stdout)
    p = j["parameters"]
    assert p["jps"]["max_expansions"] == 1000000 and p["jps"]["heuristic"] == "octile"
    assert p["time_parametrization"]["max_jerk"] == 7
    assert p["gcopter"]["time_weight"] == 20 and "ellipsoid" in p
    assert "rrt_star" not in p and "astar" not in p  # only what ran


def test_config_errors_are_bad_input(tmp_path):
    m, start, goal = maze_map(tmp_path)
    multi = tmp_path / "multi.yaml"
    multi.write_text("pipeline:\n  inflation: 0.1\n---\nrrt_star:\n  time_budget: 1\n")
    neg = tmp_path / "neg.yaml"
    neg.write_text("rrt_star:\n  time_budget: -1\n")
    typo = tmp_path / "typo.yaml"
    typo.write_text("gcopter:\n  rho: 30\n")
    cases = [
        # 10.3: a directory
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
          "--config", tmp_path], "directory"),
        (["generate", "maze", "--out", tmp_path / "x.pcd", "--config", tmp_path], "directory"),
        # 10.8: several YAML documents
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
          "--config", multi], "documents"),
        (["generate", "maze", "--out", tmp_path / "x.pcd", "--config", multi], "documents"),
        # 10.7: a planner section is validated before the run, whichever planner runs
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "rrt_star",
          "--config", neg], "time_budget"),
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
          "--config", neg], "time_budget"),
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
          "--config", typo], "rho"),
        # 10.4: sizes a number multiplies
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
          "--samples-dt", "1e-9"], "1e-4"),
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
          "--size", "1e4,1e4,1e3"], "too large"),
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
          "--resolution", "1e-4"], "too large"),
        (["plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
          "--bogus"], "unknown option"),
        (["plan", "--map", m], "required"),
    ]
    for args, needle in cases:
        r = cli(*args)
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        lines = [l for l in r.stderr.splitlines() if l.startswith("quadplan: error:")]
        assert len(lines) == 1 and needle in lines[0], (args, r.stderr)


def test_sample_count_is_bounded_before_allocating(tmp_path):
    cfg = tmp_path / "slow.yaml"
    cfg.write_text("pipeline:\n  limits: {v_max: 0.05}\n")
    r = plan(tmp_path, "--config", cfg, "--samples-dt", "1e-4")
    assert r.returncode == 2, r.stderr
    assert "limit is 1e6" in r.stderr and r.stdout == ""


def test_plan_negative_vector_options(tmp_path):
    m, start, goal = maze_map(tmp_path)
    outs = []
    for origin in (["--origin", "-10,-5,0"], ["--origin=-10,-5,0"]):
        r = cli("plan", "--map", m, "--start", start, "--goal", goal, "--frontend", "jps",
                *origin, "--json")
        assert r.returncode == 0, r.stderr
        outs.append(json.loads(r.stdout)["path"])
    assert outs[0] == outs[1]


def test_sweep_and_tune_are_validated_against_the_schema(tmp_path, capsys):
    from quadplan_py import sweep as sweep_mod, tune
    bad = tmp_path / "sweep.yaml"
    bad.write_text(yaml.safe_dump({"maps": {"maze": {"count": 1}}, "combos": ["jps+gcopter"],
                                   "combo_params": {"jps+gcopter": {"gcopter": {"rho": 30}}}}))
    rc = sweep_mod.main(["--config", str(bad), "--cli", CLI, "--out", str(tmp_path / "r.db")])
    err = capsys.readouterr().err
    assert rc == 2 and "gcopter.rho" in err and "quadplan: error:" in err
    assert not list(tmp_path.rglob("*.pcd"))  # refused before any map was generated
    bad.write_text(yaml.safe_dump({"maps": {"maze": {"count": 1}}, "combos": ["rrt_star+none"],
                                   "planner_config": {"rrt_star": {"time_budget": -1}}}))
    rc = sweep_mod.main(["--config", str(bad), "--cli", CLI, "--out", str(tmp_path / "r.db")])
    assert rc == 2 and "time_budget" in capsys.readouterr().err
    for params, needle in (("gcopter.rho=1:100:log", "gcopter.rho"),
                           ("gcopter.time_weight=-5:100", "-5"),
                           ("gcopter.max_iterations=1:100", ":int")):
        rc = tune.main(["--combo", "jps+gcopter", "--params", params, "--trials", "1",
                        "--maps", "maze:1", "--cli", CLI, "--out", str(tmp_path / "b.yaml")])
        err = capsys.readouterr().err
        assert rc == 2 and needle in err, err
    assert not (tmp_path / "b.yaml").exists()


# --- issue 10 items 5, 6, 12 ------------------------------------------------------------------


def test_ecs_box_not_a_multiple_of_the_resolution_is_rounded_up(tmp_path):
    path = tmp_path / "cube.xyz"
    write_xyz(path, [(0.01 * i, 0.01 * j, 0.01 * k)
                     for i in range(16) for j in range(16) for k in range(16)])  # 0 .. 0.15 m
    r = cli("ecs", path, "--origin", "0,0,0", "--size", "0.15,0.15,0.15", "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert j["density"] == pytest.approx(1.0) and j["density"] <= 1.0  # was 2.37
    assert j["size"] == pytest.approx([0.2, 0.2, 0.2])
    assert j["size_requested"] == pytest.approx([0.15, 0.15, 0.15]) and j["box_rounded"]
    assert j["points_outside"] == 0 and j["voxels"] == 8
    assert "not a multiple" in r.stderr
    r = cli("ecs", path, "--origin", "0,0,0", "--size", "0.2,0.2,0.2", "--json")
    j = json.loads(r.stdout)
    assert not j["box_rounded"] and j["size"] == pytest.approx([0.2, 0.2, 0.2])


def test_generate_real_refuses_to_overwrite_its_input(tmp_path):
    src = tmp_path / "s.pcd"
    r = cli("generate", "obstacles", "--seed", 3, "--out", src)
    assert r.returncode == 0, r.stderr
    before = sha(src)
    os.link(src, tmp_path / "hard.pcd")
    os.symlink(src, tmp_path / "sym.pcd")
    for out in (src, tmp_path / "." / "s.pcd", tmp_path / "hard.pcd", tmp_path / "sym.pcd"):
        r = cli("generate", "real", "--cloud", src, "--seed", 2, "--out", out)
        assert r.returncode == 2, (out, r.stderr)
        lines = [l for l in r.stderr.splitlines() if l.startswith("quadplan: error:")]
        assert len(lines) == 1 and "is the input cloud" in lines[0], r.stderr
        assert sha(src) == before
    r = cli("generate", "real", "--cloud", src, "--seed", 2, "--out", tmp_path / "crop.pcd")
    assert r.returncode == 0, r.stderr
    assert sha(src) == before
    assert sorted(os.listdir(tmp_path)) == ["crop.pcd", "hard.pcd", "s.pcd", "sym.pcd"]


def test_loader_messages(tmp_path):
    big = tmp_path / "big.xyz"
    big.write_text("0.05 0.05 0.05\n1e309 0 0\n")
    r = cli("ecs", big, "--json")
    assert r.returncode == 0, r.stderr
    assert "not finite" in r.stderr and "fewer than 3 numbers" not in r.stderr
    assert json.loads(r.stdout)["points_non_finite"] == 1
    csv = tmp_path / "h.csv"
    csv.write_text("x,y,z\n0.05,0.05,0.05\n")
    r = cli("ecs", csv, "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["occupied"] == 1


def test_plan_altro_prints_knot_trajectory_samples(tmp_path):
    r = plan(tmp_path, "--backend", "altro", "--samples-dt", "0.05")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert j["status"] == "success", j["status"]
    t = j["trajectory"]
    assert t["kind"] == "knots"
    n = int(round(t["duration"] / 0.05)) + 1
    assert abs(len(t["samples"]) - n) <= 1
    assert all(len(row) == len(t["samples"][0]) for row in t["samples"])
    assert all(math.isfinite(x) for row in t["samples"] for x in row)


# Keys of a plan document that are clocks or depend on the process layout.
TIMING = ("time", "cpu_time", "load", "voxelise", "distance_field", "collision_grid",
          "point_index", "total")


def _untimed(node):
    if isinstance(node, dict):
        return {k: _untimed(v) for k, v in node.items()
                if k not in TIMING and not k.endswith("_time")}
    if isinstance(node, list):
        return [_untimed(v) for v in node]
    return node


def test_plan_batch_prints_what_plan_prints(tmp_path):
    """Episodes in one plan-batch process: each line is the plan --json document of that
    episode alone (clocks aside), the map is prepared once unless the config changes it."""
    m, start, goal = maze_map(tmp_path)
    inflated = tmp_path / "inflated.yaml"
    inflated.write_text("pipeline:\n  inflation: 0.15\n")
    episodes = [{"frontend": "jps", "backend": "gcopter", "seed": 1},
                {"frontend": "astar", "backend": "none", "seed": 2},
                {"frontend": "jps", "backend": "none", "seed": 3, "config": str(inflated)}]
    spec = tmp_path / "episodes.json"
    spec.write_text(json.dumps(episodes))
    common = ["--map", m, "--start", start, "--goal", goal]
    r = subprocess.run([CLI, "plan-batch", *map(str, common), "--episodes", spec],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    lines = [json.loads(l) for l in r.stdout.splitlines()]
    assert [l["episode"] for l in lines] == [0, 1, 2]
    assert [l["map_shared"] for l in lines] == [False, True, False]
    assert all(l["episode_wall"] > 0 for l in lines)
    for e, got in zip(episodes, lines):
        extra = ["--config", e["config"]] if "config" in e else []
        one = subprocess.run([CLI, "plan", *map(str, common), "--frontend", e["frontend"],
                              "--backend", e["backend"], "--seed", str(e["seed"]), "--json",
                              *extra], capture_output=True, text=True, timeout=300)
        want = json.loads(one.stdout)
        for k in ("episode", "map_shared", "episode_wall"):
            got.pop(k)
        assert _untimed(got) == _untimed(want), e


@pytest.mark.parametrize("content, needle", [
    ("[]", "non-empty JSON array"),
    ("{not json", "non-empty JSON array"),
    ('[{"backend": "gcopter"}]', 'episode 0: needs a "frontend"'),
    ('[{"frontend": "jps"}, {"frontend": "nope"}]', "episode 1: plan: unknown front-end 'nope'"),
    ('[{"frontend": "jps", "seed": -1}]', "integer >= 0"),
    ('[{"frontend": "jps", "colour": 1}]', 'unknown key "colour"'),
    ('[{"frontend": "jps", "config": "/nonexistent.yaml"}]', "episode 0: "),
])
def test_plan_batch_bad_episodes_fail_before_anything_runs(tmp_path, content, needle):
    m, start, goal = maze_map(tmp_path)
    spec = tmp_path / "episodes.json"
    spec.write_text(content)
    r = cli("plan-batch", "--map", m, "--start", start, "--goal", goal, "--episodes", spec)
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith("quadplan: error: ") and needle in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = cli("plan-batch", "--map", m, "--start", start, "--goal", goal, "--episodes",
            tmp_path / "missing.json")
    assert r.returncode == 2 and "cannot read --episodes" in r.stderr
