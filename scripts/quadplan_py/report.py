"""Reports from a results database: the paper's tables and figures, CSV and OMPL log export.

Definitions (docs/benchmark.md):
  front-end success = frontend_status == 'success' over all runs of that front-end;
  total success     = status == 'success' (trajectory found, passed both the check and the
                      independent verify and, when flown, flown to the goal without a
                      crash) over the runs of that combination;
  Table II          = means over successful runs (front-end time over front-end successes).
A run that crashed, timed out or ran out of memory counts as a failure of every stage it
did not report.
"""

import argparse
import base64
import csv
import html
import json
import math
import os
import statistics
import sys

from . import db
from . import fileio
from . import paper

# The CSV columns the issue requires, in this order; further columns follow.
CSV_COLUMNS = [
    "map_type", "map_seed", "density", "clutter", "structure", "start", "goal", "frontend",
    "backend", "seed", "status", "failed_stage", "frontend_ms", "corridor_ms", "backend_ms",
    "traj_duration", "jerk_integral", "tracking_error_mean", "energy_rpm3", "collision",
]
CSV_EXTRA = [
    "experiment", "map_index", "total_ms", "validation_ms", "path_length", "num_polytopes",
    "distance_to_goal", "max_speed", "max_acc", "tracking_error_max", "flight_duration",
    "crashed", "reached_goal", "frontend_status", "corridor_status", "backend_status",
    "validation_status", "verify_status", "verdicts_disagree", "min_clearance",
    "flight_status", "exit_code", "wall_s", "peak_rss_kb", "mode",
    "worker", "message",
]
ECS_INDICES = ["density", "clutter", "structure"]
FRONTEND_ONLY_BACKENDS = ("none",)
GMM_SEED = 0


# --------------------------------------------------------------------------------------------
# Small helpers.


def is_success(r):
    return r.get("status") == "success"


def fe_success(r):
    return r.get("frontend_status") == "success"


def _order(names, preferred):
    rank = {n: i for i, n in enumerate(preferred)}
    return sorted(set(names), key=lambda n: (rank.get(n, len(rank)), n))


def frontends_in(runs):
    return _order((r["frontend"] for r in runs), paper.FRONTEND_ORDER)


def backends_in(runs, trajectory_only=True):
    bes = (r["backend"] for r in runs)
    if trajectory_only:
        bes = (b for b in bes if b not in FRONTEND_ONLY_BACKENDS)
    return _order(bes, paper.BACKEND_ORDER)


def map_types_in(items):
    return _order((r["map_type"] for r in items), paper.MAP_TYPE_ORDER)


def combos_in(runs):
    """(frontend, backend) pairs with a trajectory back-end, in paper order."""
    fes, bes = frontends_in(runs), backends_in(runs)
    present = {(r["frontend"], r["backend"]) for r in runs}
    return [(f, b) for f in fes for b in bes if (f, b) in present]


def combo_label(f, b):
    return f"{paper.frontend_label(f)}+{paper.backend_label(b)}"


def pct(k, n):
    return None if n == 0 else 100.0 * k / n


def mean(vals):
    vals = [v for v in vals if v is not None]
    return (sum(vals) / len(vals)) if vals else None


def median(vals):
    vals = [v for v in vals if v is not None]
    return statistics.median(vals) if vals else None


def fmt_pct(v):
    return "–" if v is None else f"{v:.1f}%"


def fmt_num(v, digits=2):
    return "–" if v is None else f"{v:.{digits}f}"


def _fmt_rate(k, n):
    return "–" if n == 0 else f"{100.0 * k / n:.1f}% ({k}/{n})"


class Table:
    def __init__(self, headers, rows, title=None, note=None):
        self.headers, self.rows, self.title, self.note = headers, rows, title, note

    def md(self):
        out = []
        if self.title:
            out.append(f"**{self.title}**\n")
        out.append("| " + " | ".join(self.headers) + " |")
        out.append("|" + "|".join("---" for _ in self.headers) + "|")
        for r in self.rows:
            out.append("| " + " | ".join(str(c) for c in r) + " |")
        if self.note:
            out.append(f"\n{self.note}")
        return "\n".join(out) + "\n"

    def html(self):
        out = []
        if self.title:
            out.append(f"<h4>{html.escape(self.title)}</h4>")
        out.append("<table><thead><tr>" + "".join(f"<th>{html.escape(h)}</th>"
                                                   for h in self.headers) + "</tr></thead><tbody>")
        for r in self.rows:
            out.append("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>")
        out.append("</tbody></table>")
        if self.note:
            out.append(f"<p class='note'>{html.escape(self.note)}</p>")
        return "\n".join(out)


# --------------------------------------------------------------------------------------------
# Tables I and II.


def table1(runs):
    """{map_type: {frontend: {"fe": (k, n), "total": {backend: (k, n)}}}}."""
    out = {}
    bes = backends_in(runs)
    for mt in map_types_in(runs):
        rm = [r for r in runs if r["map_type"] == mt]
        out[mt] = {}
        for f in frontends_in(rm):
            rf = [r for r in rm if r["frontend"] == f]
            row = {"fe": (sum(fe_success(r) for r in rf), len(rf)), "total": {}}
            for b in bes:
                rb = [r for r in rf if r["backend"] == b]
                row["total"][b] = (sum(is_success(r) for r in rb), len(rb))
            out[mt][f] = row
    return out


def _metric(r, name):
    if name == "tracking_error_cm":
        v = r.get("tracking_error_mean")
        return None if v is None else 100.0 * v
    if name == "rpm3_e10":
        v = r.get("energy_rpm3")
        return None if v is None else v / 1e10
    return r.get(name)


# Table II's columns: the paper's metrics, then ours the paper has no column for.
TABLE2_METRICS = paper.TABLE2_METRICS + ["energy_wh"]


def table2(runs):
    """{frontend: {"frontend_ms": (mean, n), "n": {b: n}, metric: {backend: mean}}}."""
    out = {}
    for f in frontends_in(runs):
        rf = [r for r in runs if r["frontend"] == f]
        fe_ok = [r for r in rf if fe_success(r)]
        row = {"frontend_ms": (mean(r.get("frontend_ms") for r in fe_ok), len(fe_ok)), "n": {}}
        for m in TABLE2_METRICS:
            row[m] = {}
        for b in backends_in(runs):
            ok = [r for r in rf if r["backend"] == b and is_success(r)]
            row["n"][b] = len(ok)
            for m in TABLE2_METRICS:
                row[m][b] = mean(_metric(r, m) for r in ok)
        out[f] = row
    return out


def table1_tables(t1, runs):
    bes = backends_in(runs)
    headers = ["Map", "Front-end", "Front-end success", "paper"]
    for b in bes:
        headers += [f"Total {paper.backend_label(b)}", "paper"]
    rows = []
    for mt, fes in t1.items():
        for f, row in fes.items():
            ref = paper.TABLE1.get(mt, {}).get(f, {})
            cells = [paper.map_type_label(mt), paper.frontend_label(f), _fmt_rate(*row["fe"]),
                     fmt_pct(ref.get("frontend"))]
            for b in bes:
                cells += [_fmt_rate(*row["total"].get(b, (0, 0))), fmt_pct(ref.get(b))]
            rows.append(cells)
    return Table(headers, rows, "Table I: planning success rate per map type",
                 "Cells: ours as success% (successes/runs); 'paper' = the paper's Table I.")


T2_HEADERS = [("total_ms", "Total comp. (ms)", 0), ("traj_duration", "Traj. time (s)", 2),
              ("jerk_integral", "Jerk sq. (m²/s⁵)", 2),
              ("tracking_error_cm", "Track. err. (cm)", 1), ("rpm3_e10", "RPM³ ×1e10", 2),
              ("energy_wh", "Energy (Wh)", 3)]


def table2_tables(t2, runs):
    tables = []
    for b in backends_in(runs):
        headers = ["Front-end", "successful runs", "Front-end comp. (ms)", "paper"]
        for _, label, _ in T2_HEADERS:
            headers += [label, "paper"]
        rows = []
        for f, row in t2.items():
            ref = paper.TABLE2.get(f, {})
            fe_ms, _ = row["frontend_ms"]
            cells = [paper.frontend_label(f), row["n"].get(b, 0), fmt_num(fe_ms, 1),
                     fmt_num(ref.get("frontend_ms"), 0)]
            for key, _, digits in T2_HEADERS:
                cells += [fmt_num(row[key].get(b), digits),
                          fmt_num((ref.get(key) or {}).get(b), digits)]
            rows.append(cells)
        tables.append(Table(headers, rows, f"Table II ({paper.backend_label(b)}): successful runs, "
                            "all maps", "Means over successful runs; front-end time over runs "
                            "whose front-end succeeded."))
    return tables


def _decile(vals, k):
    """The k-th decile (k = 1..9; 5 is the median), linear between order statistics."""
    vals = [v for v in vals if v is not None]
    if len(vals) < 2:
        return vals[0] if vals else None
    return statistics.quantiles(vals, n=10, method="inclusive")[k - 1]


def flight_spread_table(runs):
    """Tracking error and electrical energy of the flown successes per combination, with their
    spread (median and 10th-90th percentile), and the disturbance profile they flew."""
    rows = []
    for f, b in combos_in(runs):
        ok = [r for r in runs if r["frontend"] == f and r["backend"] == b and is_success(r)
              and r.get("tracking_error_mean") is not None]
        if not ok:
            continue
        err = [100.0 * r["tracking_error_mean"] for r in ok]
        wh = [r.get("energy_wh") for r in ok]
        cells = [combo_label(f, b), len(ok),
                 ", ".join(sorted({r.get("flight_profile") or "–" for r in ok}))]
        for vals, digits in ((err, 1), (wh, 3)):
            cells += [fmt_num(_decile(vals, 5), digits),
                      f"{fmt_num(_decile(vals, 1), digits)}–{fmt_num(_decile(vals, 9), digits)}"]
        rows.append(cells)
    return Table(["Combination", "flights", "profile", "Track. err. median (cm)", "p10–p90",
                  "Energy median (Wh)", "p10–p90"], rows,
                 "Flights: tracking error and energy per combination",
                 "Successful flown runs; the paper's Table II gives means only (1.3-3.6 cm).")


NODE_STAGES = ("frontend", "corridor", "backend")


def _stats_of(r):
    st = r.get("stats")
    if isinstance(st, str):
        try:
            st = json.loads(st)
        except ValueError:
            return {}
    return st if isinstance(st, dict) else {}


def node_graph_table(runs):
    """Per stage of the runs that went through the ROS node graph (roslaunch sweeps): the
    stage's own compute time, its request-to-answer latency and the difference, the node
    graph's overhead (transport, serialisation, map lookups). None without such runs."""
    rows = []
    for stage in NODE_STAGES:
        lat, over, own, in_node, transport = [], [], [], [], []
        for r in runs:
            st = _stats_of(r).get(stage)
            if not isinstance(st, dict) or st.get("latency") is None:
                continue
            lat.append(1e3 * float(st["latency"]))
            for key, into in (("node_overhead", over), ("node_in_node", in_node),
                              ("node_transport", transport)):
                if st.get(key) is not None:
                    into.append(1e3 * float(st[key]))
            own.append(r.get(f"{stage}_ms"))
        if lat:
            rows.append([stage, len(lat), fmt_num(median([v for v in own if v is not None]), 1),
                         fmt_num(median(lat), 1), fmt_num(median(over), 1),
                         fmt_num(_decile(over, 9), 1), fmt_num(median(in_node), 1),
                         fmt_num(median(transport), 1)])
    if not rows:
        return None
    return Table(["stage", "runs", "compute median (ms)", "latency median (ms)",
                  "node overhead median (ms)", "overhead p90 (ms)", "of which in the node (ms)",
                  "of which transport (ms)"], rows,
                 "Node graph: request-to-answer latency per stage",
                 "Latency: from the stage's input leaving its sender (the request, or the previous "
                 "node's publish) to this stage's answer reaching the orchestrator. Overhead: "
                 "what the node graph adds to the pipeline, from the input leaving to this "
                 "node's publish (the back-end: to the orchestrator's receipt), minus compute "
                 "(the back-end's validation and verify count as compute); in the node = the "
                 "node's callback (entry to publish) minus compute, transport = the rest "
                 "(the input's serialisation, the wire, the wake-up).")


def verdict_line(runs):
    """The check (validation) against the independent verify: how often they disagree."""
    both = [r for r in runs if r.get("verdicts_disagree") is not None]
    dis = [r for r in both if r["verdicts_disagree"]]
    check_only = sum(r.get("validation_status") == "success" for r in dis)
    crashed = sum(1 for r in runs if str(r.get("status", "")).startswith("flight:"))
    return (f"Check vs verify: {len(dis)} disagreement(s) in {len(both)} run(s) with both "
            f"verdicts ({check_only} passed by the check only, {len(dis) - check_only} by "
            f"verify only); a run is a success only if both pass. Flown runs that crashed or "
            f"missed the goal: {crashed}.")


def status_table(runs):
    cats = {}
    for r in runs:
        cats.setdefault((r["frontend"], r["backend"]), {}).setdefault(r["status"], 0)
        cats[(r["frontend"], r["backend"])][r["status"]] += 1
    statuses = sorted({r["status"] for r in runs}, key=lambda s: (s != "success", s))
    fes, bes = frontends_in(runs), backends_in(runs, trajectory_only=False)
    rows = []
    for f in fes:
        for b in bes:
            c = cats.get((f, b))
            if c:
                rows.append([f"{f}+{b}", sum(c.values())] + [c.get(s, 0) for s in statuses])
    return Table(["Combination", "runs"] + statuses, rows, "Run status counts")


# --------------------------------------------------------------------------------------------
# Map-level aggregates, ECS, clusters.


def per_map_success(runs):
    """{map_id: combos succeeded (sum over combos of the success fraction over seeds)}."""
    by = {}
    for r in runs:
        if r["backend"] in FRONTEND_ONLY_BACKENDS:
            continue
        by.setdefault(r["map_id"], {}).setdefault((r["frontend"], r["backend"]), []).append(
            is_success(r))
    return {m: sum(sum(v) / len(v) for v in combos.values()) for m, combos in by.items()}


def ecs_matrix(maps):
    """(maps with all three indices defined, N x 3 numpy array)."""
    import numpy as np

    ok = [m for m in maps if all(m.get(k) is not None for k in ECS_INDICES)]
    return ok, np.array([[m[k] for k in ECS_INDICES] for m in ok], dtype=float).reshape(-1, 3)


def gmm_clusters(X, n=2, seed=GMM_SEED):
    """Labels of a seeded n-component GaussianMixture, clusters ordered by mean density.

    The indices are z-scored first (their ranges differ; the k-means initialisation is not
    scale invariant). Returns (labels, means, weights) with means in the original units, or
    None when there are fewer distinct maps than n.
    """
    import numpy as np
    from sklearn.mixture import GaussianMixture

    X = np.asarray(X, dtype=float)
    if len(X) < n or len(np.unique(X, axis=0)) < n:
        return None
    std = X.std(axis=0)
    Z = (X - X.mean(axis=0)) / np.where(std > 0, std, 1.0)
    g = GaussianMixture(n_components=n, covariance_type="full", random_state=seed, n_init=3,
                        reg_covar=1e-4)
    raw = g.fit_predict(Z)
    used = sorted(set(int(v) for v in raw))
    means = np.array([X[raw == k].mean(axis=0) for k in used])
    order = np.lexsort((means[:, 2], means[:, 1], means[:, 0]))
    relabel = {used[int(old)]: new for new, old in enumerate(order)}
    labels = np.array([relabel[int(v)] for v in raw])
    weights = np.array([np.mean(labels == k) for k in range(len(used))])
    return labels, means[order], weights


def ecs_bins(values, nbins=5):
    """Quantile bin edges for the values (fewer bins when there are few distinct values)."""
    import numpy as np

    v = np.array(sorted(values), dtype=float)
    k = min(nbins, len(np.unique(v)))
    if k == 0:
        return []
    if k == 1:
        return [float(v[0]), float(v[0])]
    edges = np.quantile(v, np.linspace(0, 1, k + 1))
    edges = np.unique(edges)
    return [float(e) for e in edges]


def bin_index(x, edges):
    """Index of the bin of x (bins closed on the right; the first also on the left)."""
    if x is None or len(edges) < 2:
        return None
    for i in range(len(edges) - 1):
        if x <= edges[i + 1]:
            return i
    return len(edges) - 2


def success_vs_ecs(runs, maps, nbins=5):
    """{index: {"edges": [...], "rows": {(f, b): [(k, n) per bin]}}}."""
    out = {}
    by_id = {m["id"]: m for m in maps}
    combos = combos_in(runs)
    for idx in ECS_INDICES:
        vals = [m[idx] for m in maps if m.get(idx) is not None]
        edges = ecs_bins(vals, nbins)
        if len(edges) < 2:
            continue
        nb = len(edges) - 1
        rows = {c: [[0, 0] for _ in range(nb)] for c in combos}
        for r in runs:
            c = (r["frontend"], r["backend"])
            m = by_id.get(r["map_id"])
            if c not in rows or m is None:
                continue
            i = bin_index(m.get(idx), edges)
            if i is None:
                continue
            rows[c][i][0] += is_success(r)
            rows[c][i][1] += 1
        out[idx] = {"edges": edges, "rows": {c: [tuple(x) for x in v] for c, v in rows.items()}}
    return out


def success_vs_ecs_tables(sve):
    tables = []
    for idx, d in sve.items():
        e = d["edges"]
        headers = ["Combination"] + [f"{e[i]:.3f}–{e[i + 1]:.3f}" for i in range(len(e) - 1)]
        rows = [[combo_label(*c)] + [_fmt_rate(k, n) for k, n in v] for c, v in d["rows"].items()]
        tables.append(Table(headers, rows, f"Success rate vs {idx} (quantile bins)"))
    return tables


def rank_combos(runs):
    """[(combo, success%, k, n, median total ms)] best first: success, then median time."""
    out = []
    for c in combos_in(runs):
        rc = [r for r in runs if (r["frontend"], r["backend"]) == c]
        k = sum(is_success(r) for r in rc)
        med = median(r.get("total_ms") for r in rc if is_success(r))
        out.append((c, pct(k, len(rc)), k, len(rc), med))
    out.sort(key=lambda x: (-(x[1] or 0.0), x[4] if x[4] is not None else math.inf,
                            combo_label(*x[0])))
    return out


def guideline_groups(runs, maps, real_clusters):
    """[(group label, runs)]: per map type, per real-map GMM cluster, per clutter tertile."""
    groups = [(f"map type: {paper.map_type_label(mt)}", [r for r in runs if r["map_type"] == mt])
              for mt in map_types_in(runs)]
    if real_clusters:
        for k, ids in sorted(real_clusters.items()):
            groups.append((f"real-map ECS cluster {k}", [r for r in runs if r["map_id"] in ids]))
    vals = [m["clutter"] for m in maps if m.get("clutter") is not None]
    edges = ecs_bins(vals, 3)
    if len(edges) >= 3:
        names = ["low", "medium", "high"] if len(edges) == 4 else [
            f"bin {i}" for i in range(len(edges) - 1)]
        by_id = {m["id"]: m for m in maps}
        for i in range(len(edges) - 1):
            ids = {mid for mid, m in by_id.items() if bin_index(m.get("clutter"), edges) == i}
            groups.append((f"clutter {names[i]} ({edges[i]:.3f}–{edges[i + 1]:.3f})",
                           [r for r in runs if r["map_id"] in ids]))
    return [(g, rs) for g, rs in groups if rs]


def guideline_table(runs, maps, real_clusters):
    rows = []
    for label, rs in guideline_groups(runs, maps, real_clusters):
        ranked = rank_combos(rs)
        if not ranked:
            continue
        best = ranked[0]
        second = ranked[1] if len(ranked) > 1 else None
        ref = ""
        if label.startswith("map type: "):
            mt = next((m for m in paper.MAP_TYPE_LABELS if
                       paper.map_type_label(m) == label[len("map type: "):]), None)
            pb = paper.paper_best_combo(mt) if mt else None
            if pb:
                ref = f"{combo_label(pb[0], pb[1])} ({pb[2]:.1f}%)"
        rows.append([label, combo_label(*best[0]), _fmt_rate(best[2], best[3]),
                     fmt_num(best[4], 1),
                     f"{combo_label(*second[0])} ({fmt_pct(second[1])})" if second else "–",
                     ref or "–"])
    return Table(["Environment", "Best combination", "success", "median total ms",
                  "runner-up", "paper (Table I best)"], rows,
                 "Guidelines recomputed: best combination by success, then median total time",
                 "Paper's guideline: " + paper.GUIDELINE_TEXT)


# --------------------------------------------------------------------------------------------
# Throughput and projection.


def throughput(runs, maps, cores=None, workers=(4, 16, 64), combos=paper.PAPER_COMBOS,
               paper_maps=None):
    """Episodes per minute per core and projected wall time of the paper's sweep."""
    paper_maps = paper_maps or paper.PAPER_MAPS
    cores = cores or os.cpu_count() or 1
    walls = [r["wall_s"] for r in runs if r.get("wall_s")]
    if not walls:
        return None
    mean_ep = sum(walls) / len(walls)
    per_type = {}
    for mt in map_types_in(runs):
        w = [r["wall_s"] for r in runs if r["map_type"] == mt and r.get("wall_s")]
        g = [m["gen_wall_s"] for m in maps if m["map_type"] == mt and m.get("gen_wall_s")]
        per_type[mt] = (sum(w) / len(w) if w else mean_ep, sum(g) / len(g) if g else 0.0)
    gens = [m["gen_wall_s"] for m in maps if m.get("gen_wall_s")]
    mean_gen = sum(gens) / len(gens) if gens else 0.0
    serial = 0.0
    extrapolated = []
    for mt, n in paper_maps.items():
        ep, gen = per_type.get(mt, (mean_ep, mean_gen))
        if mt not in per_type:
            extrapolated.append(mt)
        serial += n * (combos * ep + gen)
    return {"episodes": len(walls), "mean_episode_s": mean_ep,
            "episodes_per_min_per_core": 60.0 / mean_ep if mean_ep > 0 else None,
            "per_type": per_type, "serial_s": serial, "cores": cores,
            "machine_s": serial / cores, "workers": {n: serial / n for n in workers},
            "extrapolated_types": extrapolated, "combos": combos,
            "paper_maps": dict(paper_maps)}


def _hms(s):
    s = int(round(s))
    return f"{s // 3600}h{(s % 3600) // 60:02d}m{s % 60:02d}s"


def throughput_lines(tp):
    if tp is None:
        return ["No timed runs: no throughput to report."]
    maps = " + ".join(f"{n} {mt}" for mt, n in tp["paper_maps"].items())
    lines = [
        f"Measured: {tp['episodes']} episodes, mean wall time {tp['mean_episode_s'] * 1000:.1f} ms"
        f" per episode (one at a time; a batch's process start shared by its episodes) = "
        f"{tp['episodes_per_min_per_core']:.1f} episodes/min/core.",
    ]
    for mt, (ep, gen) in tp["per_type"].items():
        lines.append(f"  {mt}: {ep * 1000:.1f} ms/episode, {gen * 1000:.1f} ms/map generation")
    lines.append(f"Projected paper sweep ({maps} maps x {tp['combos']} combinations = "
                 f"{sum(tp['paper_maps'].values()) * tp['combos']} episodes):")
    lines.append(f"  1 core: {_hms(tp['serial_s'])}; this machine ({tp['cores']} cores, one "
                 f"episode per core): {_hms(tp['machine_s'])}")
    for n, s in tp["workers"].items():
        lines.append(f"  {n} Dask workers (1 thread each): {_hms(s)}")
    if tp["extrapolated_types"]:
        lines.append(f"  (no measurements for {', '.join(tp['extrapolated_types'])}: used the "
                     "overall mean)")
    return lines


# --------------------------------------------------------------------------------------------
# Figures.


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


MARKERS = {"maze": "s", "obstacles": "^", "real": "o"}


def fig_ecs_scatter(maps, success, n_combos, path):
    plt = _plt()
    pairs = [("density", "clutter"), ("density", "structure"), ("clutter", "structure")]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    sc = None
    for ax, (x, y) in zip(axes, pairs):
        for mt in map_types_in(maps):
            ms = [m for m in maps if m["map_type"] == mt and m.get(x) is not None and
                  m.get(y) is not None]
            if not ms:
                continue
            sc = ax.scatter([m[x] for m in ms], [m[y] for m in ms],
                            c=[success.get(m["id"], 0.0) for m in ms], cmap="viridis", vmin=0,
                            vmax=max(n_combos, 1), marker=MARKERS.get(mt, "D"), s=28,
                            edgecolors="k", linewidths=0.3, label=paper.map_type_label(mt))
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    if sc is not None:
        fig.colorbar(sc, ax=axes, label=f"combinations succeeded (of {n_combos})")
    fig.suptitle("Fig. 4: ECS of all maps, coloured by how many combinations succeeded")
    with fileio.atomic_open(path, "wb") as f:
        fig.savefig(f, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)


def fig_gmm(real_maps, labels, path):
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5))
    colors = ["k", "tab:orange", "tab:blue", "tab:green"]
    for ax, (x, y) in zip(axes, [("density", "clutter"), ("density", "structure")]):
        for k in sorted(set(labels)):
            ms = [m for m, lab in zip(real_maps, labels) if lab == k]
            ax.scatter([m[x] for m in ms], [m[y] for m in ms], c=colors[k % len(colors)], s=28,
                       label=f"cluster {k} ({len(ms)})")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Fig. 5: GMM clusters (n = 2) of the real maps' ECS")
    with fileio.atomic_open(path, "wb") as f:
        fig.savefig(f, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)


def fig_success_vs_ecs(sve, path):
    plt = _plt()
    fig, axes = plt.subplots(1, max(len(sve), 1), figsize=(5 * max(len(sve), 1), 4.2),
                             squeeze=False)
    for ax, (idx, d) in zip(axes[0], sve.items()):
        e = d["edges"]
        centers = [(e[i] + e[i + 1]) / 2 for i in range(len(e) - 1)]
        for c, v in d["rows"].items():
            ys = [pct(k, n) for k, n in v]
            xs = [x for x, y in zip(centers, ys) if y is not None]
            ax.plot(xs, [y for y in ys if y is not None], marker="o", label=combo_label(*c))
        ax.set_xlabel(f"{idx} (bin centre)")
        ax.set_ylabel("success (%)")
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Success rate per combination against each ECS index")
    with fileio.atomic_open(path, "wb") as f:
        fig.savefig(f, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)


# --------------------------------------------------------------------------------------------
# Export.


def _cell(v):
    if v is None:
        return ""
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return v


# Type (Table Schema names: string, integer, number, boolean), unit and meaning of every CSV
# column, written next to the CSV as <name>.schema.json. Booleans are 0/1, missing values empty.
CSV_SCHEMA = {
    "map_type": ("string", "", "maze | obstacles | real"),
    "map_seed": ("integer", "", "seed the map was generated with"),
    "density": ("number", "1", "ECS density: occupied share of the box, [0, 1]"),
    "clutter": ("number", "1", "ECS clutter: robot radius / largest free distance (empty: undefined)"),
    "structure": ("number", "1", "ECS structure: share of occupied voxels with a free 6-neighbour"),
    "start": ("string", "m", "start position, JSON [x, y, z]"),
    "goal": ("string", "m", "goal position, JSON [x, y, z]"),
    "frontend": ("string", "", "front-end planner"),
    "backend": ("string", "", "back-end ('none': front-end only)"),
    "seed": ("integer", "", "episode seed"),
    "status": ("string", "", "success | <stage>:<status> | crash:SIG.. | timeout | oom | ..."),
    "failed_stage": ("string", "", "'' | frontend | corridor | backend | validation | verify | flight"),
    "frontend_ms": ("number", "ms", "front-end compute time"),
    "corridor_ms": ("number", "ms", "corridor compute time"),
    "backend_ms": ("number", "ms", "back-end compute time"),
    "traj_duration": ("number", "s", "trajectory duration"),
    "jerk_integral": ("number", "m^2/s^5", "integral of the squared jerk"),
    "tracking_error_mean": ("number", "m", "mean |p - p_ref| over the flight"),
    "energy_rpm3": ("number", "RPM^3", "mean rotor speed cubed over rotors and time"),
    "collision": ("boolean", "", "the independent check found a collision with the map"),
    "experiment": ("string", "", "experiment name"),
    "map_index": ("integer", "", "position of the map in the sweep"),
    "total_ms": ("number", "ms", "frontend_ms + corridor_ms + backend_ms"),
    "validation_ms": ("number", "ms", "independent check time"),
    "path_length": ("number", "m", "front-end path length"),
    "num_polytopes": ("integer", "", "corridor polytopes"),
    "distance_to_goal": ("number", "m", "trajectory end to goal"),
    "max_speed": ("number", "m/s", "maximum trajectory speed"),
    "max_acc": ("number", "m/s^2", "maximum trajectory acceleration"),
    "tracking_error_max": ("number", "m", "maximum |p - p_ref| over the flight"),
    "flight_duration": ("number", "s", "time until the vehicle stayed in the goal region"),
    "crashed": ("boolean", "", "the flight crashed"),
    "reached_goal": ("boolean", "", "the flight ended in the goal region"),
    "frontend_status": ("string", "", "front-end status"),
    "corridor_status": ("string", "", "corridor status"),
    "backend_status": ("string", "", "back-end status"),
    "validation_status": ("string", "", "independent check status"),
    "flight_status": ("string", "", "flight status"),
    "verify_status": ("string", "", "independent verification (raw-point clearance) status"),
    "verdicts_disagree": ("boolean", "", "the check and the independent verification disagree"),
    "min_clearance": ("number", "m", "smallest distance from the trajectory to a raw map point"),
    "exit_code": ("integer", "", "exit code of the episode process"),
    "wall_s": ("number", "s", "wall time of the episode process"),
    "peak_rss_kb": ("integer", "KiB", "peak resident memory of the episode process"),
    "mode": ("string", "", "batch | ros"),
    "worker": ("string", "", "host (and worker) that ran the episode"),
    "message": ("string", "", "failure reasons"),
}
# pandas dtypes for the schema types (nullable, since any measurement may be missing).
PANDAS_DTYPES = {"string": "string", "integer": "Int64", "number": "float64",
                 "boolean": "boolean"}


def csv_schema():
    cols = CSV_COLUMNS + CSV_EXTRA
    missing = [c for c in cols if c not in CSV_SCHEMA]
    if missing:
        raise KeyError(f"CSV columns without a schema entry: {missing}")
    return {"fields": [{"name": c, "type": CSV_SCHEMA[c][0], "unit": CSV_SCHEMA[c][1],
                        "description": CSV_SCHEMA[c][2]} for c in cols],
            "missingValues": [""], "trueValues": ["1"], "falseValues": ["0"]}


def schema_path(csv_path):
    base = csv_path[:-4] if csv_path.lower().endswith(".csv") else csv_path
    return base + ".schema.json"


def pandas_dtypes(schema):
    """{column: pandas dtype} for pandas.read_csv(..., dtype=..., keep_default_na=False,
    na_values=[""]) from a schema written by export_csv."""
    return {f["name"]: PANDAS_DTYPES[f["type"]] for f in schema["fields"]}


def export_csv(runs, path):
    cols = CSV_COLUMNS + CSV_EXTRA
    schema = csv_schema()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with fileio.atomic_open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in runs:
            w.writerow([_cell(r.get(c)) for c in cols])
    with fileio.atomic_open(schema_path(path), "w") as f:
        json.dump(schema, f, indent=1)
        f.write("\n")
    return len(runs)


def _flatten(d, prefix=""):
    out = {}
    for k, v in (d or {}).items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _real(v):
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        return ""
    return repr(float(v))


def _nospace(s):
    return "".join(ch if not ch.isspace() else "_" for ch in str(s)) or "UNKNOWN"


def _decoded(v):
    return json.loads(v) if isinstance(v, str) else (v or {})


def _scaled(v, factor):
    return None if v is None else v * factor


def _ompl_preamble(m, e, rs, statuses, backends, name):
    """Experiment part of one log: the map, the machine, limits, the status enum."""
    try:
        import yaml

        budgets = (yaml.safe_load(e.get("config") or "") or {}).get("budgets") or {}
    except Exception:  # noqa: BLE001 - the log is still useful without the limits
        budgets = {}
    req = (m.get("params") or {}).get("request") or {}
    # Experiment properties become columns of OMPL's experiments table: one token each.
    props = [("map_seed", "INTEGER", m["map_seed"]), ("map_index", "INTEGER", m.get("map_index"))]
    props += [(k, "REAL", m.get(k)) for k in ECS_INDICES] + [("p", "REAL", req.get("p"))]
    props = [(k, t, v) for k, t, v in props if v is not None]
    assert not {k for k, _, _ in props} & OMPL_EXPERIMENT_COLUMNS
    lines = ["quadplan version 0.1.0", f"Experiment {name}",
             f"{len(props)} experiment properties"]
    lines += [f"{k} {t} = {v}" for k, t, v in props]
    lines += [f"Running on {_nospace(rs[0].get('worker') or e.get('hostname'))}",
              f"Starting at {e.get('created') or db.now_iso()}",
              "<<<|", f"map_type = {m['map_type']}", f"map_file = {m.get('file')}",
              f"start = {json.dumps(m.get('start'))}", f"goal = {json.dumps(m.get('goal'))}",
              f"experiment = {e.get('name')}", f"backends = {', '.join(backends)}", "|>>>",
              "<<<|", f"{e.get('cpu') or 'unknown cpu'}, {e.get('cores') or '?'} cores", "|>>>",
              f"{m['map_seed']} is the random seed",
              f"{float(budgets.get('episode_timeout_s') or 0)!r} seconds per run",
              f"{float(budgets.get('memory_mb') or 0)!r} MB per run",
              f"{len({r['seed'] for r in rs})} runs per planner",
              f"{sum(r.get('wall_s') or 0.0 for r in rs)!r} seconds spent to collect the data",
              "1 enum type", "|".join([OMPL_STATUS_ENUM] + statuses)]
    return lines


# OMPL's reader turns "<name words> <TYPE>" into a column <name_words> of the runs table, so
# names must be unique, SQL identifiers once joined by '_', and must not be the table's own
# columns; planner statistics get a "frontend " prefix (a planner's own `time` statistic
# would otherwise clash with OMPL's run time `time`). The enum is named after its column, as
# Planner Arena looks it up; "frontend_status" keeps it apart from OMPL's own `status` enum.
OMPL_TYPES = ("BOOLEAN", "INTEGER", "REAL", "ENUM")
OMPL_RESERVED = {"id", "experimentid", "plannerid"}
# The reader's own experiments columns, which experiment properties must not repeat.
OMPL_EXPERIMENT_COLUMNS = {"id", "name", "totaltime", "timelimit", "memorylimit", "runcount",
                           "version", "hostname", "cpuinfo", "date", "seed", "setup"}
OMPL_STATUS_ENUM = "frontend_status"


def _ompl_words(s):
    """A property name as space-separated lowercase [a-z0-9] words (no leading digit)."""
    words = "".join(ch if ch.isascii() and ch.isalnum() else " " for ch in str(s).lower()).split()
    if not words:
        return "unnamed"
    if words[0][0].isdigit():
        words[0] = "n" + words[0]
    return " ".join(words)


def _ompl_columns(stat_types, backends):
    """(property name, OMPL type, unit) of every run column, in log order."""
    cols = [("time", "REAL", "s"), ("memory", "REAL", "MB"), ("solved", "BOOLEAN", ""),
            (OMPL_STATUS_ENUM.replace("_", " "), "ENUM", ""), ("solution length", "REAL", "m"),
            ("seed", "INTEGER", "")]
    cols += [("frontend " + _ompl_words(k), t, "") for k, t in stat_types]
    for b in backends:
        w = _ompl_words(b)
        cols += [(f"{w} solved", "BOOLEAN", ""), (f"{w} total time", "REAL", "s"),
                 (f"{w} trajectory duration", "REAL", "s"),
                 (f"{w} jerk integral", "REAL", "m^2/s^5"),
                 (f"{w} tracking error mean", "REAL", "m"),
                 (f"{w} energy rpm3", "REAL", "RPM^3")]
    seen = set()
    for name, typ, _ in cols:
        col = name.replace(" ", "_")
        if typ not in OMPL_TYPES or col in OMPL_RESERVED or col in seen:
            raise ValueError(f"OMPL log: bad or duplicate property '{name} {typ}'")
        seen.add(col)
    return cols


def _ompl_stat_types(runs):
    """Front-end statistic keys over the export with INTEGER/REAL types (one type per key for
    every log, so logs of one export load into one database)."""
    vals = {}
    for r in runs:
        for k, v in (_decoded(r.get("stats")).get("frontend") or {}).items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                vals.setdefault(k, []).append(v)
    # Keys that differ only in punctuation/case would map to one column: keep the first.
    out, names = [], set()
    for k in sorted(vals):
        w = _ompl_words(k)
        if w in names:
            continue
        names.add(w)
        integral = all(math.isfinite(v) and float(v).is_integer() for v in vals[k])
        out.append((k, "INTEGER" if integral else "REAL"))
    return out


def _ompl_value(v, typ):
    if typ == "INTEGER":
        return "" if v is None or not math.isfinite(v) else str(int(v))
    return _real(v)


def _ompl_planner(f, rf, statuses, backends, stat_types):
    """One planner block: the front-end's settings, property names, one run per seed."""
    params = _flatten(_decoded(rf[0].get("params")).get(f))
    lines = [f, f"{len(params)} common properties"]
    lines += [f"{k} = {_oneline(params[k])}" for k in sorted(params)]
    cols = _ompl_columns(stat_types, backends)
    seeds = sorted({r["seed"] for r in rf})
    lines += [f"{len(cols)} properties for each run"] + [f"{n} {t}" for n, t, _ in cols]
    lines.append(f"{len(seeds)} runs")
    for s in seeds:
        # The front-end's own numbers: from its front-end-only run if any, else any back-end's.
        rep = min((r for r in rf if r["seed"] == s),
                  key=lambda r: (r["backend"] not in FRONTEND_ONLY_BACKENDS, r["backend"]))
        fst = _decoded(rep.get("stats")).get("frontend") or {}
        vals = [_real(_scaled(rep.get("frontend_ms"), 1e-3)),
                _real(_scaled(rep.get("peak_rss_kb"), 1.0 / 1024.0)),
                "1" if fe_success(rep) else "0",
                str(statuses.index(rep.get("frontend_status") or "none")),
                _real(rep.get("path_length")), str(s)]
        vals += [_ompl_value(fst.get(k), t) for k, t in stat_types]
        for b in backends:
            rb = next((r for r in rf if r["seed"] == s and r["backend"] == b), None)
            vals += (["", "", "", "", "", ""] if rb is None else
                     ["1" if is_success(rb) else "0", _real(_scaled(rb.get("total_ms"), 1e-3)),
                      _real(rb.get("traj_duration")), _real(rb.get("jerk_integral")),
                      _real(rb.get("tracking_error_mean")), _real(rb.get("energy_rpm3"))])
        assert len(vals) == len(cols)
        lines.append("".join(f"{v}; " for v in vals))
    lines.append(".")
    return lines


def _oneline(v):
    return " ".join(str(v).split())


def _ompl_log_names(maps):
    """Experiment (and file) name per map id: <type>_<seed>, with the experiment id in front
    when the export spans experiments that share a map."""
    base = {m["id"]: f"{_nospace(m['map_type'])}_{m['map_seed']}" for m in maps}
    if len(set(base.values())) == len(base):
        return base
    return {m["id"]: f"e{m['experiment_id']}_{base[m['id']]}" for m in maps}


def export_ompl(runs, maps, experiments, out_dir):
    """One OMPL benchmark log per map (front-ends as planners); returns the file paths.

    Format: the log grammar documented by OMPL (doc/markdown/benchmark.md, "The benchmark
    log file format"), as ompl_benchmark_statistics (the `ompl` wheel's reader) loads it into
    Planner Arena's database. The status enum lists every front-end status of the export, so
    the logs of one export load into one database.
    """
    os.makedirs(out_dir, exist_ok=True)
    exps = {e["id"]: e for e in experiments}
    statuses = sorted({r.get("frontend_status") or "none" for r in runs})
    backends = backends_in(runs)
    stat_types = _ompl_stat_types(runs)
    by_map = {}
    for r in runs:
        by_map.setdefault(r["map_id"], []).append(r)
    used = [m for m in maps if m["id"] in by_map]
    names = _ompl_log_names(used)
    files = []
    for m in sorted(used, key=lambda m: m["id"]):
        rs = by_map[m["id"]]
        lines = _ompl_preamble(m, exps.get(m["experiment_id"], {}), rs, statuses, backends,
                               names[m["id"]])
        fes = frontends_in(rs)
        lines.append(f"{len(fes)} planners")
        for f in fes:
            lines += _ompl_planner(f, [r for r in rs if r["frontend"] == f], statuses, backends,
                                   stat_types)
        path = os.path.join(out_dir, f"{names[m['id']]}.log")
        fileio.atomic_write(path, "\n".join(lines) + "\n")
        files.append(path)
    return files


# --------------------------------------------------------------------------------------------
# The report.


def _img_html(path):
    with open(path, "rb") as f:
        data = base64.b64encode(f.read()).decode()
    return f"<img alt='{html.escape(os.path.basename(path))}' src='data:image/png;base64,{data}'/>"


CSS = """body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;
margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:3px 7px;text-align:right}
th{background:#eee}td:first-child,td:nth-child(2){text-align:left}img{max-width:100%}
.note{color:#555;font-size:90%}pre{background:#f6f6f6;padding:0.5em}"""


def build_report(db_path, out_dir, experiments=None, nbins=5, seed=GMM_SEED,
                 projection_workers=(4, 16, 64)):
    """Writes report.md, report.html and the PNGs into out_dir; returns the paths."""
    conn = db.open_readonly(db_path)
    try:
        exp_ids = db.resolve_experiments(conn, experiments)
        exps = [e for e in db.load_experiments(conn) if not exp_ids or e["id"] in exp_ids]
        runs = db.load_runs(conn, exp_ids)
        maps = db.load_maps(conn, exp_ids)
        all_maps = db.load_maps(conn, exp_ids, only_ok=False)
    finally:
        conn.close()
    os.makedirs(out_dir, exist_ok=True)
    md, ht = [], []

    def section(title):
        md.append(f"\n## {title}\n")
        ht.append(f"<h2>{html.escape(title)}</h2>")

    def text(t):
        md.append(t + "\n")
        ht.append(f"<p>{html.escape(t)}</p>")

    def pre(lines):
        md.append("```\n" + "\n".join(lines) + "\n```\n")
        ht.append("<pre>" + html.escape("\n".join(lines)) + "</pre>")

    def table(t):
        md.append(t.md())
        ht.append(t.html())

    def figure(name, caption):
        md.append(f"![{caption}]({name})\n")
        ht.append(f"<figure>{_img_html(os.path.join(out_dir, name))}"
                  f"<figcaption>{html.escape(caption)}</figcaption></figure>")

    md.append("# quadplan benchmark report\n")
    ht.append("<h1>quadplan benchmark report</h1>")
    text(f"Database: {os.path.abspath(db_path)}")
    if exps:
        table(Table(["id", "name", "created", "git revision", "host", "cpu", "cores", "cli"],
                    [[e["id"], e["name"], e["created"], e["git_revision"] or "–", e["hostname"],
                      e["cpu"], e["cores"], e["cli"]] for e in exps], "Experiments"))
    n_failed_maps = len(all_maps) - len(maps)
    counts = ", ".join(f"{sum(m['map_type'] == mt for m in maps)} {mt}"
                       for mt in map_types_in(maps))
    text(f"{len(maps)} maps ({counts or 'none'}), {n_failed_maps} failed to generate; "
         f"{len(runs)} runs over {len(combos_in(runs))} combinations "
         f"({', '.join(f'{f}+{b}' for f, b in combos_in(runs)) or 'none'}).")
    if not runs:
        text("No runs in this database" + (" for the selected experiments" if experiments else "")
             + ": nothing to tabulate. Run `scripts/quadplan bench` first.")
    else:
        section("Table I: success rates")
        table(table1_tables(table1(runs), runs))
        section("Table II: performance of successful runs")
        for t in table2_tables(table2(runs), runs):
            table(t)
        spread = flight_spread_table(runs)
        if spread.rows:
            table(spread)
        section("Run outcomes")
        table(status_table(runs))
        text(verdict_line(runs))
        nodes = node_graph_table(runs)
        if nodes is not None:
            table(nodes)

    section("Fig. 4: ECS of all maps")
    success = per_map_success(runs)
    n_combos = len(combos_in(runs))
    if maps:
        fig_ecs_scatter(maps, success, n_combos, os.path.join(out_dir, "fig4_ecs.png"))
        figure("fig4_ecs.png", "ECS scatter of all maps, coloured by combinations succeeded")
        undefined = sum(m.get("clutter") is None for m in maps)
        if undefined:
            text(f"{undefined} map(s) with undefined clutter are not shown in clutter plots.")
    else:
        text("No maps in the database.")

    section("Fig. 5: GMM clusters (n = 2) of the real maps")
    real = [m for m in maps if m["map_type"] == "real"]
    real_ok, X = ecs_matrix(real)
    real_clusters = {}
    g = gmm_clusters(X, 2, seed) if len(real_ok) else None
    if g is None:
        text(f"Not enough real maps with a defined ECS for 2 clusters ({len(real_ok)} maps).")
    else:
        labels, means, weights = g
        fig_gmm(real_ok, labels, os.path.join(out_dir, "fig5_gmm.png"))
        figure("fig5_gmm.png", "GMM clusters of the real maps (seeded)")
        rows = []
        for k in range(len(means)):
            ids = {m["id"] for m, lab in zip(real_ok, labels) if lab == k}
            real_clusters[k] = ids
            rk = [r for r in runs
                  if r["map_id"] in ids and r["backend"] not in FRONTEND_ONLY_BACKENDS]
            rows.append([k, len(ids), fmt_pct(100.0 * len(ids) / len(real_ok)),
                         fmt_num(means[k][0], 3), fmt_num(means[k][1], 3), fmt_num(means[k][2], 3),
                         _fmt_rate(sum(is_success(r) for r in rk), len(rk))])
        table(Table(["cluster", "maps", "share", "mean density", "mean clutter", "mean structure",
                     "success (all combinations)"], rows, f"GMM clusters (random_state={seed})",
                    "The paper found a cluster of 31% flat real maps near density 0.07, "
                    "clutter 0.04 with a high success rate."))

    section("Success rate against the ECS indices")
    sve = success_vs_ecs(runs, maps, nbins) if runs else {}
    if sve and any(d["rows"] for d in sve.values()):
        fig_success_vs_ecs(sve, os.path.join(out_dir, "success_vs_ecs.png"))
        figure("success_vs_ecs.png", "Success rate per combination against each ECS index")
        for t in success_vs_ecs_tables(sve):
            table(t)
    else:
        text("No runs with ECS values to bin.")

    section("Guidelines recomputed from the data")
    if runs and combos_in(runs):
        table(guideline_table(runs, maps, real_clusters))
    else:
        text("No trajectory runs: no guideline to compute.")

    section("Planner selection from the ECS")
    from . import selection  # noqa: E402 - only the report needs it here
    sel, why = selection.report_rows(runs, maps)
    if sel:
        table(Table(sel[1], sel[2], None, sel[3]))
    else:
        text(f"No selection evaluation: {why}.")

    section("Throughput and projection")
    pre(throughput_lines(throughput(runs, maps, workers=projection_workers)))

    md_path = os.path.join(out_dir, "report.md")
    fileio.atomic_write(md_path, "\n".join(md))
    html_path = os.path.join(out_dir, "report.html")
    with fileio.atomic_open(html_path) as f:
        f.write("<!DOCTYPE html><html><head><meta charset='utf-8'><title>quadplan benchmark "
                f"report</title><style>{CSS}</style></head><body>\n" + "\n".join(ht) +
                "\n</body></html>\n")
    return {"md": md_path, "html": html_path, "runs": len(runs), "maps": len(maps)}


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="quadplan report",
        description="Tables, figures and exports from a benchmark results database.")
    ap.add_argument("db", help="results database written by `quadplan bench`")
    ap.add_argument("--out", help="folder for report.md, report.html and PNGs")
    ap.add_argument("--csv", help="write one row per run to this CSV file, with its column "
                    "types and units in <name>.schema.json")
    ap.add_argument("--ompl-log", metavar="DIR", help="write OMPL benchmark logs (one per map)")
    ap.add_argument("--experiment", action="append", help="id or name (repeatable; default all)")
    ap.add_argument("--bins", type=int, default=5, help="ECS bins for success-vs-ECS (default 5)")
    ap.add_argument("--seed", type=int, default=GMM_SEED, help="GMM random_state (default 0)")
    ap.add_argument("--projection", action="store_true", help="print the throughput projection")
    ap.add_argument("--projection-workers", default="4,16,64",
                    help="worker counts for the projection (default 4,16,64)")
    a = ap.parse_args(argv)
    if not (a.out or a.csv or a.ompl_log or a.projection):
        ap.error("nothing to do: give --out DIR, --csv FILE, --ompl-log DIR and/or --projection")
    try:
        workers = tuple(int(x) for x in a.projection_workers.split(",") if x.strip())
    except ValueError:
        ap.error("--projection-workers: comma-separated integers")
    try:
        conn = db.open_readonly(a.db)
    except FileNotFoundError as e:
        print(f"quadplan report: error: {e}", file=sys.stderr)
        return 2
    try:
        ids = db.resolve_experiments(conn, a.experiment)
        runs = db.load_runs(conn, ids)
        maps = db.load_maps(conn, ids)
        exps = db.load_experiments(conn)
    except (ValueError, Exception) as e:  # noqa: BLE001 - one-line message for a bad DB
        print(f"quadplan report: error: {a.db}: {e}", file=sys.stderr)
        return 2
    finally:
        conn.close()
    if a.csv:
        n = export_csv(runs, a.csv)
        print(f"wrote {a.csv} ({n} runs) and {schema_path(a.csv)}")
    if a.ompl_log:
        files = export_ompl(runs, maps, exps, a.ompl_log)
        print(f"wrote {len(files)} OMPL benchmark log(s) to {a.ompl_log}")
    if a.out:
        r = build_report(a.db, a.out, a.experiment, a.bins, a.seed, workers)
        print(f"wrote {r['html']} and {r['md']} ({r['runs']} runs, {r['maps']} maps)")
    if a.projection:
        print("\n".join(throughput_lines(throughput(runs, maps, workers=workers))))
    return 0
