"""Shared fixtures: the package on sys.path, the real and the fake CLI, small sweeps, the
shared folder with the real maps."""
import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SCRIPTS = os.path.join(REPO, "scripts")
if SCRIPTS not in sys.path:
    sys.path.insert(0, SCRIPTS)

FAKE_CLI = os.path.join(HERE, "fake_quadplan_cli.py")
BUILD = os.environ.get("QUADPLAN_BUILD_DIR", os.path.join(REPO, "build"))
REAL_CLI = os.path.join(BUILD, "devel", "lib", "quadplan", "quadplan_cli")
DATA = os.path.join(REPO, "test", "data")
# Small real maps: a 6 x 4 x 3 m box (maze of 3 x 2 cells, a few obstacles) planned at 0.2 m.
SMALL_MAPGEN = os.path.join(DATA, "small_mapgen.yaml")
SMALL_PLAN = {"pipeline": {"grid": {"resolution": 0.2}}}
IN_CI = os.environ.get("CI", "").lower() == "true"


def shared_dir():
    """The shared folder with the real maps: $QUADPLAN_SHARED_DIR, else ../shared next to the
    checkout (for a git worktree, next to the main checkout too). One variable for every test
    and the sweep configs' ${realmaps} (= <shared>/realmaps)."""
    from quadplan_py import sweep

    return sweep.shared_dir()


def skip_or_fail(reason):
    """A skip, except in CI (CI=true), where the test must run: then a failure."""
    if IN_CI:
        pytest.fail(f"CI must run this test: {reason}")
    pytest.skip(reason)


def require_real_cli():
    if not os.path.exists(REAL_CLI):
        skip_or_fail(f"quadplan_cli not built ({REAL_CLI}; QUADPLAN_BUILD_DIR)")
    return REAL_CLI


@pytest.fixture
def real_cli():
    return require_real_cli()


@pytest.fixture(scope="session")
def _schema_file(tmp_path_factory):
    """The real CLI's `list --json`, read once: the fake answers and checks with it."""
    if not os.path.exists(REAL_CLI):
        return None
    out = subprocess.run([REAL_CLI, "list", "--json"], capture_output=True, timeout=60,
                         check=True).stdout
    path = tmp_path_factory.mktemp("schema") / "list.json"
    path.write_text(json.dumps(json.loads(out)))
    return str(path)


@pytest.fixture(autouse=True)
def _fake_env(_schema_file, tmp_path, monkeypatch):
    if _schema_file:
        monkeypatch.setenv("FAKE_QP_SCHEMA", _schema_file)
    monkeypatch.setenv("FAKE_QP_BEHAVIOUR", str(tmp_path / "fake_behaviour.yaml"))


@pytest.fixture
def fake_cli():
    # The fake takes its interface from the real CLI: without it the fake means nothing.
    require_real_cli()
    return FAKE_CLI


@pytest.fixture
def fake_behaviour():
    """fake_behaviour({...}) sets the fake CLI's misbehaviour for this test (see its doc)."""
    import yaml

    def write(doc):
        with open(os.environ["FAKE_QP_BEHAVIOUR"], "w") as f:
            yaml.safe_dump(doc, f)

    return write


@pytest.fixture
def call_log(tmp_path, monkeypatch):
    """Path of a file the fake CLI appends one line per call to."""
    path = tmp_path / "calls.log"
    monkeypatch.setenv("FAKE_QP_CALL_LOG", str(path))
    return path


def read_calls(path, sub=None):
    if not os.path.exists(path):
        return []
    with open(path) as f:
        lines = [l.split() for l in f if l.strip()]
    return [l for l in lines if sub is None or l[0] == sub]


def small_config(**over):
    """A sweep without real clouds (tests must not depend on the shared folder)."""
    cfg = {
        "name": "test",
        "seed": 7,
        "maps": {"maze": {"count": 2}, "obstacles": {"count": 2}},
        "combos": "all",
        "fly": True,
        "budgets": {"episode_timeout_s": 20.0, "generate_timeout_s": 20.0, "memory_mb": 1024},
    }
    cfg.update(over)
    return cfg


def small_real_config(**over):
    """small_config on small real maps, for the real CLI (a few seconds per sweep)."""
    cfg = small_config(generate_config=SMALL_MAPGEN, planner_config=dict(SMALL_PLAN),
                       budgets={"episode_timeout_s": 60.0, "generate_timeout_s": 60.0,
                                "memory_mb": 2048})
    cfg.update(over)
    return cfg


def pytest_configure(config):
    # Dask 2022.12 on Debian's tornado warns on every client start; not ours to fix.
    config.addinivalue_line("filterwarnings",
                            "ignore:make_current is deprecated:DeprecationWarning")
