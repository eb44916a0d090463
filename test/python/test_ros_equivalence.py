"""The node graph and the batch runner give the same results on the same seeds: a small sweep
runs through `roslaunch quadplan benchmark.launch` and through `quadplan bench`; statuses and
planned trajectories must be identical (times aside), flight metrics close (the ROS flight
starts from a hover command, the in-process one exactly on the trajectory). Both fly the
default (mocap) profile seeded by the run seed."""
import json
import os
import shutil
import sqlite3
import subprocess

import numpy as np
import pytest
import yaml

from conftest import REAL_CLI as CLI, REPO
SWEEP = os.path.join(REPO, "test", "data", "sweep_tiny.yaml")
pytestmark = pytest.mark.skipif(
    not (os.path.exists(CLI) and shutil.which("roslaunch")), reason="build or roslaunch missing")


def load(path):
    c = sqlite3.connect(path)
    c.row_factory = sqlite3.Row
    rows = c.execute("SELECT r.*, m.map_type, m.map_seed, m.density, t.trajectory AS traj "
                     "FROM runs r JOIN maps m ON m.id = r.map_id "
                     "LEFT JOIN trajectories t ON t.run_id = r.id").fetchall()
    return {(r["map_type"], r["map_seed"], r["frontend"], r["backend"], r["seed"]): dict(r)
            for r in rows}


def test_node_graph_equals_batch(tmp_path):
    ros_db, batch_db = tmp_path / "ros.db", tmp_path / "batch.db"
    env = dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"))
    # Own master port so a parallel roscore (rostests) cannot interfere.
    env["ROS_MASTER_URI"] = "http://127.0.0.1:11399"
    # Both sides fly the benchmark's default profile (mocap), its noise and gusts seeded from
    # each run's seed: the orchestrator passes the episode seed in set_state (reseed).
    # One combination with its own parameters: the orchestrator sets them in the planner
    # nodes' namespaces and reloads them (issue #14), the batch runner passes them as
    # --config; the same trajectories on both sides show they were applied.
    sweep = tmp_path / "sweep.yaml"
    cfg = yaml.safe_load(open(SWEEP))
    cfg["combo_params"] = {"jps+none": {"pipeline": {"limits": {"v_max": 2.0}}}}
    sweep.write_text(yaml.safe_dump(cfg))
    r = subprocess.run(["roslaunch", "-p", "11399", "quadplan", "benchmark.launch",
                        f"sweep:={sweep}", f"out:={ros_db}"], env=env,
                       capture_output=True, text=True, timeout=600)
    assert ros_db.exists(), r.stdout[-3000:] + r.stderr[-3000:]
    b = subprocess.run(["/usr/bin/python3", os.path.join(REPO, "scripts", "quadplan_bench.py"),
                        "--config", str(sweep), "--out", str(batch_db), "--cli", CLI,
                        "--no-progress"], capture_output=True, text=True, timeout=600)
    assert b.returncode == 0, b.stderr
    ros, batch = load(ros_db), load(batch_db)
    assert len(batch) == 4 and sorted(ros) == sorted(batch)
    for key, rb in batch.items():
        rr = ros[key]
        assert rr["mode"] == "ros" and rb["mode"] == "batch"
        assert rr["status"] == rb["status"] == "success", key
        assert rr["density"] == pytest.approx(rb["density"], abs=1e-12)
        assert rr["traj_duration"] == pytest.approx(rb["traj_duration"], rel=1e-12)
        assert rr["jerk_integral"] == pytest.approx(rb["jerk_integral"], rel=1e-9)
        assert rr["num_polytopes"] == rb["num_polytopes"]
        ta = np.array(json.loads(rb["traj"])["samples"])
        tr = np.array(json.loads(rr["traj"])["samples"])
        assert ta.shape == tr.shape
        assert np.abs(ta - tr).max() < 1e-9, key
        assert rr["reached_goal"] == rb["reached_goal"] == 1
        assert not rr["crashed"] and not rb["crashed"]
        # The same run seed drives the same disturbances on both sides (set_state reseeds the
        # simulator node), and both measure the tracking error on the true position. The ROS
        # flight starts from a hover command on a wall-clock driven lock-step, so it is close,
        # not bitwise equal: within 5 % (measured: 0.2-0.7 %), and the energy within 2 %.
        assert rr["flight_profile"] == rb["flight_profile"] == "mocap", key
        assert rb["tracking_error_mean"] < 0.15, key
        assert rr["tracking_error_mean"] == pytest.approx(rb["tracking_error_mean"], rel=0.05), key
        assert rr["energy_wh"] == pytest.approx(rb["energy_wh"], rel=2e-2), key
        assert rr["energy_rpm3"] == pytest.approx(rb["energy_rpm3"], rel=2e-2), key
        assert rr["flight_status"] == rb["flight_status"], key
        # What ran is what the answers reported: the combination's parameters, the planners'
        # effective parameters (the front-end's speed limit is the pipeline's) and what the
        # simulator flew.
        params = json.loads(rr["params"])
        assert params["flight"]["profile"] == "mocap", params
        assert params["flight"]["disturbance"]["rotor_drag"] > 0, params
        assert ("pipeline" in params["combo_params"]) == (key[3] == "none"), params
        assert set(params["config_hash"]) == {"frontend", "corridor", "backend"}
        assert "jps" in params and isinstance(params["jps"], dict)
        # Every node stage records its request-to-answer latency (issue #11: the node graph's
        # overhead stays visible). The front-end's runs from the request, the later stages'
        # from the previous node's publish, so none can be below its compute time (1 ms for
        # clock reads around the stage).
        stats = json.loads(rr["stats"])
        for stage in ("frontend", "corridor", "backend"):
            assert stats[stage]["latency"] > 0, (key, stage, stats[stage])
            assert stats[stage]["node_overhead"] > -1e-3, (key, stage, stats[stage])
            assert "node_published_wall" not in stats[stage], (key, stage)
