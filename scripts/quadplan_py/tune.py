"""Bayesian hyper-parameter tuning of one planner combination with Optuna.

Objective (maximised), lexicographic in success then time:
    J = S - (0.5 / n) * min(t_med, T) / T
S = success fraction over the n episodes of the map set, t_med = median total computation
time (s) of the successful episodes (T if none), T = the episode timeout. S moves in steps of
1/n and the time term is below half a step, so a trial with more successes always wins and
time only breaks ties.

The study lives in SQLite (optuna storage sqlite:///FILE), so several processes or machines
sharing the file (give each its own --seed) tune the same study.
"""

import argparse
import math
import os
import statistics
import sys

import yaml

from . import distributed
from . import fileio
from . import runner
from . import schema as schema_mod
from . import sweep as sweep_mod


class ParamSpec:
    """name=low:high[:log][:int] or name=a|b|c (categorical)."""

    def __init__(self, text):
        name, sep, rng = text.partition("=")
        name = name.strip()
        if not sep or not name or not rng:
            raise ValueError(f"--params: expected name=low:high[:log][:int], got '{text}'")
        self.name = name
        self.choices = None
        self.log = self.integer = False
        if "|" in rng:
            self.choices = [_scalar(c) for c in rng.split("|")]
            return
        parts = rng.split(":")
        if len(parts) < 2:
            raise ValueError(f"--params {name}: expected low:high, got '{rng}'")
        flags = {p.strip().lower() for p in parts[2:]}
        bad = flags - {"log", "int"}
        if bad:
            raise ValueError(f"--params {name}: unknown flag(s) {', '.join(sorted(bad))}")
        self.log, self.integer = "log" in flags, "int" in flags
        try:
            self.low, self.high = float(parts[0]), float(parts[1])
        except ValueError:
            raise ValueError(f"--params {name}: bounds must be numbers, got '{rng}'")
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"--params {name}: need low < high, got {self.low}, {self.high}")
        if self.log and self.low <= 0:
            raise ValueError(f"--params {name}: log scale needs low > 0")

    def suggest(self, trial):
        if self.choices is not None:
            return trial.suggest_categorical(self.name, self.choices)
        if self.integer:
            return trial.suggest_int(self.name, int(math.ceil(self.low)), int(self.high),
                                     log=self.log)
        return trial.suggest_float(self.name, self.low, self.high, log=self.log)


def _scalar(s):
    s = s.strip()
    for conv in (int, float):
        try:
            return conv(s)
        except ValueError:
            pass
    return s


def parse_params(text):
    specs = [ParamSpec(t) for t in text.split(",") if t.strip()]
    if not specs:
        raise ValueError("--params: no parameters given")
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise ValueError("--params: duplicate names")
    return specs


def nest(flat):
    """{'gcopter.rho': 20} -> {'gcopter': {'rho': 20}}."""
    out = {}
    for key, v in flat.items():
        parts = key.split(".")
        d = out
        for p in parts[:-1]:
            d = d.setdefault(p, {})
            if not isinstance(d, dict):
                raise ValueError(f"parameter {key}: '{p}' is both a value and a group")
        d[parts[-1]] = v
    return out


def objective_value(successes, n, success_total_s, timeout_s):
    if n == 0:
        return 0.0
    t_med = statistics.median(success_total_s) if success_total_s else timeout_s
    return successes / n - (0.5 / n) * min(t_med, timeout_s) / timeout_s


def evaluate(cli, maps, seeds_of, frontend, backend, params, fly, cache_dir, budgets):
    """Runs every episode of the map set for one parameter set; returns (k, n, [total_s])."""
    combo = sweep_mod.Combo(frontend, backend, params)
    tasks = [runner.episode_task(cli, m, spec.request(), combo, seed, fly, cache_dir,
                                 budgets["episode_timeout_s"], budgets.get("memory_mb"))
             for m, spec in maps for seed in seeds_of(spec)]
    # A map's episodes share one plan-batch process, as in sweeps (same records).
    size = budgets.get("episodes_per_process", 1)
    recs = [rec for batch in runner.make_batches(tasks, size)
            for rec in runner.episode_batch_run(batch)]
    k, n, times = 0, 0, []
    for rec in recs:
        n += 1
        if rec["status"] == "success":
            k += 1
            if rec.get("total_ms") is not None:
                times.append(rec["total_ms"] / 1000.0)
    return k, n, times


def prepare_maps(sw, cli, cache_dir, progress=False):
    """Generates (or reuses) the sweep's maps; returns [(map row dict, MapSpec)] that are ok."""
    out = []
    tasks = [{"cli": cli, "spec": {**s.request(), "index": s.index}, "cache_dir": cache_dir,
              "timeout_s": sw.budgets["generate_timeout_s"],
              "memory_mb": sw.budgets.get("memory_mb")}
             for s in sw.maps]
    bar = distributed.progress_bar(len(tasks), "maps", progress)
    for spec, task in zip(sw.maps, tasks):
        rec = runner.generate_task(task)
        bar.update(1)
        if rec["status"] == "ok":
            rec["id"] = len(out)  # no database row; it keys the map's plan-batch batches
            out.append((rec, spec))
        else:
            print(f"warning: map {spec.type}_{spec.seed}: {rec['status']}: {rec['message']}",
                  file=sys.stderr)
    bar.close()
    return out


def run_tuning(cli, sw, frontend, backend, specs, trials, storage_path, study_name, seed,
               cache_dir, progress=False, out=sys.stdout):
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    maps = prepare_maps(sw, cli, cache_dir, progress)
    if not maps:
        raise RuntimeError("no usable maps for tuning")
    base = sweep_mod.deep_merge(sw.cfg["planner_config"],
                                sw.cfg["combo_params"].get(f"{frontend}+{backend}"))
    budgets = sw.budgets

    def objective(trial):
        flat = {s.name: s.suggest(trial) for s in specs}
        params = sweep_mod.deep_merge(base, nest(flat))
        k, n, times = evaluate(cli, maps, sw.episode_seeds, frontend, backend, params, sw.fly,
                               cache_dir, budgets)
        j = objective_value(k, n, times, budgets["episode_timeout_s"])
        med = statistics.median(times) * 1000.0 if times else None
        trial.set_user_attr("success_rate", k / n if n else 0.0)
        trial.set_user_attr("episodes", n)
        trial.set_user_attr("median_total_ms", med)
        print(f"trial {trial.number}: {flat} -> success {k}/{n}, median total "
              f"{'-' if med is None else f'{med:.1f} ms'}, objective {j:.6f}", file=out)
        return j

    storage = f"sqlite:///{os.path.abspath(storage_path)}"
    study = optuna.create_study(study_name=study_name, storage=storage, direction="maximize",
                                sampler=optuna.samplers.TPESampler(seed=seed), load_if_exists=True)
    study.optimize(objective, n_trials=trials)
    return study, base


def write_best(study, base, path, frontend, backend, storage_path):
    best = study.best_trial
    params = sweep_mod.deep_merge(base, nest(best.params))
    header = [
        f"# Best parameters for {frontend}+{backend} from Optuna study '{study.study_name}'",
        f"# (storage sqlite:///{os.path.abspath(storage_path)}), trial {best.number} of "
        f"{len(study.trials)}:",
        f"# success rate {best.user_attrs.get('success_rate')}, median total ms "
        f"{best.user_attrs.get('median_total_ms')}, objective {best.value}",
        f"# Use as: quadplan_cli plan ... --config {os.path.basename(path)}",
    ]
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fileio.atomic_write(path, "\n".join(header) + "\n" + yaml.safe_dump(params, sort_keys=True))
    return params


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="quadplan tune",
        description="Tune one planner combination with Optuna (TPE, seeded) on a map set, "
                    "maximising success then minimising total computation time.")
    ap.add_argument("--combo", required=True, help="FRONT+BACK, e.g. jps+gcopter")
    ap.add_argument("--params", required=True,
                    help="comma-separated name=low:high[:log][:int] or name=a|b|c; dotted "
                    "names nest (gcopter.time_weight -> gcopter: {time_weight: ...}); names, "
                    "types and ranges are checked against `quadplan list --json`'s schema")
    ap.add_argument("--trials", type=int, default=20, help="trials to run here (default 20)")
    ap.add_argument("--maps", help="map set, e.g. maze:5,obstacles:5,real:5 "
                    "(default maze:4,obstacles:4,real:4 unless --config)")
    ap.add_argument("--config", help="sweep YAML for maps, seeds, fly, budgets and base params")
    ap.add_argument("--seed", type=int, default=0, help="TPE sampler seed (default 0)")
    ap.add_argument("--map-seed", type=int, help="base seed of the map set (default: config's)")
    ap.add_argument("--study-db", help="Optuna SQLite file (default: tune.db next to --out)")
    ap.add_argument("--study-name", help="study name (default: <combo>-<hash of map set>)")
    ap.add_argument("--out", required=True, help="YAML with the best parameters")
    ap.add_argument("--cli", help="episode executable (default as for bench)")
    ap.add_argument("--timeout", type=float, help="wall-time cap per episode (s)")
    ap.add_argument("--memory-mb", type=int, help="address-space cap per episode (MB)")
    ap.add_argument("--cache", help="map cache folder (default: next to the study DB)")
    ap.add_argument("--fly", dest="fly", action="store_true", default=None)
    ap.add_argument("--no-fly", dest="fly", action="store_false")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    frontend, sep, backend = a.combo.partition("+")
    if not sep or not frontend or not backend:
        ap.error("--combo: expected FRONT+BACK")
    if a.trials < 1:
        ap.error("--trials must be >= 1")
    try:
        specs = parse_params(a.params)
        if a.config:
            with open(a.config) as f:
                cfg = yaml.safe_load(f) or {}
            if a.maps:
                cfg["maps"] = sweep_mod.parse_maps_arg(a.maps)
        else:
            cfg = {"maps": sweep_mod.parse_maps_arg(a.maps or "maze:4,obstacles:4,real:4")}
        cfg["combos"] = [a.combo]
        cfg["name"] = cfg.get("name") or f"tune-{a.combo}"
        if a.map_seed is not None:
            cfg["seed"] = a.map_seed
        if a.fly is not None:
            cfg["fly"] = a.fly
        budgets = dict(cfg.get("budgets") or {})
        if a.timeout is not None:
            budgets["episode_timeout_s"] = a.timeout
        if a.memory_mb is not None:
            budgets["memory_mb"] = a.memory_mb
        if budgets:
            cfg["budgets"] = budgets
        sw = sweep_mod.Sweep(cfg)
    except (OSError, ValueError, yaml.YAMLError) as e:
        print(f"quadplan tune: error: {e}", file=sys.stderr)
        return 2
    cli = os.path.abspath(a.cli) if a.cli else sweep_mod.default_cli()
    if not (os.path.isfile(cli) and os.access(cli, os.X_OK)):
        print(f"quadplan tune: error: episode executable not found: {cli}", file=sys.stderr)
        return 2
    try:
        registry = runner.list_registry(cli, required=True)
    except RuntimeError as e:
        print(f"quadplan: error: tune: {e}", file=sys.stderr)
        return 2
    if (frontend not in registry.get("frontends", []) or
            backend not in registry.get("backends", [])):
        print(f"quadplan: error: tune: unknown combination {a.combo}; registered front-ends: "
              f"{', '.join(registry['frontends'])}; back-ends: {', '.join(registry['backends'])}",
              file=sys.stderr)
        return 2
    try:
        # The search space and the sweep's base parameters against the CLI's schema, before
        # any map is generated or trial run.
        schema = schema_mod.schema_of(registry)
        schema_mod.validate_search_space(specs, schema)
        schema_mod.validate_sweep(sw, registry, combo_names_must_match=False)
    except ValueError as e:
        print(f"quadplan: error: tune: {e}", file=sys.stderr)
        return 2
    study_db = a.study_db or os.path.join(os.path.dirname(os.path.abspath(a.out)), "tune.db")
    cache_dir = a.cache or os.path.dirname(os.path.abspath(study_db))
    name = a.study_name or f"{a.combo}-{sw.key()[:10]}"
    try:
        study, base = run_tuning(cli, sw, frontend, backend, specs, a.trials, study_db, name,
                                 a.seed, cache_dir, not a.no_progress)
    except RuntimeError as e:
        print(f"quadplan tune: error: {e}", file=sys.stderr)
        return 1
    params = write_best(study, base, a.out, frontend, backend, study_db)
    best = study.best_trial
    print(f"best of {len(study.trials)} trials in study '{name}': trial {best.number}, "
          f"success {best.user_attrs.get('success_rate')}, objective {best.value:.6f}; "
          f"wrote {a.out}: {params}")
    return 0

