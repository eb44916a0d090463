"""The real C++ CLI (build/devel/lib/quadplan/quadplan_cli) as users call it: generate and ecs,
option parsing with negative numbers, determinism, and bad input (one-line error, exit 2)."""
import hashlib
import json
import math
import os
import struct
import subprocess

import pytest

from conftest import REPO

CLI = os.path.join(REPO, "build", "devel", "lib", "quadplan", "quadplan_cli")
pytestmark = pytest.mark.skipif(not os.path.exists(CLI), reason="quadplan_cli not built")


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
