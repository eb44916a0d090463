"""ECS-driven planner selection: learn P(success | density, clutter, structure) per
front-end + back-end combination from a results database, store it as an inspectable YAML
model, and recommend the combination for a new map (issue #18; README "Choosing a planner
from the ECS").

Training uses scikit-learn (Debian python3-sklearn): StandardScaler for the feature scaling,
LogisticRegression for the `logistic` method, leave-one-out over k for `knn`. Inference reads
only the YAML and numpy, so the ROS selector node does not import sklearn.

Model file (version 1):
  version, method (knn | logistic), features [density, clutter, structure],
  scaling {mean, scale}, combos [names], registered {frontends, backends} (what the database's
  planners were), knn {k, prior_maps} or logistic {combo: {coef, intercept}},
  stats {combo: {runs, success_rate, median_compute_ms, median_traj_duration_s}},
  training_maps [{type, seed, index, ecs, success: {combo: rate}}],
  held_out [{type, seed}], source {database, experiments, maps, runs};
  optional ecs_resolution [m]: the voxel size the training maps' ECS were computed at
  (`recommend CLOUD` computes the ECS at it; a generator of another resolution is refused).
"""

import hashlib
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import yaml

MODEL_VERSION = 1
FEATURES = ("density", "clutter", "structure")
METHODS = ("knn", "logistic")
# Predicted successes closer than this are a tie (then compute time, then trajectory time).
TIE_EPS = 1e-9
# kNN: the neighbours' mean success is shrunk toward the combination's success rate over all
# training maps, with this weight in maps (a Beta prior). Where the k neighbours tie (all
# succeeded with several combinations) the one that fails less elsewhere wins, not the
# fastest one; plain neighbour means made the selector lose maps to a slower, more reliable
# fixed combination (README "Choosing a planner from the ECS"). Models without the key: 0.
PRIOR_MAPS = 1.0
# Logistic regressions of a combination whose training labels are all one class: the rate is
# clipped into [eps, 1 - eps] and stored as an intercept with zero coefficients.
CONST_EPS = 1e-3

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MODEL_FILE = "selector_model.yaml"


def config_dir(module_file=__file__, env=None):
    """The package's config/ folder, found as quadplan_cli finds it (src/cli/config_files.cpp):
    $QUADPLAN_CONFIG_DIR, else the install space's share/quadplan/config (this module lives in
    <prefix>/lib/python3*/{dist,site}-packages/quadplan_py/ there, for catkin and colcon alike),
    else the source tree's config/ (the devel space imports the module from the source)."""
    env = os.environ if env is None else env
    if env.get("QUADPLAN_CONFIG_DIR"):
        return env["QUADPLAN_CONFIG_DIR"]
    here = os.path.dirname(os.path.abspath(module_file))
    prefix = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(here))))
    installed = os.path.join(prefix, "share", "quadplan", "config")
    if os.path.isdir(installed):
        return installed
    return os.path.join(os.path.dirname(os.path.dirname(here)), "config")


DEFAULT_MODEL = os.path.join(config_dir(), MODEL_FILE)


class SelectionError(ValueError):
    """Bad input for training or prediction (exit 2 in the CLI, a failure status in the node)."""


# --------------------------------------------------------------------------------------------
# Data: per map, the ECS and each combination's success rate.


def combo_name(frontend, backend):
    return f"{frontend}+{backend}"


def ecs_vector(d):
    """[density, clutter, structure] of a map row / ECS dict; None if any is undefined
    (clutter is NULL when no voxel is free)."""
    try:
        v = [float(d[k]) for k in FEATURES]
    except (KeyError, TypeError, ValueError):
        return None
    return v if all(math.isfinite(x) for x in v) else None


def map_key(m):
    return (str(m.get("map_type") or m.get("type")), int(m.get("map_seed", m.get("seed"))))


def holdout_of(key, fraction, salt="selector"):
    """Deterministic held-out membership of a map (type, seed): SHA-256, not Python's hash."""
    if fraction <= 0:
        return False
    h = hashlib.sha256(f"{salt}|{key[0]}|{key[1]}".encode()).hexdigest()
    return int(h[:8], 16) / float(0xFFFFFFFF) < fraction


def load_table(db_path, experiments=None):
    """{'maps': [...], 'combos': [...]} from a results database: one entry per map with a
    defined ECS and at least one run; success = status 'success' (planned, checked, verified
    and, when flown, flown). Raises SelectionError on an empty or unreadable database."""
    import sqlite3

    from . import db

    if not os.path.exists(db_path):
        raise SelectionError(f"no such results database: {db_path}")
    try:
        conn = db.open_readonly(db_path)
        try:
            ids = db.resolve_experiments(conn, experiments)
            runs = db.load_runs(conn, ids)
            maps = db.load_maps(conn, ids)
        finally:
            conn.close()
    except sqlite3.DatabaseError as e:
        raise SelectionError(f"{db_path}: not a quadplan results database ({e})")
    return table_from_rows(runs, maps, db_path)


def table_from_rows(runs, maps, what="the database"):
    by_id = {m["id"]: m for m in maps}
    per_map = {}
    combos = set()
    for r in runs:
        m = by_id.get(r["map_id"])
        if m is None or r.get("backend") in ("none",):
            continue
        c = combo_name(r["frontend"], r["backend"])
        combos.add(c)
        e = per_map.setdefault(m["id"], {"map": m, "runs": {}})
        e["runs"].setdefault(c, []).append(r)
    out, undefined = [], 0
    for mid, e in sorted(per_map.items()):
        m = e["map"]
        x = ecs_vector(m)
        if x is None:
            undefined += 1
            continue
        succ, comp, traj = {}, {}, {}
        for c, rs in e["runs"].items():
            ok = [r for r in rs if r.get("status") == "success"]
            succ[c] = len(ok) / len(rs)
            comp[c] = [r["total_ms"] for r in rs if r.get("total_ms") is not None]
            traj[c] = [r["traj_duration"] for r in ok if r.get("traj_duration") is not None]
        out.append({"type": m["map_type"], "seed": int(m["map_seed"]),
                    "index": m.get("map_index"), "ecs": x, "resolution": map_resolution(m),
                    "success": succ,
                    "compute_ms": comp, "traj_s": traj, "runs": sum(len(v) for v in
                                                                   e["runs"].values())})
    if not out:
        raise SelectionError(f"{what}: no runs on maps with a defined ECS to learn from"
                             + (f" ({undefined} map(s) with an undefined ECS)" if undefined
                                else ""))
    return {"maps": out, "combos": sorted(combos)}


def map_resolution(m):
    """The generator grid's voxel size of a map row [m] (the ECS is computed on it), or None
    when the row does not say (older or synthetic databases)."""
    try:
        return float(m["params"]["parameters"]["box"]["resolution"])
    except (KeyError, TypeError, ValueError):
        return None


def ecs_resolution_of(maps):
    """The one ECS resolution of the maps (None if no map records it). The structure index
    depends strongly on the voxel size (a maze: 0.75 at 0.1 m, 0.38 at 0.05 m), so one model
    never mixes resolutions."""
    res = sorted({m.get("resolution") for m in maps} - {None})
    if len(res) > 1:
        raise SelectionError(f"the maps' ECS were computed at different resolutions "
                             f"({', '.join(f'{r:g}' for r in res)} m); train on one "
                             f"(--experiment)")
    return res[0] if res else None


def select_combos(table, combos):
    """Restricts the table to the named combinations; unknown names are an error."""
    if not combos:
        return table
    bad = [c for c in combos if c not in table["combos"]]
    if bad:
        raise SelectionError(f"unknown combination(s) {', '.join(bad)}; the database has "
                             f"{', '.join(table['combos'])}")
    return {"maps": table["maps"], "combos": list(combos)}


# --------------------------------------------------------------------------------------------
# Training.


def _median(v):
    return float(np.median(v)) if len(v) else None


def combo_stats(maps, combos):
    st = {}
    for c in combos:
        rates = [m["success"][c] for m in maps if c in m["success"]]
        comp = [x for m in maps for x in m["compute_ms"].get(c, [])]
        traj = [x for m in maps for x in m["traj_s"].get(c, [])]
        st[c] = {"maps": len(rates),
                 "success_rate": float(np.mean(rates)) if rates else 0.0,
                 "median_compute_ms": _median(comp),
                 "median_traj_duration_s": _median(traj)}
    return st


def _knn_loo_k(Z, Y, ks):
    """k with the smallest leave-one-out squared error of the success predictions."""
    n = len(Z)
    d = ((Z[:, None, :] - Z[None, :, :]) ** 2).sum(-1)
    np.fill_diagonal(d, np.inf)
    order = np.argsort(d, axis=1, kind="stable")
    best, best_err = ks[0], None
    for k in ks:
        if k > n - 1:
            break
        pred = Y[order[:, :k]].mean(axis=1)
        err = float(((pred - Y) ** 2).mean())
        if best_err is None or err < best_err - 1e-12:
            best, best_err = k, err
    return best


def train(table, method="knn", k=None, registered=None, source=None, held_out=(),
          prior_maps=PRIOR_MAPS):
    """The model dict (see the module docstring) from a table of training maps."""
    from sklearn.preprocessing import StandardScaler

    if method not in METHODS:
        raise SelectionError(f"unknown method '{method}' (knn or logistic)")
    maps, combos = table["maps"], list(table["combos"])
    if not maps or not combos:
        raise SelectionError("nothing to train on (no maps or no combinations)")
    X = np.array([m["ecs"] for m in maps], dtype=float)
    scaler = StandardScaler().fit(X)
    scale = np.where(scaler.scale_ > 0, scaler.scale_, 1.0)
    # A combination missing on a map counts as a failure there (it was not run, or crashed
    # before a record was written).
    Y = np.array([[m["success"].get(c, 0.0) for c in combos] for m in maps], dtype=float)
    model = {"version": MODEL_VERSION, "method": method, "features": list(FEATURES),
             "scaling": {"mean": [float(v) for v in scaler.mean_],
                         "scale": [float(v) for v in scale]},
             "combos": combos,
             "registered": registered or {
                 "frontends": sorted({c.split("+")[0] for c in combos}),
                 "backends": sorted({c.split("+")[1] for c in combos})}}
    Z = (X - scaler.mean_) / scale
    if method == "knn":
        if k is None:
            k = _knn_loo_k(Z, Y, list(range(1, 16, 2))) if len(maps) > 2 else 1
        if k < 1:
            raise SelectionError("k must be >= 1")
        if not (prior_maps >= 0 and math.isfinite(prior_maps)):
            raise SelectionError("prior_maps must be a finite number >= 0")
        model["knn"] = {"k": int(min(k, len(maps))), "prior_maps": float(prior_maps)}
    else:
        from sklearn.linear_model import LogisticRegression

        coefs = {}
        for j, c in enumerate(combos):
            # One sample per map weighted by its success rate (several episode seeds per map).
            y = Y[:, j]
            if y.min() == y.max():
                p = min(max(float(y[0]), CONST_EPS), 1 - CONST_EPS)
                coefs[c] = {"coef": [0.0] * len(FEATURES),
                            "intercept": float(math.log(p / (1 - p)))}
                continue
            Zs = np.vstack([Z, Z])
            ys = np.r_[np.ones(len(Z)), np.zeros(len(Z))]
            w = np.r_[y, 1 - y]
            keep = w > 0
            lr = LogisticRegression(C=10.0, max_iter=1000).fit(Zs[keep], ys[keep],
                                                               sample_weight=w[keep])
            coefs[c] = {"coef": [float(v) for v in lr.coef_[0]],
                        "intercept": float(lr.intercept_[0])}
        model["logistic"] = coefs
    res = ecs_resolution_of(maps)
    if res is not None:
        model["ecs_resolution"] = res  # [m] voxel size the features were computed at
    model["stats"] = combo_stats(maps, combos)
    model["training_maps"] = [
        {"type": m["type"], "seed": m["seed"], "index": m["index"],
         "ecs": [round(float(v), 6) for v in m["ecs"]],
         "success": {c: round(float(m["success"].get(c, 0.0)), 6) for c in combos}}
        for m in maps]
    model["held_out"] = [{"type": t, "seed": s} for t, s in sorted(held_out)]
    if source:
        model["source"] = source
    return model


def split_table(table, holdout):
    train_maps, test_maps = [], []
    for m in table["maps"]:
        (test_maps if holdout_of((m["type"], m["seed"]), holdout) else train_maps).append(m)
    return ({"maps": train_maps, "combos": table["combos"]},
            {"maps": test_maps, "combos": table["combos"]})


# --------------------------------------------------------------------------------------------
# The model file and prediction (numpy only).


def save_model(model, path):
    header = ("# quadplan planner-selection model (scripts/quadplan recommend --train; README\n"
              "# \"Choosing a planner from the ECS\"). Features are standardised with\n"
              "# scaling.mean / scaling.scale before the kNN distance or the logistic score.\n")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(header)
        yaml.safe_dump(model, f, sort_keys=False, default_flow_style=None, width=100)
    os.replace(tmp, path)


def load_model(path):
    """Reads and checks a model file; SelectionError with the reason otherwise."""
    try:
        with open(path) as f:
            m = yaml.safe_load(f)
    except OSError as e:
        raise SelectionError(f"cannot read model {path}: {e.strerror or e}")
    except yaml.YAMLError as e:
        raise SelectionError(f"model {path}: not YAML ({' '.join(str(e).split())})")
    return check_model(m, path)


def check_model(m, what="model"):
    if not isinstance(m, dict):
        raise SelectionError(f"{what}: not a selection model (expected a mapping)")
    if m.get("version") != MODEL_VERSION:
        raise SelectionError(f"{what}: model version {m.get('version')!r}, this tool reads "
                             f"{MODEL_VERSION}")
    if m.get("method") not in METHODS:
        raise SelectionError(f"{what}: unknown method {m.get('method')!r}")
    if list(m.get("features") or []) != list(FEATURES):
        raise SelectionError(f"{what}: features must be {list(FEATURES)}")
    combos = m.get("combos")
    if not isinstance(combos, list) or not combos or not all(
            isinstance(c, str) and c.count("+") == 1 for c in combos):
        raise SelectionError(f"{what}: 'combos' must be a non-empty list of FRONTEND+BACKEND")
    sc = m.get("scaling") or {}
    if len(sc.get("mean") or []) != 3 or len(sc.get("scale") or []) != 3:
        raise SelectionError(f"{what}: scaling.mean and scaling.scale need 3 values")
    if m["method"] == "knn":
        if not m.get("training_maps") or int((m.get("knn") or {}).get("k", 0)) < 1:
            raise SelectionError(f"{what}: knn needs training_maps and knn.k >= 1")
        a = (m.get("knn") or {}).get("prior_maps", 0.0)
        if not (isinstance(a, (int, float)) and math.isfinite(a) and a >= 0):
            raise SelectionError(f"{what}: knn.prior_maps must be a number >= 0")
        if a > 0 and not all("success_rate" in (m.get("stats") or {}).get(c, {})
                             for c in combos):
            raise SelectionError(f"{what}: knn.prior_maps needs stats.<combo>.success_rate")
    elif set((m.get("logistic") or {})) != set(combos):
        raise SelectionError(f"{what}: logistic coefficients must name every combination")
    r = m.get("ecs_resolution")
    if r is not None and not (isinstance(r, (int, float)) and r > 0):
        raise SelectionError(f"{what}: ecs_resolution must be a positive voxel size [m]")
    for c in combos:
        if c not in (m.get("stats") or {}):
            raise SelectionError(f"{what}: no stats for {c}")
    return m


def check_registered(model, registry):
    """Raises SelectionError naming the model's planners that `registry` (the CLI's
    `list --json`) no longer registers."""
    fes = set(registry.get("frontends", []))
    bes = set(registry.get("backends", []))
    gone = [c for c in model["combos"]
            if c.split("+")[0] not in fes or c.split("+")[1] not in bes]
    if gone:
        raise SelectionError(
            f"the model was trained on planners that are no longer registered: "
            f"{', '.join(gone)} (registered front-ends: {', '.join(sorted(fes))}; back-ends: "
            f"{', '.join(sorted(bes))}); retrain with scripts/quadplan recommend --train")


class Predictor:
    """Prediction from a checked model dict (numpy only)."""

    def __init__(self, model):
        self.m = model
        self.combos = list(model["combos"])
        self.mean = np.array(model["scaling"]["mean"], dtype=float)
        self.scale = np.array(model["scaling"]["scale"], dtype=float)
        tm = model.get("training_maps") or []
        self.train_maps = tm
        self.Z = (np.array([t["ecs"] for t in tm], dtype=float).reshape(-1, 3) - self.mean) \
            / self.scale
        self.Y = np.array([[t["success"].get(c, 0.0) for c in self.combos] for t in tm],
                          dtype=float).reshape(-1, len(self.combos))

    def _z(self, x):
        x = np.asarray(x, dtype=float)
        if x.shape != (3,) or not np.all(np.isfinite(x)):
            raise SelectionError(f"ECS must be 3 finite numbers (density, clutter, structure), "
                                 f"got {list(np.ravel(x))}")
        return (x - self.mean) / self.scale

    def neighbours(self, x, n):
        """Indices of the n nearest training maps (ties by training order) and distances."""
        if len(self.Z) == 0:
            return [], []
        d = np.sqrt(((self.Z - self._z(x)) ** 2).sum(axis=1))
        idx = np.argsort(d, kind="stable")[:n]
        return [int(i) for i in idx], [float(d[i]) for i in idx]

    def success(self, x):
        """{combo: predicted success probability}."""
        z = self._z(x)
        if self.m["method"] == "knn":
            idx, _ = self.neighbours(x, int(self.m["knn"]["k"]))
            a = float(self.m["knn"].get("prior_maps", 0.0))
            p = self.Y[idx].sum(axis=0)
            if a > 0:
                p = p + a * np.array([self.m["stats"][c]["success_rate"] for c in self.combos])
            p = p / (len(idx) + a)
            return {c: float(p[j]) for j, c in enumerate(self.combos)}
        out = {}
        for c in self.combos:
            lc = self.m["logistic"][c]
            s = float(np.dot(lc["coef"], z) + lc["intercept"])
            out[c] = float(1.0 / (1.0 + math.exp(-s))) if s > -700 else 0.0
        return out

    def rank(self, x, allowed=None):
        """Combinations best first: predicted success (within TIE_EPS), then median compute
        time, then median trajectory time, then name."""
        p = self.success(x)
        st = self.m["stats"]
        cands = [c for c in self.combos if allowed is None or c in allowed]

        def key(c):
            comp = st[c].get("median_compute_ms")
            traj = st[c].get("median_traj_duration_s")
            return (-round(p[c] / TIE_EPS) * TIE_EPS,
                    comp if comp is not None else math.inf,
                    traj if traj is not None else math.inf, c)

        return sorted(cands, key=key), p

    def recommend(self, x, allowed=None, n_evidence=5):
        order, p = self.rank(x, allowed)
        idx, dist = self.neighbours(x, n_evidence)
        evidence = []
        for i, d in zip(idx, dist):
            t = self.train_maps[i]
            evidence.append({"type": t["type"], "seed": t["seed"], "ecs": t["ecs"],
                             "distance": round(d, 4),
                             "succeeded": [c for c in self.combos
                                           if t["success"].get(c, 0.0) > 0]})
        best = order[0]
        fe, be = best.split("+")
        return {"frontend": fe, "backend": be, "combo": best,
                "predicted_success": p[best],
                "ecs": dict(zip(FEATURES, [float(v) for v in x])),
                "ranking": [{"combo": c, "predicted_success": p[c],
                             "median_compute_ms": self.m["stats"][c].get("median_compute_ms"),
                             "median_traj_duration_s":
                                 self.m["stats"][c].get("median_traj_duration_s")}
                            for c in order],
                "evidence": evidence, "method": self.m["method"]}


# --------------------------------------------------------------------------------------------
# Held-out evaluation.


BOOTSTRAP_RESAMPLES = 10000
BOOTSTRAP_SEED = 18  # the CI is deterministic: same maps, same interval


def best_fixed_of(model, allowed=None):
    """The fixed combination a user would pick from the training maps alone: the highest
    training success rate (model stats), ties to the lower median compute time, then name.
    Choosing it on the held-out maps instead would give the baseline hindsight."""
    st = model["stats"]

    def key(c):
        comp = st[c].get("median_compute_ms")
        return (-round(st[c]["success_rate"] / TIE_EPS) * TIE_EPS,
                comp if comp is not None else math.inf, c)

    return min([c for c in model["combos"] if allowed is None or c in allowed], key=key)


def paired_stats(diffs, resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED):
    """Selector minus baseline over maps (per-map success differences): the mean, a 95 %
    percentile bootstrap interval over maps, the maps won / lost, and the two-sided exact
    sign-test p-value over the maps that differ (ties dropped)."""
    d = np.asarray(diffs, dtype=float)
    n = len(d)
    wins, losses = int((d > 1e-12).sum()), int((d < -1e-12).sum())
    out = {"maps": n, "mean": float(d.mean()) if n else 0.0, "wins": wins, "losses": losses}
    if n:
        rng = np.random.default_rng(seed)
        means = d[rng.integers(0, n, size=(resamples, n))].mean(axis=1)
        lo, hi = np.percentile(means, [2.5, 97.5])
        out["ci95"] = [float(lo), float(hi)]
    m = wins + losses
    if m:
        k = min(wins, losses)
        tail = sum(math.comb(m, i) for i in range(k + 1)) / 2.0 ** m
        out["sign_p"] = float(min(1.0, 2 * tail))
    else:
        out["sign_p"] = 1.0
    return out


def evaluate(model, test_maps, allowed=None):
    """Success on test maps of the selected combination, of every fixed combination and of
    the oracle (the best combination per map); the baseline is the best fixed combination
    chosen on the training maps (best_fixed_of), compared map by map (paired_stats)."""
    pr = Predictor(model)
    combos = [c for c in pr.combos if allowed is None or c in allowed]
    n = len(test_maps)
    if n == 0:
        raise SelectionError("no held-out maps to evaluate on (every map of the database was "
                             "used for training; train with --holdout F)")
    baseline = best_fixed_of(model, allowed)
    sel_succ, chosen, sel_ms = 0.0, {}, []
    fixed = {c: 0.0 for c in combos}
    fixed_ms = {c: [] for c in combos}
    oracle = 0.0
    per_type = {}
    diffs, per_map = [], []
    for m in test_maps:
        c = pr.recommend(m["ecs"], allowed, n_evidence=0)["combo"]
        s = m["success"].get(c, 0.0)
        sel_succ += s
        chosen[c] = chosen.get(c, 0) + 1
        sel_ms += m["compute_ms"].get(c, [])
        for f in combos:
            fixed[f] += m["success"].get(f, 0.0)
            fixed_ms[f] += m["compute_ms"].get(f, [])
        o = max([m["success"].get(f, 0.0) for f in combos] or [0.0])
        oracle += o
        b = m["success"].get(baseline, 0.0)
        diffs.append(s - b)
        per_map.append({"type": m["type"], "seed": m["seed"], "selected": c,
                        "selected_success": s, "best_fixed_success": b})
        t = per_type.setdefault(m["type"], {"maps": 0, "selected": 0.0, "oracle": 0.0,
                                            "best_fixed": 0.0})
        t["maps"] += 1
        t["selected"] += s
        t["oracle"] += o
        t["best_fixed"] += b
    # The best fixed combination in hindsight (on these maps): shown, not the baseline.
    hindsight = min(combos, key=lambda c: (-fixed[c], _median(fixed_ms[c]) or math.inf, c))
    return {"maps": n, "selected": sel_succ / n, "oracle": oracle / n,
            "fixed": {c: fixed[c] / n for c in combos},
            "best_fixed": baseline, "best_fixed_rate": fixed[baseline] / n,
            "best_fixed_chosen_on": "training maps",
            "hindsight_best": hindsight, "hindsight_best_rate": fixed[hindsight] / n,
            "selector_minus_best_fixed": paired_stats(diffs),
            # Median compute time (front-end + corridor + back-end) of the runs chosen.
            "selected_compute_ms": _median(sel_ms),
            "best_fixed_compute_ms": _median(fixed_ms[baseline]),
            "chosen": dict(sorted(chosen.items(), key=lambda kv: -kv[1])),
            "per_type": {k: {"maps": v["maps"], "selected": v["selected"] / v["maps"],
                             "best_fixed": v["best_fixed"] / v["maps"],
                             "oracle": v["oracle"] / v["maps"]}
                         for k, v in sorted(per_type.items())},
            "per_map": per_map}


def table_median_ms(table, combo):
    v = [x for m in table["maps"] for x in m["compute_ms"].get(combo, [])]
    return _median(v) if v else math.inf


def cross_validate(table, method="knn", k=None, folds=5, prior_maps=PRIOR_MAPS):
    """Every map held out once (deterministic folds by map hash): the pooled evaluation. In
    each fold the baseline is the best fixed combination of that fold's training maps."""
    maps = table["maps"]
    fold_of = [int(hashlib.sha256(f"cv|{m['type']}|{m['seed']}".encode()).hexdigest()[:8], 16)
               % folds for m in maps]
    sel = orc = base = 0.0
    fixed = {c: 0.0 for c in table["combos"]}
    diffs, baselines = [], {}
    n = 0
    for f in range(folds):
        tr = [m for m, g in zip(maps, fold_of) if g != f]
        te = [m for m, g in zip(maps, fold_of) if g == f]
        if not tr or not te:
            continue
        ev = evaluate(train({"maps": tr, "combos": table["combos"]}, method, k,
                            prior_maps=prior_maps), te)
        sel += ev["selected"] * ev["maps"]
        orc += ev["oracle"] * ev["maps"]
        base += ev["best_fixed_rate"] * ev["maps"]
        baselines[ev["best_fixed"]] = baselines.get(ev["best_fixed"], 0) + 1
        diffs += [p["selected_success"] - p["best_fixed_success"] for p in ev["per_map"]]
        for c in fixed:
            fixed[c] += ev["fixed"][c] * ev["maps"]
        n += ev["maps"]
    if n == 0:
        raise SelectionError("cross-validation needs at least two maps")
    hindsight = min(fixed, key=lambda c: (-round(fixed[c], 9), table_median_ms(table, c), c))
    return {"maps": n, "folds": folds, "selected": sel / n, "oracle": orc / n,
            "fixed": {c: v / n for c, v in fixed.items()},
            "best_fixed": "/".join(sorted(baselines)), "best_fixed_rate": base / n,
            "best_fixed_chosen_on": "each fold's training maps",
            "hindsight_best": hindsight, "hindsight_best_rate": fixed[hindsight] / n,
            "selector_minus_best_fixed": paired_stats(diffs)}


def evaluation_lines(ev, title):
    lines = [f"{title}: {ev['maps']} maps",
             f"  selector        {100 * ev['selected']:5.1f}%",
             f"  oracle          {100 * ev['oracle']:5.1f}%  (best combination per map)",
             f"  best fixed      {100 * ev['best_fixed_rate']:5.1f}%  ({ev['best_fixed']}, "
             f"chosen on {ev.get('best_fixed_chosen_on', 'training maps')})"]
    d = ev.get("selector_minus_best_fixed")
    if d:
        ci = d.get("ci95") or [float("nan")] * 2
        lines.append(f"  selector - best fixed {100 * d['mean']:+5.1f} points (95 % bootstrap CI "
                     f"{100 * ci[0]:+.1f} .. {100 * ci[1]:+.1f}); maps won {d['wins']}, lost "
                     f"{d['losses']}, sign test p = {d['sign_p']:.3g}")
    if ev.get("hindsight_best"):
        lines.append(f"  best fixed in hindsight (on these maps) "
                     f"{100 * ev['hindsight_best_rate']:5.1f}%  ({ev['hindsight_best']})")
    for c, v in sorted(ev["fixed"].items(), key=lambda kv: -kv[1]):
        lines.append(f"    fixed {c:22s} {100 * v:5.1f}%")
    if ev.get("selected_compute_ms") is not None:
        lines.append(f"  median compute: selector {ev['selected_compute_ms']:.0f} ms, best fixed "
                     f"{ev['best_fixed_compute_ms'] or float('nan'):.0f} ms")
    if ev.get("chosen"):
        lines.append("  selector chose: " + ", ".join(f"{c} x{n}" for c, n in ev["chosen"].items()))
    return lines


# --------------------------------------------------------------------------------------------
# The ECS of a cloud or a generated map, through quadplan_cli.


def _run_cli(cmd, what):
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    except OSError as e:
        raise SelectionError(f"cannot run {cmd[0]}: {e.strerror or e}")
    if p.returncode != 0:
        err = (p.stderr.strip().splitlines() or [f"exit {p.returncode}"])[-1]
        raise SelectionError(f"{what}: {err.replace('quadplan: error: ', '')}")
    try:
        return json.loads(p.stdout)
    except ValueError:
        raise SelectionError(f"{what}: the CLI printed no JSON")


def generator_resolution(gen_config=None):
    """box.resolution of a generator YAML (default: the package's config/mapgen.yaml), None
    if it cannot be read (the CLI then reports the problem)."""
    path = gen_config or os.path.join(config_dir(), "mapgen.yaml")
    try:
        with open(path) as f:
            return float(yaml.safe_load(f)["box"]["resolution"])
    except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError):
        return None


def registry_of(cli):
    return _run_cli([cli, "list", "--json"], "list")


def ecs_of_cloud(cli, cloud, extra=()):
    return _run_cli([cli, "ecs", cloud, "--json", *extra], f"ecs {cloud}")


def ecs_of_generated(cli, mtype, seed, extra=()):
    with tempfile.TemporaryDirectory(prefix="qp_recommend_") as tmp:
        out = os.path.join(tmp, "map.pcd")
        d = _run_cli([cli, "generate", mtype, "--seed", str(seed), "--out", out, "--json",
                      *extra], f"generate {mtype}")
    return d["ecs"]


# --------------------------------------------------------------------------------------------
# Online switching with hysteresis (the planner_selector node's logic, ROS-free).


class HysteresisSwitch:
    """Holds the current choice; a new recommendation replaces it only after `agreements`
    consecutive recommendations of the same combination, each predicted at least `margin`
    more successful than the current one. The first recommendation is taken at once."""

    def __init__(self, predictor, margin=0.1, agreements=3, allowed=None):
        if margin < 0 or agreements < 1:
            raise SelectionError("margin must be >= 0 and agreements >= 1")
        self.pr, self.margin, self.agreements, self.allowed = predictor, margin, agreements, \
            allowed
        self.current = None
        self.current_success = None
        self._cand, self._count = None, 0

    def update(self, ecs):
        """Feeds one ECS; returns (switched, recommendation dict, reason)."""
        rec = self.pr.recommend(ecs, self.allowed, n_evidence=3)
        p = {r["combo"]: r["predicted_success"] for r in rec["ranking"]}
        best = rec["combo"]
        if self.current is None:
            self.current, self.current_success = best, p[best]
            return True, rec, f"initial choice: {best} predicted {p[best]:.2f}"
        self.current_success = p[self.current]
        if best == self.current or p[best] < p[self.current] + self.margin:
            self._cand, self._count = None, 0
            return False, rec, "kept"
        if best == self._cand:
            self._count += 1
        else:
            self._cand, self._count = best, 1
        if self._count < self.agreements:
            return False, rec, f"candidate {best} ({self._count}/{self.agreements})"
        old = self.current
        reason = (f"{best} predicted {p[best]:.2f} vs {old} {p[old]:.2f} "
                  f"(margin {self.margin}, {self.agreements} consecutive)")
        self.current, self.current_success = best, p[best]
        self._cand, self._count = None, 0
        return True, rec, reason


# --------------------------------------------------------------------------------------------
# `quadplan recommend`


def build_arg_parser():
    import argparse

    class Parser(argparse.ArgumentParser):
        def error(self, message):  # one line, exit 2, as every quadplan command
            sys.exit(_error(message))

    ap = Parser(
        prog="quadplan recommend",
        description="Recommend the front-end + back-end combination predicted to succeed most "
                    "on a map from its ECS; train the model from a results database; evaluate "
                    "it on held-out maps.")
    ap.add_argument("cloud", nargs="?", help="point cloud (PCD, PLY, .bt/.ot, .bin, .xyz)")
    ap.add_argument("--type", help="generated map type instead of a cloud (maze, obstacles, real)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the generated map")
    ap.add_argument("--p", type=float, help="maze wall-deletion probability")
    ap.add_argument("--gen-config", help="generator YAML (generate --config)")
    ap.add_argument("--origin", help="ECS box lower corner x,y,z [m] (ecs --origin)")
    ap.add_argument("--size", help="ECS box extent x,y,z [m] (ecs --size)")
    ap.add_argument("--ecs", help="the ECS itself: density,clutter,structure")
    ap.add_argument("--model", default=DEFAULT_MODEL,
                    help=f"model YAML (default {DEFAULT_MODEL})")
    ap.add_argument("--combos", help="only these combinations FRONT+BACK,...")
    ap.add_argument("--evidence", type=int, default=5, help="nearest training maps to show")
    ap.add_argument("--json", action="store_true", help="print JSON")
    ap.add_argument("--cli", help="quadplan_cli (default $QUADPLAN_CLI or the build's)")
    tr = ap.add_argument_group("training and evaluation")
    tr.add_argument("--train", metavar="DB", help="results database to learn from")
    tr.add_argument("--out", help="model YAML to write (with --train)")
    tr.add_argument("--method", default="knn", choices=METHODS)
    tr.add_argument("--k", type=int, help="neighbours (knn; default: leave-one-out choice)")
    tr.add_argument("--prior-maps", type=float, default=PRIOR_MAPS,
                    help="knn: weight in maps of each combination's overall training success "
                    f"rate in its prediction (default {PRIOR_MAPS:g}; 0: plain neighbour mean)")
    tr.add_argument("--holdout", type=float, default=0.3,
                    help="share of maps held out from training, by map hash (default 0.3)")
    tr.add_argument("--experiment", action="append", help="experiment id or name (repeatable)")
    tr.add_argument("--evaluate", metavar="DB",
                    help="success on the maps of DB the model was not trained on, vs every "
                    "fixed combination and the oracle; also 5-fold cross-validation")
    return ap


def _error(msg):
    print(f"quadplan: error: recommend: {' '.join(str(msg).split())}", file=sys.stderr)
    return 2


def _parse_combos(text):
    if not text:
        return None
    out = [c.strip() for c in text.split(",") if c.strip()]
    bad = [c for c in out if c.count("+") != 1]
    if bad or not out:
        raise SelectionError(f"--combos: expected FRONTEND+BACKEND,..., got '{text}'")
    return out


def _cli_path(a):
    from . import sweep

    cli = os.path.abspath(a.cli) if a.cli else sweep.default_cli()
    if not a.cli and not os.environ.get("QUADPLAN_CLI") and not os.path.isfile(cli):
        # An install space has no build/ folder: the CLI is <prefix>/lib/quadplan/quadplan_cli.
        installed = os.path.join(os.path.dirname(os.path.dirname(config_dir())), "..", "lib",
                                 "quadplan", "quadplan_cli")
        if os.path.isfile(installed):
            cli = os.path.normpath(installed)
    if not (os.path.isfile(cli) and os.access(cli, os.X_OK)):
        raise SelectionError(f"quadplan_cli not found or not executable: {cli} "
                             "(build first or pass --cli PATH)")
    return cli


def cmd_train(a):
    cli = _cli_path(a)
    table = select_combos(load_table(a.train, a.experiment), _parse_combos(a.combos))
    registry = registry_of(cli)
    check_registered({"combos": table["combos"]}, registry)
    if not 0 <= a.holdout < 1:
        raise SelectionError("--holdout must be in [0, 1)")
    tr, te = split_table(table, a.holdout)
    if len(tr["maps"]) < 2:
        raise SelectionError(f"only {len(tr['maps'])} training map(s) after holding out "
                             f"{len(te['maps'])}; need at least 2")
    fes = sorted({c.split("+")[0] for c in table["combos"]})
    bes = sorted({c.split("+")[1] for c in table["combos"]})
    source = {"database": os.path.basename(a.train),
              "experiments": a.experiment or "all",
              "maps": len(table["maps"]), "training_maps": len(tr["maps"]),
              "holdout": a.holdout}
    model = train(tr, a.method, a.k, {"frontends": fes, "backends": bes}, source,
                  [(m["type"], m["seed"]) for m in te["maps"]], a.prior_maps)
    save_model(model, a.out)
    msg = (f"trained {a.method} on {len(tr['maps'])} maps x {len(table['combos'])} "
           f"combinations ({len(te['maps'])} held out) -> {a.out}")
    if a.method == "knn":
        msg += f" (k = {model['knn']['k']})"
    print(msg)
    if te["maps"]:
        print("\n".join(evaluation_lines(evaluate(model, te["maps"]), "held-out maps")))
    return 0


def cmd_evaluate(a):
    model = load_model(a.model)
    table = load_table(a.evaluate, a.experiment)
    trained = {(t["type"], int(t["seed"])) for t in model["training_maps"]}
    missing = [c for c in model["combos"] if c not in table["combos"]]
    if missing:
        raise SelectionError(f"the database has no runs of {', '.join(missing)}")
    res, dres = model.get("ecs_resolution"), ecs_resolution_of(table["maps"])
    if res is not None and dres is not None and abs(res - dres) > 1e-9:
        raise SelectionError(f"the model's ECS are at {res:g} m voxels, the database's maps at "
                             f"{dres:g} m")
    test = [m for m in table["maps"] if (m["type"], m["seed"]) not in trained]
    ev = evaluate(model, test)
    # k is chosen inside each fold (leave-one-out on that fold's training maps) unless --k is
    # given: the model's own k was chosen on maps that are test maps of some fold.
    cv = cross_validate(select_combos(table, model["combos"]), model["method"], a.k,
                        prior_maps=a.prior_maps)
    if a.json:
        print(json.dumps({"held_out": ev, "cross_validation": cv}, indent=2))
    else:
        print("\n".join(evaluation_lines(ev, "held-out maps") +
                        evaluation_lines(cv, f"{cv['folds']}-fold cross-validation")))
    return 0


def cmd_recommend(a):
    model = load_model(a.model)
    allowed = _parse_combos(a.combos)
    if allowed:
        bad = [c for c in allowed if c not in model["combos"]]
        if bad:
            raise SelectionError(f"unknown combination(s) {', '.join(bad)}; the model has "
                                 f"{', '.join(model['combos'])}")
    if a.ecs:
        try:
            x = [float(v) for v in a.ecs.split(",")]
        except ValueError:
            raise SelectionError(f"--ecs: expected density,clutter,structure, got '{a.ecs}'")
        if len(x) != 3:
            raise SelectionError(f"--ecs: expected 3 numbers, got {len(x)}")
        if not (0 <= x[0] <= 1 and 0 <= x[1] < math.inf and 0 <= x[2] <= 1):
            raise SelectionError(f"--ecs: density and structure lie in [0, 1], clutter is a "
                                 f"finite number >= 0; got {a.ecs}")
        cli = _cli_path(a)
        source = "given"
    else:
        cli = _cli_path(a)
        if bool(a.cloud) == bool(a.type):
            raise SelectionError("give a CLOUD, or --type TYPE [--seed N], or --ecs D,C,S")
        extra = []
        if a.origin:
            extra += ["--origin=" + a.origin]
        if a.size:
            extra += ["--size=" + a.size]
        res = model.get("ecs_resolution")
        if a.cloud:
            if res is not None:  # the ECS on the voxel size the model was trained on
                extra += [f"--resolution={res:g}"]
            e = ecs_of_cloud(cli, a.cloud, extra)
            source = a.cloud
        else:
            if a.origin or a.size:
                raise SelectionError("--origin/--size apply to a CLOUD (a generated map "
                                     "has its generator's box)")
            gres = generator_resolution(a.gen_config)
            if res is not None and gres is not None and abs(gres - res) > 1e-9:
                raise SelectionError(
                    f"the model's ECS are at {res:g} m voxels, the generator's "
                    f"({a.gen_config or 'config/mapgen.yaml'}) at {gres:g} m: pass --gen-config "
                    f"with box.resolution {res:g} (e.g. config/selector_mapgen_fine.yaml)")
            gx = (["--p", str(a.p)] if a.p is not None else []) + \
                (["--config", a.gen_config] if a.gen_config else [])
            e = ecs_of_generated(cli, a.type, a.seed, gx)
            source = f"{a.type} seed {a.seed}"
        x = ecs_vector(e)
        if x is None:
            raise SelectionError(f"{source}: the ECS is undefined (no free voxel)")
    check_registered(model, registry_of(cli))
    rec = Predictor(model).recommend(x, allowed, a.evidence)
    rec["map"] = source
    if a.json:
        print(json.dumps(rec, indent=2))
        return 0
    d, c, s = x
    print(f"map: {source}; ECS density {d:.4f}, clutter {c:.4f}, structure {s:.4f}")
    print(f"recommended: {rec['combo']} (predicted success {rec['predicted_success']:.2f}, "
          f"{rec['method']} model {a.model})")
    print("predicted success (ties: median compute time, then trajectory time):")
    for r in rec["ranking"]:
        comp = r["median_compute_ms"]
        traj = r["median_traj_duration_s"]
        print(f"  {r['combo']:22s} {r['predicted_success']:.2f}   compute "
              f"{'-' if comp is None else f'{comp:.0f} ms':>8s}   trajectory "
              f"{'-' if traj is None else f'{traj:.1f} s':>7s}")
    if rec["evidence"]:
        print("nearest training maps (standardised ECS distance):")
        for ev in rec["evidence"]:
            de, ce, se = ev["ecs"]
            print(f"  {ev['type']:9s} seed {ev['seed']:<10d} ECS ({de:.3f}, {ce:.3f}, {se:.3f}) "
                  f"d={ev['distance']:.2f}  succeeded: {', '.join(ev['succeeded']) or 'none'}")
    return 0


# Vector options whose values start with a minus ("--origin -10,-5,0"): argparse would read the
# value as an option, so they are joined into "--origin=-10,-5,0" first.
VECTOR_OPTIONS = ("--origin", "--size", "--ecs")


def _join_vector_values(argv):
    out, i = [], 0
    while i < len(argv):
        if argv[i] in VECTOR_OPTIONS and i + 1 < len(argv):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv=None):
    ap = build_arg_parser()
    a = ap.parse_args(_join_vector_values(list(sys.argv[1:] if argv is None else argv)))
    try:
        if a.train:
            if not a.out:
                return _error("--train DB needs --out model.yaml")
            return cmd_train(a)
        if a.evaluate:
            return cmd_evaluate(a)
        return cmd_recommend(a)
    except SelectionError as e:
        return _error(e)
    except (OSError, ValueError) as e:
        return _error(e)


# --------------------------------------------------------------------------------------------
# The report's section (report.py): held-out evaluation from the runs of the database.

REPORT_MIN_MAPS = 10  # fewer maps with a defined ECS: no selection section worth reading


def report_rows(runs, maps, holdout=0.3, method="knn"):
    """(title, headers, rows, note) of the selection table, or (None, reason) when the data
    do not support one. Held-out split as `recommend --train --holdout`, plus 5-fold
    cross-validation, so the numbers match `recommend --evaluate`."""
    try:
        table = table_from_rows(runs, maps)
    except SelectionError as e:
        return None, str(e)
    if len(table["maps"]) < REPORT_MIN_MAPS or len(table["combos"]) < 2:
        return None, (f"{len(table['maps'])} map(s) with a defined ECS and "
                      f"{len(table['combos'])} combination(s): selection needs at least "
                      f"{REPORT_MIN_MAPS} maps and 2 combinations")
    tr, te = split_table(table, holdout)
    evs = []
    try:
        if len(tr["maps"]) >= 2 and te["maps"]:
            evs.append((f"held out ({len(te['maps'])} maps)",
                        evaluate(train(tr, method), te["maps"])))
        evs.append((f"5-fold ({len(table['maps'])} maps)", cross_validate(table, method)))
    except SelectionError as e:  # e.g. maps of two ECS resolutions in one database
        return None, str(e)
    headers = ["evaluation", "selector", "oracle", "best fixed",
               "selector - best fixed (95 % CI)", "maps won / lost (sign p)"] + table["combos"]
    rows = []
    for name, ev in evs:
        d = ev["selector_minus_best_fixed"]
        ci = d.get("ci95") or [0.0, 0.0]
        rows.append([name, f"{100 * ev['selected']:.1f}%", f"{100 * ev['oracle']:.1f}%",
                     f"{100 * ev['best_fixed_rate']:.1f}% ({ev['best_fixed']})",
                     f"{100 * d['mean']:+.1f} ({100 * ci[0]:+.1f} .. {100 * ci[1]:+.1f})",
                     f"{d['wins']} / {d['losses']} ({d['sign_p']:.2g})"] +
                    [f"{100 * ev['fixed'][c]:.1f}%" for c in table["combos"]])
    note = ("Success rate on maps not used for training: the combination the ECS selector "
            f"({method}, standardised density, clutter, structure) picks per map, the oracle "
            "(best combination per map) and every fixed combination. The best fixed "
            "combination is the one with the highest success on the training maps (per fold "
            "in the cross-validation), not on the held-out ones; selector minus best fixed is "
            "paired per map (percentile bootstrap over maps; exact sign test over the maps "
            "where they differ). Maps are held out by a hash of (type, seed), as "
            f"`scripts/quadplan recommend --train --holdout {holdout}`.")
    return ("Planner selection from the ECS", headers, rows, note), None
