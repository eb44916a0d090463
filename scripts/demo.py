#!/usr/bin/python3
"""The main job on the embedded default (until the benchmark sweep lands): generate a few maze,
obstacle and real maps, compute their ECS and write the maps plus a summary table."""
import argparse
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REALMAPS = os.path.join(os.path.dirname(ROOT), "shared", "realmaps")

# (type, seed, extra CLI args): the embedded default map set.
DEFAULT_MAPS = [
    ("maze", 1, ["--p", "0.0"]),
    ("maze", 2, ["--p", "0.1"]),
    ("maze", 3, ["--p", "0.3"]),
    ("obstacles", 1, []),
    ("obstacles", 2, []),
    ("obstacles", 3, []),
]
REAL_CLOUDS = ["forest_tls_lonestar_pdal.pcd", "urban_als_ahn_2386_9702.pcd",
               "indoor_room_pcl_room_scan1.pcd"]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cli", required=True, help="path to quadplan_cli")
    ap.add_argument("--out", required=True, help="output folder")
    args = ap.parse_args()
    maps_dir = os.path.join(args.out, "maps")
    os.makedirs(maps_dir, exist_ok=True)

    jobs = list(DEFAULT_MAPS)
    for i, name in enumerate(REAL_CLOUDS):
        path = os.path.join(REALMAPS, name)
        if os.path.exists(path):
            jobs.append(("real", i + 1, ["--cloud", path]))
        else:
            print(f"demo: {path} not found, skipping that real map", file=sys.stderr)

    rows = []
    for kind, seed, extra in jobs:
        out = os.path.join(maps_dir, f"{kind}_{seed}.pcd")
        cmd = [args.cli, "generate", kind, "--seed", str(seed), "--out", out, "--json"] + extra
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            print(f"demo: {' '.join(cmd)} failed: {res.stderr.strip()}", file=sys.stderr)
            rows.append({"type": kind, "seed": seed, "status": "failed", "file": out})
            continue
        j = json.loads(res.stdout)
        e = j["ecs"]
        rows.append({
            "type": kind, "seed": seed, "status": "ok", "file": out, "points": j["points"],
            "density": e["density"], "clutter": e["clutter"], "structure": e["structure"],
            "start": j["start"], "goal": j["goal"], "attempts": j["attempts"],
        })

    with open(os.path.join(args.out, "maps.json"), "w") as f:
        json.dump(rows, f, indent=2)
    cols = ["type", "seed", "status", "points", "density", "clutter", "structure", "file"]
    with open(os.path.join(args.out, "maps.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    fmt = lambda v: f"{v:.4f}" if isinstance(v, float) else ("-" if v is None else str(v))
    lines = ["| " + " | ".join(cols[:-1]) + " |", "|" + "---|" * (len(cols) - 1)]
    for r in rows:
        lines.append("| " + " | ".join(fmt(r.get(c)) for c in cols[:-1]) + " |")
    table = "\n".join(lines)
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write("# quadplan demo: generated maps and their ECS\n\n" + table + "\n")
    print(table)
    print(f"\ndemo: wrote {len(rows)} maps, summary in {os.path.join(args.out, 'summary.md')}")
    return 0 if all(r["status"] == "ok" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
