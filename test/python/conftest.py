"""Shared fixtures: the package on sys.path, the fake CLI, small sweeps."""
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SCRIPTS = os.path.join(REPO, "scripts")
if SCRIPTS not in sys.path:
    sys.path.insert(0, SCRIPTS)

FAKE_CLI = os.path.join(HERE, "fake_quadplan_cli.py")


@pytest.fixture
def fake_cli():
    return FAKE_CLI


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
    """A sweep without real clouds (tests must not depend on ../shared)."""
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


def pytest_configure(config):
    # Dask 2022.12 on Debian's tornado warns on every client start; not ours to fix.
    config.addinivalue_line("filterwarnings",
                            "ignore:make_current is deprecated:DeprecationWarning")
