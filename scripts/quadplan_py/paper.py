"""Reference numbers from the paper (Tables I and II), keyed by our registry names.

Table I: success rate in percent per map type and front-end: (front-end, total GCOPTER,
total ALTRO). Table II: all maps, successful runs only. Only the names here are mapped to
the paper's labels; any other registered planner is shown with its own name and no paper
reference.
"""

FRONTEND_LABELS = {
    "jps": "JPS",
    "rrt_star": "RRT*",
    "mpl": "MPL",
    "sst": "SST",
    "dispersion": "Dispersion",
}
BACKEND_LABELS = {"gcopter": "GCOPTER", "altro": "ALTRO"}
MAP_TYPE_LABELS = {"real": "Real", "maze": "Maze", "obstacles": "Obstacle"}
# Display order of map types in the tables (the paper's order).
MAP_TYPE_ORDER = ["real", "maze", "obstacles"]
FRONTEND_ORDER = ["jps", "rrt_star", "mpl", "sst", "dispersion"]
BACKEND_ORDER = ["gcopter", "altro"]

# TABLE1[map_type][frontend] = {"frontend": %, "gcopter": %, "altro": %}
TABLE1 = {
    "real": {
        "jps": (100.0, 80.0, 91.6),
        "rrt_star": (98.5, 91.6, 95.6),
        "mpl": (87.4, 85.2, 86.4),
        "sst": (73.8, 70.7, 61.7),
        "dispersion": (75.4, 71.3, 68.3),
    },
    "maze": {
        "jps": (100.0, 87.1, 75.2),
        "rrt_star": (99.8, 99.1, 81.2),
        "mpl": (18.7, 18.7, 18.7),
        "sst": (33.8, 31.8, 16.9),
        "dispersion": (86.0, 75.2, 50.4),
    },
    "obstacles": {
        "jps": (100.0, 69.8, 89.5),
        "rrt_star": (99.8, 89.8, 96.0),
        "mpl": (82.8, 79.0, 74.8),
        "sst": (73.1, 68.8, 47.2),
        "dispersion": (76.5, 71.5, 55.1),
    },
}
TABLE1 = {
    m: {f: {"frontend": v[0], "gcopter": v[1], "altro": v[2]} for f, v in rows.items()}
    for m, rows in TABLE1.items()
}

# TABLE2[frontend] = {"frontend_ms": ..., metric: {"gcopter": ..., "altro": ...}}
# total_ms: total computation time (ms); traj_duration (s); jerk_integral (m^2/s^5);
# tracking_error_cm (cm); rpm3_e10 (mean RPM^3 / 1e10).
_T2 = {
    "jps": (77, (815, 115), (8.60, 10.31), (4.55, 2.99), (2.1, 1.3), (7.79, 11.13)),
    "rrt_star": (109, (479, 135), (8.45, 8.37), (4.47, 3.35), (2.1, 1.7), (5.40, 5.84)),
    "mpl": (184, (328, 216), (8.10, 9.15), (4.23, 3.93), (3.6, 1.8), (6.84, 8.87)),
    "sst": (204, (538, 269), (8.91, 14.45), (4.72, 5.63), (2.0, 2.3), (8.93, 31.14)),
    "dispersion": (185, (586, 244), (9.07, 11.60), (4.72, 6.38), (2.0, 2.7), (7.73, 18.42)),
}
TABLE2_METRICS = ["total_ms", "traj_duration", "jerk_integral", "tracking_error_cm", "rpm3_e10"]
TABLE2 = {}
for _f, (_fe, *_pairs) in _T2.items():
    TABLE2[_f] = {"frontend_ms": float(_fe)}
    for _name, (_g, _a) in zip(TABLE2_METRICS, _pairs):
        TABLE2[_f][_name] = {"gcopter": float(_g), "altro": float(_a)}

# The paper's sweep, for throughput projections.
PAPER_MAPS = {"maze": 600, "obstacles": 600, "real": 600}
PAPER_COMBOS = 10

GUIDELINE_TEXT = (
    "Large-scale, cluttered indoor environments (mazes): RRT* + GCOPTER. Environments with "
    "larger gaps (urban, sparse forest): ALTRO, with MPL (smoother, faster) or RRT* (higher "
    "success, shorter trajectories)."
)


def frontend_label(name):
    return FRONTEND_LABELS.get(name, name)


def backend_label(name):
    return BACKEND_LABELS.get(name, name)


def map_type_label(name):
    return MAP_TYPE_LABELS.get(name, name)


def paper_best_combo(map_type):
    """The combination with the highest total success in Table I for a map type."""
    rows = TABLE1.get(map_type)
    if not rows:
        return None
    best = None
    for f, vals in rows.items():
        for b in BACKEND_ORDER:
            if best is None or vals[b] > best[2]:
                best = (f, b, vals[b])
    return best
