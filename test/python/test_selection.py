"""ECS-driven planner selection (issue #18): training recovers a known rule, the tie order,
the hysteresis switches exactly once from open space into a maze, the model file is checked,
and bad inputs give one error line and exit 2."""
import json
import os
import subprocess

import numpy as np
import pytest
import yaml

from conftest import REPO, require_real_cli
from quadplan_py import db, selection

SCRIPT = os.path.join(REPO, "scripts", "quadplan_recommend.py")
TWO_REGIMES = os.path.join(REPO, "test", "data", "selector_two_regimes.yaml")
SHIPPED = os.path.join(REPO, "config", "selector_model.yaml")

# The known rule of the synthetic database: (combination, success(density, clutter,
# structure), compute ms). astar+gcopter always succeeds but is the slowest, so it must never
# be recommended by the kNN model (ties go to compute time).
RULE = [
    ("jps+gcopter", lambda d, c, s: d < 0.1, 10.0),
    ("astar+gcopter", lambda d, c, s: True, 50.0),
    ("rrt_star+altro", lambda d, c, s: d >= 0.1, 20.0),
]


def synthetic_db(path, n=80, seed=0, rule=RULE):
    rng = np.random.default_rng(seed)
    conn = db.connect(str(path))
    e = db.get_or_create_experiment(conn, "synthetic", "synthetic", "", REPO, "none")
    for i in range(n):
        d, c, s = rng.uniform(0, 0.2), rng.uniform(0, 0.3), rng.uniform(0, 0.9)
        mid = db.upsert_map(conn, e, {"map_type": "obstacles", "map_index": i, "map_seed": 1000 + i,
                                      "status": "ok", "density": d, "clutter": c,
                                      "structure": s})
        for combo, ok, ms in rule:
            fe, be = combo.split("+")
            db.insert_run(conn, e, mid, {
                "frontend": fe, "backend": be, "seed": 1,
                "status": "success" if ok(d, c, s) else "frontend:no_solution",
                "total_ms": ms, "traj_duration": 10.0}, commit=False)
    conn.commit()
    conn.close()
    return str(path)


def run(*args):
    """The entry point as `scripts/quadplan recommend` runs it (a subprocess)."""
    return subprocess.run(["/usr/bin/python3", SCRIPT, *args], capture_output=True, text=True,
                          timeout=120)


class Ran:
    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def run_here(capsys, *args):
    """selection.main in this process (no interpreter and scikit-learn start per call)."""
    capsys.readouterr()
    try:
        rc = selection.main(list(args))
    except SystemExit as e:  # argparse's errors
        rc = e.code
    out = capsys.readouterr()
    return Ran(rc, out.out, out.err)


def one_error_line(p):
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert len(lines) == 1 and lines[0].startswith("quadplan: error: recommend: "), p.stderr
    return lines[0]


@pytest.mark.parametrize("method", ["knn", "logistic"])
def test_training_recovers_the_rule(tmp_path, method):
    table = selection.load_table(synthetic_db(tmp_path / "r.db", n=300))
    assert table["combos"] == sorted(c for c, _, _ in RULE)
    # prior_maps 0: plain neighbour means, so that the specialists' ties with the always
    # successful astar+gcopter go to compute time (the shrinkage is tested on its own below).
    model = selection.train(table, method, prior_maps=0.0)
    pr = selection.Predictor(selection.check_model(model))
    rng = np.random.default_rng(7)
    checked = specialist = wrong = 0
    for _ in range(200):
        x = [rng.uniform(0, 0.2), rng.uniform(0, 0.3), rng.uniform(0, 0.9)]
        if abs(x[0] - 0.1) < 0.03:  # near the boundary either answer is fair
            continue
        p = pr.success(x)
        wrong += any((p[combo] > 0.5) != ok(*x) for combo, ok, _ in RULE)
        best = pr.recommend(x)["combo"]
        assert dict((c, ok) for c, ok, _ in RULE)[best](*x), (method, x, p)
        specialist += best == ("jps+gcopter" if x[0] < 0.1 else "rrt_star+altro")
        checked += 1
    assert checked > 100
    # The logistic boundary is a plane, so it recovers the rule exactly; kNN averages
    # neighbours that the two irrelevant indices scatter, a few points near the boundary.
    assert wrong <= (0 if method == "logistic" else 0.05 * checked), (wrong, checked)
    if method == "knn":
        # Where both succeed the faster specialist wins the tie (astar+gcopter is slower); a
        # neighbour across the boundary makes the always-successful one the safer choice.
        assert specialist > 0.8 * checked, (specialist, checked)
    # Stats are the medians of the runs.
    assert model["stats"]["astar+gcopter"]["median_compute_ms"] == 50.0
    assert model["stats"]["astar+gcopter"]["success_rate"] == 1.0


def test_ties_break_on_compute_then_trajectory_time():
    m = {"version": 1, "method": "knn", "features": list(selection.FEATURES),
         "scaling": {"mean": [0, 0, 0], "scale": [1, 1, 1]}, "knn": {"k": 1},
         "combos": ["a+x", "b+x", "c+x"],
         "stats": {"a+x": {"median_compute_ms": 30.0, "median_traj_duration_s": 5.0},
                   "b+x": {"median_compute_ms": 10.0, "median_traj_duration_s": 9.0},
                   "c+x": {"median_compute_ms": 10.0, "median_traj_duration_s": 7.0}},
         "training_maps": [{"type": "t", "seed": 1, "ecs": [0, 0, 0],
                            "success": {"a+x": 1.0, "b+x": 1.0, "c+x": 1.0}}]}
    rec = selection.Predictor(selection.check_model(m)).recommend([0.1, 0.1, 0.1])
    assert [r["combo"] for r in rec["ranking"]] == ["c+x", "b+x", "a+x"]


def test_knn_shrinkage_prefers_the_reliable_combination_where_neighbours_tie():
    # fast+x succeeded on the two maps near the query and failed on the two far ones; safe+x
    # succeeded everywhere but is slower. Plain neighbour means tie at 1.0 and the faster one
    # wins; shrunk toward each combination's training rate, safe+x wins.
    def model(prior_maps):
        maps = [([0.0, 0, 0], 1.0), ([0.1, 0, 0], 1.0), ([5.0, 0, 0], 0.0), ([5.1, 0, 0], 0.0)]
        return {"version": 1, "method": "knn", "features": list(selection.FEATURES),
                "scaling": {"mean": [0, 0, 0], "scale": [1, 1, 1]},
                "knn": {"k": 2, "prior_maps": prior_maps}, "combos": ["fast+x", "safe+x"],
                "stats": {"fast+x": {"success_rate": 0.5, "median_compute_ms": 10.0},
                          "safe+x": {"success_rate": 1.0, "median_compute_ms": 50.0}},
                "training_maps": [{"type": "t", "seed": i, "ecs": e,
                                   "success": {"fast+x": ok, "safe+x": 1.0}}
                                  for i, (e, ok) in enumerate(maps)]}

    q = [0.05, 0.0, 0.0]
    plain = selection.Predictor(selection.check_model(model(0.0)))
    assert plain.success(q) == {"fast+x": 1.0, "safe+x": 1.0}
    assert plain.recommend(q)["combo"] == "fast+x"
    shrunk = selection.Predictor(selection.check_model(model(1.0)))
    p = shrunk.success(q)
    assert p["fast+x"] == pytest.approx((2 + 0.5) / 3) and p["safe+x"] == 1.0
    assert shrunk.recommend(q)["combo"] == "safe+x"
    legacy = model(0.0)
    del legacy["knn"]["prior_maps"]  # models written before the key: plain means
    assert selection.Predictor(selection.check_model(legacy)).success(q) == plain.success(q)
    with pytest.raises(selection.SelectionError, match="prior_maps"):
        selection.check_model(model(-1.0))


def test_evaluation_counts_selected_fixed_and_oracle(tmp_path):
    specialists = [r for r in RULE if r[0] != "astar+gcopter"]
    table = selection.load_table(synthetic_db(tmp_path / "r.db", n=150, rule=specialists))
    tr, te = selection.split_table(table, 0.3)
    assert 25 < len(te["maps"]) < 75 and len(tr["maps"]) + len(te["maps"]) == 150
    model = selection.train(tr, "knn")
    ev = selection.evaluate(model, te["maps"])
    held = {(m["type"], m["seed"]) for m in te["maps"]}
    assert not held & {(t["type"], t["seed"]) for t in model["training_maps"]}
    low = sum(m["ecs"][0] < 0.1 for m in te["maps"]) / len(te["maps"])
    # Exactly one specialist succeeds per map: the oracle is 100 %, the fixed ones split it.
    assert ev["oracle"] == 1.0
    assert ev["fixed"]["jps+gcopter"] == pytest.approx(low)
    assert ev["fixed"]["rrt_star+altro"] == pytest.approx(1 - low)
    # The baseline is the specialist that won on the training maps, scored on the held-out.
    train_low = sum(m["ecs"][0] < 0.1 for m in tr["maps"]) / len(tr["maps"])
    assert ev["best_fixed"] == ("jps+gcopter" if train_low > 0.5 else "rrt_star+altro")
    assert ev["best_fixed"] == selection.best_fixed_of(model)
    assert ev["best_fixed_rate"] == ev["fixed"][ev["best_fixed"]] < 0.8
    assert ev["hindsight_best_rate"] == max(low, 1 - low)
    assert ev["selected"] >= 0.9 > ev["best_fixed_rate"]
    d = ev["selector_minus_best_fixed"]
    assert d["maps"] == len(te["maps"]) and d["mean"] == pytest.approx(
        ev["selected"] - ev["best_fixed_rate"])
    assert d["wins"] > d["losses"] and d["ci95"][0] > 0 and d["sign_p"] < 0.01


def test_paired_statistics_of_selector_minus_baseline():
    d = selection.paired_stats([1, 1, 1, 0, 0, -1])
    assert (d["wins"], d["losses"], d["maps"]) == (3, 1, 6)
    assert d["mean"] == pytest.approx(2 / 6)
    assert d["sign_p"] == pytest.approx(2 * 5 / 16)  # P(X <= 1 | 4 maps, 1/2), two-sided
    assert d["ci95"][0] < d["mean"] < d["ci95"][1]
    assert selection.paired_stats([1, 1, 1, 0, 0, -1]) == d  # seeded bootstrap
    tie = selection.paired_stats([0, 0, 0])
    assert tie["sign_p"] == 1.0 and tie["ci95"] == [0.0, 0.0]


def test_default_model_is_found_in_an_install_space(tmp_path):
    """catkin and colcon install quadplan_py into <prefix>/lib/python3/dist-packages and
    config/ into <prefix>/share/quadplan/config: the default --model is the installed one."""
    prefix = tmp_path / "install"
    module = prefix / "lib" / "python3" / "dist-packages" / "quadplan_py" / "selection.py"
    module.parent.mkdir(parents=True)
    module.write_text("")
    assert "share" not in selection.config_dir(str(module), env={})
    (prefix / "share" / "quadplan" / "config").mkdir(parents=True)
    assert selection.config_dir(str(module), env={}) == str(
        prefix / "share" / "quadplan" / "config")
    assert selection.config_dir(str(module), env={"QUADPLAN_CONFIG_DIR": "/x"}) == "/x"
    # In the source tree (and the devel space, which imports the source) it is config/.
    assert selection.config_dir(env={}) == os.path.join(REPO, "config")
    assert selection.DEFAULT_MODEL == SHIPPED or os.environ.get("QUADPLAN_CONFIG_DIR")


def test_model_file_round_trip_and_the_committed_two_regime_model(tmp_path):
    """test/data/selector_two_regimes.yaml (the rostest's model) is what training on the
    two-regime rule gives: regenerate it with this function if the format changes."""
    model = two_regime_model(tmp_path)
    p = tmp_path / "m.yaml"
    selection.save_model(model, str(p))
    assert selection.load_model(str(p)) == model
    assert selection.load_model(TWO_REGIMES) == model, \
        "regenerate test/data/selector_two_regimes.yaml: two_regime_model() changed"


def two_regime_model(tmp_path, out=None):
    """Open space (density < 0.03): jps+gcopter succeeds; denser: only rrt_star+gcopter."""
    rule = [("jps+gcopter", lambda d, c, s: d < 0.03, 5.0),
            ("rrt_star+gcopter", lambda d, c, s: d >= 0.03, 200.0)]
    rng = np.random.default_rng(3)
    conn = db.connect(str(tmp_path / "two.db"))
    e = db.get_or_create_experiment(conn, "two", "two", "", REPO, "none")
    for i in range(40):
        d = rng.uniform(0, 0.2) if i % 2 else rng.uniform(0, 0.03)  # half of them open
        c, s = min(0.3, 1.5 * d) + rng.uniform(0, 0.02), min(0.9, 7 * d) + rng.uniform(0, 0.05)
        mid = db.upsert_map(conn, e, {"map_type": "synthetic", "map_index": i, "map_seed": i,
                                      "status": "ok", "density": d, "clutter": c,
                                      "structure": s})
        for combo, ok, ms in rule:
            fe, be = combo.split("+")
            db.insert_run(conn, e, mid, {"frontend": fe, "backend": be, "seed": 1,
                                         "status": "success" if ok(d, c, s) else "frontend:timeout",
                                         "total_ms": ms, "traj_duration": 10.0})
    conn.close()
    model = selection.train(selection.load_table(str(tmp_path / "two.db")), "knn", k=3,
                            source={"database": "test_selection.two_regime_model"})
    return json.loads(json.dumps(model))  # plain types, as YAML reads them back


def composite_cloud(cli, tmp_path):
    """Open for x < 0, a maze (seed 3, p = 0.1) for x >= 0, as an .xyz file."""
    maze = tmp_path / "maze.xyz"
    subprocess.run([cli, "generate", "maze", "--seed", "3", "--p", "0.1", "--out", str(maze)],
                   check=True, capture_output=True, timeout=120)
    pts = np.loadtxt(maze, ndmin=2)
    half = pts[pts[:, 0] >= 0.0]
    out = tmp_path / "open_then_maze.xyz"
    np.savetxt(out, half, fmt="%.3f")
    return str(out), len(half)


def test_selector_switches_exactly_once_from_open_space_into_a_maze(tmp_path):
    cli = require_real_cli()
    cloud, n = composite_cloud(cli, tmp_path)
    assert n > 10000
    model = selection.check_model(two_regime_model(tmp_path))
    sw = selection.HysteresisSwitch(selection.Predictor(model), margin=0.2, agreements=2)
    choices, switches = [], 0
    for x in np.arange(-8.0, 8.01, 1.0):  # fake odometry along the map's x axis at z = 1 m
        # The window the ECS node uses: 10 x 10 x 5 m around the vehicle, clipped to the box.
        lo = np.maximum([x - 5, -5, 0], [-10, -5, 0])
        hi = np.minimum([x + 5, 5, 5], [10, 5, 5])
        e = json.loads(subprocess.run(
            [cli, "ecs", cloud, "--json", "--origin=" + ",".join(map(str, lo)),
             "--size=" + ",".join(map(str, hi - lo))],
            check=True, capture_output=True, text=True, timeout=60).stdout)
        switched, _, _ = sw.update(selection.ecs_vector(e))
        switches += switched
        choices.append(sw.current)
    assert choices[0] == "jps+gcopter" and choices[-1] == "rrt_star+gcopter", choices
    assert switches == 2  # the initial choice and exactly one switch
    first_maze = choices.index("rrt_star+gcopter")
    assert all(c == "rrt_star+gcopter" for c in choices[first_maze:]), choices


def test_hysteresis_needs_the_margin_and_consecutive_agreements(tmp_path):
    model = selection.check_model(two_regime_model(tmp_path))
    pr = selection.Predictor(model)
    open_, maze = [0.0, 0.0, 0.0], [0.15, 0.25, 0.9]
    sw = selection.HysteresisSwitch(pr, margin=0.1, agreements=3)
    assert sw.update(open_)[0] and sw.current == "jps+gcopter"
    # Alternating inputs never give 3 agreements in a row.
    for x in [maze, open_, maze, maze, open_, maze, open_]:
        assert not sw.update(x)[0]
    assert [sw.update(maze)[0] for _ in range(3)] == [False, False, True]
    assert sw.current == "rrt_star+gcopter"
    # A margin above any possible gain never switches.
    sw = selection.HysteresisSwitch(pr, margin=1.5, agreements=1)
    sw.update(open_)
    assert not any(sw.update(maze)[0] for _ in range(5))


# ---------------------------------------------------------------------------------------------
# The command line: recommendation output and bad inputs.


def test_recommend_from_the_ecs_and_a_generated_map(tmp_path):
    cli = require_real_cli()
    model = tmp_path / "m.yaml"
    m = two_regime_model(tmp_path)
    selection.save_model(m, str(model))
    p = run("--model", str(model), "--cli", cli, "--ecs", "0.0,0.0,0.0", "--json")
    assert p.returncode == 0, p.stderr
    rec = json.loads(p.stdout)
    # Its 3 neighbours succeeded, shrunk toward its training rate by one map.
    rate = m["stats"]["jps+gcopter"]["success_rate"]
    assert rec["combo"] == "jps+gcopter"
    assert rec["predicted_success"] == pytest.approx((3 + rate) / 4)
    assert len(rec["evidence"]) == 5 and rec["evidence"][0]["succeeded"] == ["jps+gcopter"]
    p = run("--model", str(model), "--cli", cli, "--type", "maze", "--seed", "3")
    assert p.returncode == 0, p.stderr
    assert "recommended: rrt_star+gcopter" in p.stdout and "nearest training maps" in p.stdout


def test_bad_inputs_give_one_error_line_and_exit_2(tmp_path, capsys):
    cli = require_real_cli()

    def R(*args):
        return run_here(capsys, *args)

    # The entry point itself (exit status of the process).
    assert "no such results database" in one_error_line(
        run("--train", str(tmp_path / "none.db"), "--out", str(tmp_path / "o"), "--cli", cli))
    empty = tmp_path / "empty.db"
    db.connect(str(empty)).close()
    assert "no runs" in one_error_line(R("--train", str(empty), "--out", str(tmp_path / "o"),
                                           "--cli", cli))
    good = synthetic_db(tmp_path / "r.db", n=20)
    assert "unknown combination(s) warp+gcopter" in one_error_line(
        R("--train", good, "--out", str(tmp_path / "o"), "--cli", cli,
            "--combos", "jps+gcopter,warp+gcopter"))
    model = tmp_path / "m.yaml"
    assert R("--train", good, "--out", str(model), "--cli", cli).returncode == 0
    assert "unknown combination(s) sst+none" in one_error_line(
        R("--model", str(model), "--cli", cli, "--ecs", "0.1,0.1,0.1", "--combos", "sst+none"))
    # A model trained on a planner that is no longer registered.
    m = yaml.safe_load(model.read_text())
    assert m["combos"][0] == "astar+gcopter"
    m["combos"][0] = "warp+gcopter"
    m["stats"]["warp+gcopter"] = m["stats"].pop("astar+gcopter")
    for t in m["training_maps"]:
        t["success"]["warp+gcopter"] = t["success"].pop("astar+gcopter")
    stale = tmp_path / "stale.yaml"
    stale.write_text(yaml.safe_dump(m))
    assert "no longer registered: warp+gcopter" in one_error_line(
        R("--model", str(stale), "--cli", cli, "--ecs", "0.1,0.1,0.1"))
    (tmp_path / "junk.yaml").write_text("version: 7\n")
    assert "model version 7" in one_error_line(
        R("--model", str(tmp_path / "junk.yaml"), "--cli", cli, "--ecs", "0.1,0.1,0.1"))
    assert "expected 3 numbers" in one_error_line(
        R("--model", str(model), "--cli", cli, "--ecs", "0.1,0.1"))
    assert "density and structure lie in [0, 1]" in one_error_line(
        R("--model", str(model), "--cli", cli, "--ecs", "-0.1,0,0"))
    assert "give a CLOUD" in one_error_line(R("--model", str(model), "--cli", cli))
    assert "unrecognized arguments: --bogus" in one_error_line(R("--bogus"))


def test_shipped_model_is_valid_and_names_registered_planners(real_cli):
    reg = json.loads(subprocess.run([real_cli, "list", "--json"], capture_output=True,
                                    check=True, timeout=60).stdout)
    model = selection.load_model(SHIPPED)
    selection.check_registered(model, reg)
    assert len(model["combos"]) >= 12 and len(model["training_maps"]) >= 30
    assert model["held_out"], "the shipped model holds maps out for the evaluation"
    fine = selection.load_model(FINE)
    selection.check_registered(fine, reg)
    assert len(fine["training_maps"]) >= 30 and fine["held_out"]
    assert fine["ecs_resolution"] == 0.05


def test_report_section_from_the_database(tmp_path):
    specialists = [r for r in RULE if r[0] != "astar+gcopter"]
    path = synthetic_db(tmp_path / "r.db", n=60, rule=specialists)
    conn = db.open_readonly(path)
    runs, maps = db.load_runs(conn), db.load_maps(conn)
    conn.close()
    (title, headers, rows, note), why = selection.report_rows(runs, maps)
    assert why is None and headers[:4] == ["evaluation", "selector", "oracle", "best fixed"]
    assert [r[0].split(" ")[0] for r in rows] == ["held", "5-fold"]
    for r in rows:  # the selector beats either specialist alone on this rule
        assert float(r[1].rstrip("%")) > float(r[3].split("%")[0])
    none, why = selection.report_rows(runs[:3], maps[:3])
    assert none is None and "at least 10 maps" in why


FINE = os.path.join(REPO, "config", "selector_model_fine.yaml")


@pytest.mark.parametrize("sweep_files,model_file", [
    (["selector.yaml"], SHIPPED), (["selector_fine.yaml", "selector_fine_dense.yaml"], FINE)])
def test_the_selector_sweeps_regenerate_the_shipped_models_data(sweep_files, model_file):
    from quadplan_py import sweep

    sweeps = [sweep.Sweep(sweep.load_config(os.path.join(REPO, "config", "sweeps", f)))
              for f in sweep_files]
    model = selection.load_model(model_file)
    for s in sweeps:
        assert not s.fly
        assert sorted(c.name for c in s.combos(None)) == sorted(model["combos"])
        if s.gen_config:  # the model's features were computed on the sweep generator's grid
            assert model["ecs_resolution"] == selection.generator_resolution(s.gen_config)
            assert s.cfg["planner_config"]["pipeline"]["grid"]["resolution"] == \
                model["ecs_resolution"]
    s = sweeps[0]
    types = {m.type for m in s.maps}  # 'real' only where the shared clouds are
    assert types in ({"maze", "obstacles", "real"}, {"maze", "obstacles"})
    assert sorted(c.name for c in s.combos(None)) == sorted(model["combos"])
    trained = {(t["type"], t["seed"]) for t in model["training_maps"]}
    held = {(h["type"], h["seed"]) for h in model["held_out"]}
    swept = {(m.type, m.seed) for s in sweeps for m in s.maps}
    assert {k for k in trained | held if k[0] in types} <= swept and not trained & held


def test_the_model_records_its_ecs_resolution_and_refuses_another(tmp_path, capsys):
    """The structure index depends on the voxel size: a model trained on 5 cm maps records
    it, `recommend` computes a cloud's ECS at it and refuses a generator at 10 cm, and one
    model never mixes resolutions."""
    cli = require_real_cli()
    path = synthetic_db(tmp_path / "r.db", n=30)
    conn = db.connect(path)
    conn.execute("UPDATE maps SET params = ?",
                 (json.dumps({"parameters": {"box": {"resolution": 0.05}}}),))
    conn.commit()
    table = selection.load_table(path)
    model = selection.train(table, "knn")
    assert model["ecs_resolution"] == 0.05
    m = tmp_path / "m.yaml"
    selection.save_model(model, str(m))
    assert selection.load_model(str(m))["ecs_resolution"] == 0.05
    err = one_error_line(run_here(capsys, "--model", str(m), "--cli", cli, "--type", "maze"))
    assert "0.05 m voxels" in err and "config/mapgen.yaml) at 0.1 m" in err
    conn.execute("UPDATE maps SET params = ? WHERE map_index < 5",
                 (json.dumps({"parameters": {"box": {"resolution": 0.1}}}),))
    conn.commit()
    conn.close()
    with pytest.raises(selection.SelectionError, match="different resolutions"):
        selection.train(selection.load_table(path), "knn")
