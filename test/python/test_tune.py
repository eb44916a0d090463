"""Optuna tuning on the fake CLI: a valid --config YAML, a shared SQLite study."""
import math

import optuna
import pytest
import yaml

from quadplan_py import tune


def test_param_specs():
    specs = tune.parse_params("gcopter.rho=1:100:log,jps.w=1:3,mpl.n=10:20:int,sst.mode=a|b|3")
    assert [s.name for s in specs] == ["gcopter.rho", "jps.w", "mpl.n", "sst.mode"]
    assert specs[0].log and not specs[0].integer and specs[2].integer
    assert specs[3].choices == ["a", "b", 3]
    for bad in ["rho", "rho=5:1", "rho=0:1:log", "rho=1:2:cube", "a=1:2,a=1:3"]:
        with pytest.raises(ValueError):
            tune.parse_params(bad)
    assert tune.nest({"gcopter.rho": 20, "gcopter.w.x": 1, "top": 2}) == {
        "gcopter": {"rho": 20, "w": {"x": 1}}, "top": 2}


def test_objective_is_lexicographic():
    # One more success always beats any time saving; equal successes: faster wins.
    worse = tune.objective_value(3, 10, [0.001], 120.0)
    better = tune.objective_value(4, 10, [119.0], 120.0)
    assert better > worse
    assert tune.objective_value(4, 10, [1.0], 120.0) > tune.objective_value(4, 10, [2.0], 120.0)
    assert tune.objective_value(0, 10, [], 120.0) == pytest.approx(-0.05)
    assert tune.objective_value(0, 0, [], 1.0) == 0.0


def test_tune_three_trials_writes_a_config(tmp_path, fake_cli, fake_behaviour, monkeypatch):
    fake_behaviour({"optimum": {"gcopter.time_weight": 20.0}})
    calls = tmp_path / "calls.log"
    monkeypatch.setenv("FAKE_QP_CALL_LOG", str(calls))
    sweep_cfg = tmp_path / "sweep.yaml"
    sweep_cfg.write_text(yaml.safe_dump({
        "maps": {"maze": {"count": 2}, "obstacles": {"count": 2}}, "fly": False,
        "episodes_per_map": 2,
        "planner_config": {"gcopter": {"smoothing": 0.01}},
        "budgets": {"episode_timeout_s": 20.0, "generate_timeout_s": 20.0, "memory_mb": 1024}}))
    out = tmp_path / "best.yaml"
    args = ["--combo", "jps+gcopter", "--params",
            "gcopter.time_weight=1:400:log,jps.max_expansions=0:1000:int",
            "--config", str(sweep_cfg), "--cli", fake_cli, "--out", str(out), "--seed", "3",
            "--no-progress", "--study-name", "s"]
    assert tune.main(args + ["--trials", "3"]) == 0
    best = yaml.safe_load(out.read_text())
    assert set(best) == {"gcopter", "jps"}
    assert 1 <= best["gcopter"]["time_weight"] <= 400 and best["gcopter"]["smoothing"] == 0.01
    assert 0 <= best["jps"]["max_expansions"] <= 1000
    assert out.read_text().startswith("# Best parameters for jps+gcopter")
    storage = f"sqlite:///{tmp_path / 'tune.db'}"
    study = optuna.load_study(study_name="s", storage=storage)
    assert len(study.trials) == 3
    assert all(t.user_attrs["episodes"] == 8 for t in study.trials)
    # A map's two episodes of a trial share one plan-batch process, as in sweeps.
    lines = calls.read_text().splitlines()
    assert sum(ln.startswith("plan-batch ") for ln in lines) == 3 * 4
    assert sum(ln.startswith("episode ") for ln in lines) == 3 * 8
    assert not any(ln.startswith("plan ") for ln in lines)
    # The best trial is the one written out, and a second process joins the same study.
    assert math.isclose(best["gcopter"]["time_weight"],
                        study.best_trial.params["gcopter.time_weight"])
    assert tune.main(args + ["--trials", "1", "--seed", "4"]) == 0
    assert len(optuna.load_study(study_name="s", storage=storage).trials) == 4


def test_tune_rejects_unknown_combo(tmp_path, fake_cli, capsys):
    rc = tune.main(["--combo", "warp+gcopter", "--params", "a.b=1:2", "--trials", "1",
                    "--maps", "maze:1", "--cli", fake_cli, "--out", str(tmp_path / "b.yaml")])
    assert rc == 2 and "unknown combination" in capsys.readouterr().err
