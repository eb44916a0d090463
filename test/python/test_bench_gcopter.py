"""bench_gcopter's paired mode (--compare): a second configuration runs on the same front-end
paths as the first, map by map, and the per-map ratios B/A are printed. Times are not asserted."""
import os
import re
import subprocess

import pytest

from conftest import BUILD, skip_or_fail

BENCH = os.path.join(BUILD, "devel", "lib", "quadplan", "bench_gcopter")


@pytest.fixture
def bench():
    if not os.path.exists(BENCH):
        skip_or_fail(f"bench_gcopter not built ({BENCH})")
    return BENCH


def run(bench, *args):
    return subprocess.run([bench, "--maps", "2", "--repeats", "1", "--types", "maze,obstacles",
                           *args], capture_output=True, text=True, timeout=300)


def test_identical_configurations_pair_to_ratio_one(bench):
    # The same configuration twice on the same paths: the back-end is deterministic, so the
    # paired cost, iteration and duration ratios are exactly 1 (different paths would not be).
    budget = "pipeline: {frontend_timeout: 20.0, backend_timeout: 60.0}"
    r = run(bench, "--frontend", "jps,rrt_star", "--config", budget, "--compare", budget)
    assert r.returncode == 0, r.stderr
    paired = re.findall(r"^(maze|obstacles) +B/A over (\d+) maps.*iterations ([\d.]+) +cost "
                        r"([\d.]+) .*duration ([\d.]+)", r.stdout, re.M)
    assert len(paired) == 4, r.stdout  # 2 front-ends x 2 map types
    for _, maps, iterations, cost, duration in paired:
        assert int(maps) == 2
        assert (float(iterations), float(cost), float(duration)) == (1.0, 1.0, 1.0), r.stdout
    for label in ("maze A", "maze B", "obstacles A", "obstacles B"):
        assert re.search(rf"^{label} +2/2 +2 ", r.stdout, re.M), (label, r.stdout)


def test_a_different_configuration_changes_the_pairs(bench):
    r = run(bench, "--compare", "gcopter: {rel_cost_tol: 0.05}")
    assert r.returncode == 0, r.stderr
    iterations = [float(x) for x in re.findall(r"B/A over \d+ maps.*iterations ([\d.]+)", r.stdout)]
    assert len(iterations) == 2 and min(iterations) < 1.0, r.stdout


def test_bad_compare_yaml_is_a_clear_error(bench):
    r = run(bench, "--compare", "gcopter: {rel_cost_tol: -1}")
    assert r.returncode == 2
    assert r.stderr.startswith("bench_gcopter: error: --compare:"), r.stderr
