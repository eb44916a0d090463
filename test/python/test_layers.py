"""The layering of GUIDE §3: every #include "quadplan/<module>/..." in a module's sources and
headers names a module on a lower layer (or its own). The table is the one in GUIDE §3 and the
qp_module() calls of CMakeLists.txt, which link each module only to the ones below it."""
import os
import re

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

LAYERS = {
    "core": 1,
    "map": 2, "dynamics": 2,
    "check": 3, "verify": 3, "ecs": 3, "sim": 3,
    "mapgen": 4, "frontend": 4, "corridor": 4, "control": 4,
    "backend": 5,
    "eval": 6,
    "ros": 7,
    "nodes": 8, "nodelets": 8, "cli": 8,
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]quadplan/([a-z_]+)/', re.M)


def module_files():
    for top in ("include/quadplan", "src"):
        base = os.path.join(ROOT, top)
        for module in sorted(os.listdir(base)):
            path = os.path.join(base, module)
            if not os.path.isdir(path):
                continue
            for dirpath, _, names in os.walk(path):
                for n in names:
                    if n.endswith((".h", ".hpp", ".cpp")):
                        yield module, os.path.join(dirpath, n)


def violations():
    bad = []
    for module, path in module_files():
        if module not in LAYERS:
            bad.append(f"{os.path.relpath(path, ROOT)}: module '{module}' is not in the layer table")
            continue
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for target in INCLUDE.findall(text):
            # Generated message headers (quadplan/ECS.h, ...) have no module folder.
            if target not in LAYERS:
                continue
            if target != module and LAYERS[target] >= LAYERS[module]:
                bad.append(f"{os.path.relpath(path, ROOT)}: {module} (layer {LAYERS[module]}) "
                           f"includes {target} (layer {LAYERS[target]})")
    return bad


def test_includes_follow_the_layer_table():
    bad = violations()
    assert not bad, "includes against the layering of GUIDE §3:\n" + "\n".join(bad)


def test_cmake_links_each_module_only_downwards():
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        cmake = f.read()
    calls = re.findall(r"^qp_module\((\w+)([^)]*)\)", cmake, re.M)
    assert calls, "no qp_module() calls in CMakeLists.txt"
    for name, rest in calls:
        assert name in LAYERS, f"CMake module {name} is not in the layer table"
        deps = re.search(r"DEPS((?:\s+\w+)+?)(?:\s+(?:PUBLIC_LIBS|PRIVATE_LIBS|PRIVATE_INCLUDES)|\s*$)",
                         rest)
        for d in (deps.group(1).split() if deps else []):
            assert LAYERS[d] < LAYERS[name], f"{name} links {d}, which is not below it"


@pytest.mark.parametrize("wrong", ["eval", "ros", "cli"])
def test_the_checker_sees_a_wrong_way_include(tmp_path, monkeypatch, wrong):
    # A backend header that includes a module at or above its layer must be reported.
    inc = tmp_path / "include" / "quadplan" / "backend"
    inc.mkdir(parents=True)
    (inc / "bad.h").write_text(f'#include "quadplan/{wrong}/x.h"\n')
    (tmp_path / "src").mkdir()
    monkeypatch.setattr(__import__(__name__), "ROOT", str(tmp_path))
    assert any(f"includes {wrong}" in v for v in violations())
