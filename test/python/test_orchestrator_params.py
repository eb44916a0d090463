"""The orchestrator's per-combination parameters in ROS mode (issue #14), against a fake
parameter server and fake ~reload services: the launch's values with the combination's
merged over them, reset for the next combination, and a refused reload recorded as the run's
failure. The node graph applying them for real: test_ros_equivalence.py."""
import copy
import importlib.util
import os
import types

import pytest

from conftest import REPO

rospy = pytest.importorskip("rospy")
pytest.importorskip("quadplan.msg")


def load_orchestrator():
    spec = importlib.util.spec_from_file_location(
        "benchmark_orchestrator", os.path.join(REPO, "scripts", "benchmark_orchestrator.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class FakeParams:
    def __init__(self, tree):
        self.tree = copy.deepcopy(tree)

    def _walk(self, key, create=False):
        parts = key.strip("/").split("/")
        d = self.tree
        for p in parts[:-1]:
            if p not in d:
                if not create:
                    return None, parts[-1]
                d[p] = {}
            d = d[p]
        return d, parts[-1]

    def get_param(self, key, default=None):
        d, k = self._walk(key)
        return copy.deepcopy(d[k]) if d is not None and k in d else default

    def set_param(self, key, value):
        d, k = self._walk(key, create=True)
        d[k] = copy.deepcopy(value)

    def has_param(self, key):
        d, k = self._walk(key)
        return d is not None and k in d

    def delete_param(self, key):
        d, k = self._walk(key)
        del d[k]


LAUNCH = {n: {"pipeline": {"inflation": 0.3, "limits": {"v_max": 3.0, "a_max": 2.0}},
              "jps": {"heuristic": "octile"}, "frame_id": "map"}
          for n in ("frontend", "corridor", "backend")}


@pytest.fixture
def orch(monkeypatch):
    mod = load_orchestrator()
    server = FakeParams(LAUNCH)
    fake = types.SimpleNamespace(get_param=server.get_param, set_param=server.set_param,
                                 has_param=server.has_param, delete_param=server.delete_param,
                                 logwarn=lambda *a: None)
    monkeypatch.setattr(mod, "rospy", fake)
    o = object.__new__(mod.Orchestrator)
    o.launch_params, o.combo_params, o.touched = {}, {}, set()
    o.reloads, o.refuse = [], {}

    def reload_of(node):
        def call():
            o.reloads.append(node)
            msg = o.refuse.get(node)
            return types.SimpleNamespace(success=msg is None, message=msg or "reloaded")
        return call
    o.reload = {n: reload_of(n) for n in mod.PLANNER_NODES}
    o.server = server
    return o


def test_combination_parameters_merge_over_the_launch_and_reset(orch):
    assert orch._apply_params({}) == "" and orch.reloads == []  # nothing to change
    assert orch._apply_params({"pipeline": {"limits": {"v_max": 2.0}},
                               "gcopter": {"rho": 5.0}}) == ""
    assert orch.reloads == ["frontend", "corridor", "backend"]
    for n in ("frontend", "corridor", "backend"):
        assert orch.server.get_param(f"/{n}/pipeline") == {
            "inflation": 0.3, "limits": {"v_max": 2.0, "a_max": 2.0}}
        assert orch.server.get_param(f"/{n}/gcopter") == {"rho": 5.0}
        assert orch.server.get_param(f"/{n}/jps") == {"heuristic": "octile"}  # untouched
    # The same parameters again: no reload.
    assert orch._apply_params({"pipeline": {"limits": {"v_max": 2.0}},
                               "gcopter": {"rho": 5.0}}) == ""
    assert len(orch.reloads) == 3
    # The next combination without parameters gets the launch's values back.
    assert orch._apply_params({}) == ""
    assert len(orch.reloads) == 6
    for n in ("frontend", "corridor", "backend"):
        assert orch.server.get_param(f"/{n}/pipeline") == LAUNCH[n]["pipeline"]
        assert not orch.server.has_param(f"/{n}/gcopter")


def test_refused_parameters_fail_the_runs_and_are_set_again(orch):
    orch.refuse["backend"] = "reload failed, the previous configuration stays: config: bad"
    err = orch._apply_params({"pipeline": {"inflation": -1.0}})
    assert err.startswith("backend: reload failed") and "config: bad" in err
    rec = orch._config_failure(types.SimpleNamespace(frontend="jps", backend="gcopter",
                                                     name="jps+gcopter",
                                                     params={"pipeline": {"inflation": -1.0}}),
                               3, err)
    assert rec["status"] == "error:config" and rec["failed_stage"] == ""
    assert "backend: reload failed" in rec["message"] and rec["mode"] == "ros"
    # Nothing is assumed in effect after a refusal: the same parameters are applied again.
    del orch.refuse["backend"]
    assert orch._apply_params({"pipeline": {"inflation": -1.0}}) == ""
    assert len(orch.reloads) == 6


def test_flight_energy_and_rpm3_are_exact_at_the_samples_however_many_are_missed():
    """The simulator's running energy and rpm^3 integral make the flight's energy and mean
    rpm^3 independent of which rotor_speeds messages reached the orchestrator: with every
    other one and whole stretches dropped they are the same, where averaging what arrived is
    off."""
    mod = load_orchestrator()
    dt, power = 0.01, [200.0 + 80.0 * ((k // 25) % 2) for k in range(400)]
    rpm3 = [1e10 * (1.0 + 0.5 * ((k // 25) % 2)) for k in range(400)]
    samples, energy, rpm3_s = [], 0.0, 0.0
    for k, p in enumerate(power):
        # stamp, mean rpm^3, power, running energy, running rpm^3 integral
        samples.append((10.0 + k * dt, rpm3[k], p, energy, rpm3_s))
        energy += p * dt
        rpm3_s += rpm3[k] * dt
    exact = sum(power[100:300]) * dt  # [11.0, 13.0)
    exact_rpm3 = sum(rpm3[100:300]) * dt
    sparse = samples[::2][:40] + samples[130:160] + samples[250:]  # drops, bursts of them
    for s in (samples, sparse):
        assert mod.running_between(s, 11.0, 13.0) == pytest.approx(exact, rel=1e-12)
        assert mod.running_between(s, 11.0, 13.0, rate=1, total=4) == \
            pytest.approx(exact_rpm3, rel=1e-12)
    held = sum(a[2] * (b[0] - a[0]) for a, b in zip(sparse, sparse[1:])
               if 11.0 <= a[0] < 13.0)
    assert abs(held - exact) > 0.01 * exact  # what the old energy integral would have measured
    arrived = [r[1] for r in sparse if 11.0 <= r[0] <= 13.0]
    mean_arrived = sum(arrived) / len(arrived)  # what the old mean rpm^3 measured
    assert abs(mean_arrived - exact_rpm3 / 2.0) > 0.01 * exact_rpm3 / 2.0
    # Between samples the power before is held; before the first one the first is used.
    assert mod.running_between(samples, 10.005, 10.015) == pytest.approx(2.0, rel=1e-9)
    assert mod.running_between(samples[5:], 10.0, 10.05) == pytest.approx(10.0, rel=1e-9)
    assert mod.running_between([], 0.0, 1.0) is None
