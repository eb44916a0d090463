#!/usr/bin/python3
"""Benchmark orchestrator node: runs a sweep through the ROS node graph.

For each map of the sweep it asks map_generator for the map (same generator, same seed as the
batch runner), waits until the frontend, corridor and backend nodes have voxelised it, then for
every front-end x back-end combination, ONE AT A TIME: publishes a PlanRequest, collects the
path / corridor / trajectory answers by request_id, and flies each successful trajectory on the
simulator with the tracker (the simulator is paused while planning so the lock-stepped
simulator + tracker do not compete with the planners for the CPU). Every run is written to the
same SQLite schema as the batch runner (mode 'ros', experiment key = sweep key + ':ros').

Parameters (private): ~sweep (YAML), ~out (results.db), ~cli (quadplan_cli, for `list`),
~plan_timeout [s wall, per episode], ~flight_timeout [s wall], ~store_trajectories (bool).
A flight reaches the goal within the front-end node's pipeline.goal_tolerance (the batch
runner's rule, after the combination's parameters are applied).

Per-combination parameters (the sweep's planner_config and combo_params) are applied the ROS
way: before a combination whose parameters differ from the ones in effect, each planner
node's sections are set in its private namespace (the launch's values with the combination's
merged over them) and its ~reload service is called; a reload that fails (the schema refused a
value) records the combination's runs as failed with the node's message. Each run records what
the answers report: every stage planner's parameters and the nodes' configuration hashes.
"""
import json
import math
import os
import sys
import threading
import time

import numpy as np
import yaml
import rospy
from nav_msgs.msg import Odometry
from geometry_msgs.msg import Point, PointStamped, Pose, Vector3
from std_msgs.msg import Header
from std_srvs.srv import SetBool, Trigger

from quadplan.msg import (AttitudeCommand, PlanRequest, PlannedPath, PolynomialTrajectory,
                          RotorSpeeds, SafeCorridor, TrackerStatus)
from quadplan.srv import GenerateMap, SetState

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from quadplan_py import db, runner, sweep as sweep_mod  # noqa: E402

# Nodes that voxelise each map and announce it on <node>/map_ready (the simulator for crashes).
STAGE_NODES = ("frontend", "corridor", "backend", "quadrotor_simulator")
# Planner nodes: parameters in their private namespaces, ~reload to apply them.
PLANNER_NODES = ("frontend", "corridor", "backend")


def stats_of(msg):
    """The answer's diagnostic_msgs/KeyValue statistics as floats (non-numbers skipped)."""
    out = {}
    for kv in msg.stats:
        try:
            out[kv.key] = float(kv.value)
        except ValueError:
            pass
    return out


def running_between(samples, t0, t1, rate=2, total=3):
    """Integral over [t0, t1] of a rotor_speeds quantity from the simulator's running sum of it:
    samples are (stamp, mean rpm^3, power, running energy, running rpm^3 integral); `rate` and
    `total` index the quantity and its running sum (default: power and energy [J]). The running
    sum makes this exact at the samples however many messages the subscriber missed (callbacks
    lag and queues drop on a loaded machine; summing what arrived was off by up to 5 %);
    between samples the rate of the sample before is held, or of the first one after when there
    is none before."""
    if not samples:
        return None

    def total_at(t):
        before = [r for r in samples if r[0] <= t]
        if before:
            r = before[-1]
            return r[total] + r[rate] * (t - r[0])
        r = samples[0]
        return r[total] - r[rate] * (r[0] - t)

    return total_at(t1) - total_at(t0)


def poly_eval(traj, t, deriv=0):
    """Evaluates a PolynomialTrajectory message (see msg/PolynomialTrajectory.msg)."""
    d = traj.degree + 1
    n = len(traj.durations)
    c = np.asarray(traj.coefficients).reshape(n, 3, d)
    t = min(max(t, 0.0), sum(traj.durations))
    for i, T in enumerate(traj.durations):
        if t <= T or i == n - 1:
            tau = min(t, T)
            out = np.zeros(3)
            for k in range(deriv, d):
                f = math.prod(range(k - deriv + 1, k + 1))
                out += f * c[i, :, k] * tau ** (k - deriv)
            return out
        t -= T
    return np.zeros(3)


def samples(traj, dt=0.01):
    T = sum(traj.durations)
    ts = list(np.arange(0.0, T, dt)) + [T]
    rows = []
    for t in ts:
        p, v, a = (poly_eval(traj, t, k) for k in range(3))
        rows.append([float(t), *map(float, p), *map(float, v), *map(float, a)])
    return rows


class Collector:
    """Latest messages by request_id, with their arrival times, and a condition to wait on."""

    def __init__(self):
        self.cv = threading.Condition()
        self.msgs = {}
        self.arrived = {}  # (kind, request_id) -> time.time() at arrival (the nodes' wall clock)

    def put(self, kind, msg, arrived=None):
        with self.cv:
            self.msgs[(kind, msg.request_id)] = msg
            self.arrived[(kind, msg.request_id)] = time.time() if arrived is None else arrived
            self.cv.notify_all()

    def wait(self, kind, rid, timeout):
        end = time.monotonic() + timeout
        with self.cv:
            while (kind, rid) not in self.msgs and not rospy.is_shutdown():
                left = end - time.monotonic()
                if left <= 0:
                    return None
                self.cv.wait(min(left, 0.1))
            return self.msgs.get((kind, rid))


def stage_doc(status, msg):
    return {"status": status.split(":")[-1] if status else "internal_error",
            "time": msg.compute_time, "message": msg.message, "stats": stats_of(msg)}


class Orchestrator:
    def __init__(self):
        self.sweep = sweep_mod.Sweep(sweep_mod.load_config(rospy.get_param("~sweep")))
        self.out = rospy.get_param("~out")
        self.cli = rospy.get_param("~cli", "") or sweep_mod.default_cli()
        self.plan_timeout = rospy.get_param("~plan_timeout", 60.0)
        self.flight_timeout = rospy.get_param("~flight_timeout", 120.0)
        self.store = rospy.get_param("~store_trajectories", True)
        self.col = Collector()
        self.launch_params = {}  # (node, section) -> value as the launch loaded it (None: unset)
        self.combo_params = {}   # the combination parameters in effect on the nodes
        self.touched = set()     # sections the orchestrator has set
        self.ready = {}
        self.lock = threading.Lock()
        self.status = None
        self.odom = None
        self.crash = None
        # Tracker commands seen (it answers every odometry message), on whichever command path
        # the profile uses: rotor speeds (ideal) or attitude + thrust (mocap).
        self.n_cmd = 0
        self.rpm3 = []  # rotor_speeds samples while flying, as running_between reads them
        for topic, cls in (("path", PlannedPath), ("corridor", SafeCorridor),
                           ("trajectory", PolynomialTrajectory)):
            self._subscribe_timed(topic, cls)
        for n in STAGE_NODES:
            rospy.Subscriber(f"{n}/map_ready", Header, self._on_ready, callback_args=n,
                             queue_size=5)
        rospy.Subscriber("tracker/status", TrackerStatus, self._on_status, queue_size=50)
        rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=10)
        # Ground truth while flying: the tracking error is measured on the true position (the
        # odometry carries the profile's noise and latency), as the in-process flight does.
        self.truth = []  # (stamp, [x, y, z])
        rospy.Subscriber("ground_truth/odom", Odometry, self._on_truth, queue_size=2000)
        rospy.Subscriber("rotor_speeds", RotorSpeeds, self._on_rpm, queue_size=200)
        rospy.Subscriber("collision", PointStamped, self._on_crash, queue_size=5)
        rospy.Subscriber("rotor_speed_cmd", RotorSpeeds, self._on_cmd, queue_size=50)
        rospy.Subscriber("attitude_cmd", AttitudeCommand, self._on_cmd, queue_size=50)
        self.req_pub = rospy.Publisher("plan_request", PlanRequest, queue_size=10)
        self.fly_pub = rospy.Publisher("flight_trajectory", PolynomialTrajectory, queue_size=2,
                                       latch=True)

    def _subscribe_timed(self, kind, cls):
        """Stage answers arrive as raw bytes and are timed before this script deserialises
        them: rospy's deserialisation of a corridor (hundreds of polytope faces, the reference's
        points) is this measuring client's cost, not the node graph's (the back-end node reads
        the same message in C++), and it was counted in the stage latencies."""
        def on_raw(raw):
            arrived = time.time()
            self.col.put(kind, cls().deserialize(raw._buff), arrived)
        rospy.Subscriber(kind, rospy.AnyMsg, on_raw, queue_size=50)

    # --- callbacks -----------------------------------------------------------------------
    def _on_ready(self, msg, node):
        with self.lock:
            self.ready[node] = msg.stamp

    def _on_status(self, msg):
        self.status = msg

    def _on_odom(self, msg):
        self.odom = msg

    def _on_truth(self, msg):
        if self.recording:
            p = msg.pose.pose.position
            self.truth.append((msg.header.stamp.to_sec(), (p.x, p.y, p.z)))

    def _on_rpm(self, msg):
        if self.recording and msg.rpm:
            self.rpm3.append((msg.header.stamp.to_sec(), float(np.mean(np.asarray(msg.rpm) ** 3)),
                              msg.electrical_power, msg.energy, msg.rpm3_integral))

    def _on_cmd(self, msg):
        self.n_cmd += 1

    def _on_crash(self, msg):
        self.crash = msg

    recording = False

    # --- helpers -------------------------------------------------------------------------
    def _wait(self, pred, timeout):
        end = time.monotonic() + timeout
        while not rospy.is_shutdown() and time.monotonic() < end:
            if pred():
                return True
            time.sleep(0.005)
        return False

    def _service(self, name, cls):
        rospy.wait_for_service(name, timeout=60.0)
        return rospy.ServiceProxy(name, cls)

    def run(self):
        registry = runner.list_registry(self.cli, required=self.sweep.cfg["combos"] == "all")
        combos = self.sweep.combos(registry)
        self.reload = {n: self._service(f"{n}/reload", Trigger) for n in PLANNER_NODES}
        gen = self._service("map_generator/generate", GenerateMap)
        self.pause = self._service("pause", SetBool)
        self.set_state = self._service("set_state", SetState)
        # The simulator states what it flies (set before it offers set_state).
        self.flight_profile = rospy.get_param("quadrotor_simulator/active_profile", None)
        text = rospy.get_param("quadrotor_simulator/active_disturbance", None)
        self.disturbance = yaml.safe_load(text) if text else None
        self.hover = self._service("tracker/hover", Trigger)
        conn = db.connect(self.out)
        exp_id = db.get_or_create_experiment(conn, self.sweep.key() + ":ros",
                                             self.sweep.name + " (ros)", self.sweep.config_yaml(),
                                             sweep_mod.REPO, "roslaunch quadplan benchmark.launch")
        done = db.completed_runs(conn, exp_id)
        self.pause(True)
        # A message published before the planner nodes' subscriptions connect is lost.
        if not self._wait(lambda: self.req_pub.get_num_connections() > 0 and
                          self.fly_pub.get_num_connections() > 0, 60.0):
            raise RuntimeError("frontend or tracker not subscribed after 60 s")
        rid = 0
        n_runs = 0
        for spec in self.sweep.maps:
            req = spec.request()
            with self.lock:
                self.ready = {}
            cfg_text = ""
            if req.get("config"):
                with open(req["config"]) as f:
                    cfg_text = f.read()
            t0 = time.monotonic()
            r = gen(type=req["type"], seed=req["seed"], p=req.get("p", -1.0) if
                    req.get("p") is not None else -1.0, cloud=req.get("cloud") or "",
                    config_yaml=cfg_text, save_pcd="")
            map_rec = self._map_record(spec, r, time.monotonic() - t0)
            db.upsert_map(conn, exp_id, map_rec)
            m = db.get_map(conn, exp_id, spec.type, spec.seed)
            if not r.success:
                rospy.logwarn(f"orchestrator: map {req}: {r.status}: {r.message}")
                continue
            stamp = r.ecs.header.stamp
            if not self._wait(lambda: all(self.ready.get(n) == stamp for n in STAGE_NODES),
                              120.0):
                rospy.logerr("orchestrator: planner nodes did not load the map; skipping it")
                continue
            start = [r.start.x, r.start.y, r.start.z]
            goal = [r.goal.x, r.goal.y, r.goal.z]
            for seed in self.sweep.episode_seeds(spec):
                for combo in combos:
                    if (m["id"], combo.frontend, combo.backend, seed) in done:
                        continue
                    rid += 1
                    err = self._apply_params(combo.params)
                    rec = (self._config_failure(combo, seed, err) if err else
                           self._episode(rid, combo, seed, start, goal))
                    db.insert_run(conn, exp_id, m["id"], rec)
                    n_runs += 1
                    rospy.loginfo(f"orchestrator: {spec.type} seed {spec.seed} "
                                  f"{combo.name}: {rec['status']}")
        conn.close()
        rospy.loginfo(f"orchestrator: {n_runs} runs written to {self.out}")
        rospy.set_param("~finished", True)

    def _apply_params(self, params):
        """Sets the combination's parameters on the planner nodes (over the launch's values)
        and reloads them; returns "" or why a node refused them."""
        if params == self.combo_params:
            return ""
        self.touched |= set(params)  # every section set once is reset to the launch's value
        for node in PLANNER_NODES:
            for sec in sorted(self.touched):
                key = f"/{node}/{sec}"
                if (node, sec) not in self.launch_params:
                    self.launch_params[(node, sec)] = rospy.get_param(key, None)
                base = self.launch_params[(node, sec)]
                over = params.get(sec)
                if isinstance(base, dict) and isinstance(over, dict):
                    value = sweep_mod.deep_merge(base, over)
                else:
                    value = over if sec in params else base
                if value is None:
                    if rospy.has_param(key):
                        rospy.delete_param(key)
                else:
                    rospy.set_param(key, value)
        self.combo_params = params
        errors = []
        for node in PLANNER_NODES:
            r = self.reload[node]()
            if not r.success:
                errors.append(f"{node}: {r.message}")
        if errors:
            # The nodes kept their previous configuration; the next combination sets again.
            self.combo_params = None
        return "; ".join(errors)

    def _config_failure(self, combo, seed, err):
        rospy.logwarn(f"orchestrator: {combo.name}: parameters refused: {err}")
        return {"frontend": combo.frontend, "backend": combo.backend, "seed": seed,
                "params": {"combo_params": combo.params}, "mode": "ros",
                "worker": runner.worker_name(), "created": db.now_iso(), "wall_s": 0.0,
                "status": "error:config", "failed_stage": "",
                "message": f"parameters refused by the planner nodes: {err}"}

    def _map_record(self, spec, r, wall):
        rec = {"map_type": spec.type, "map_index": spec.index, "map_seed": spec.seed,
               "status": "ok" if r.success else (r.status or "failed"), "message": r.message,
               "params": {"request": spec.request()}, "gen_wall_s": wall}
        if r.success:
            e = r.ecs
            rec.update(density=e.density, structure=e.structure, occupied=e.occupied,
                       voxels=e.voxels, clutter=e.clutter if math.isfinite(e.clutter) else None,
                       resolution=e.resolution, robot_radius=e.robot_radius,
                       origin=[e.origin.x, e.origin.y, e.origin.z],
                       size=[e.size.x, e.size.y, e.size.z],
                       start=[r.start.x, r.start.y, r.start.z],
                       goal=[r.goal.x, r.goal.y, r.goal.z],
                       max_free_distance=(e.robot_radius / e.clutter if e.clutter > 0 and
                                          math.isfinite(e.clutter) else None))
        return rec

    def _record_latencies(self, doc, rid, t0):
        """Per node stage, in its stats (the runs' stats JSON), in s: `latency`, from the
        stage's input leaving its sender (the request, sent at wall time t0, or the previous
        node's publish, stamped `node_published_wall`) to this stage's answer reaching the
        orchestrator; and `node_overhead` = what the node graph adds to the pipeline beyond
        the stage's compute: the span from the input leaving to this node's publish (to the
        orchestrator's receipt for the back-end, whose answer the orchestrator and the tracker
        wait for) minus the compute, split into `node_in_node` (the node's callback, entry to
        publish, minus the compute) and `node_transport` (the rest: the input's serialisation,
        wire and wake-up). The corridor's and the back-end's answers reaching this measuring
        client are not part of the pipeline, so they are in `latency` only; timing from the
        orchestrator's receipt of the previous answer instead made the back-end's overhead
        negative when its node heard the corridor first. The back-end node also runs the
        validation and verify stages before it answers: their times are compute."""
        sent = t0
        for stage, kind in (("frontend", "path"), ("corridor", "corridor"),
                            ("backend", "trajectory")):
            arrived = self.col.arrived.get((kind, rid))
            if arrived is None:
                break
            st = doc["stages"].get(stage)
            stats = st.setdefault("stats", {}) if st is not None else {}
            published = stats.pop("node_published_wall", None)
            published = float(published) if published is not None else None
            if st is not None:
                own = float(st.get("time") or 0.0)
                if stage == "backend":
                    own += sum(float((doc["stages"].get(s) or {}).get("time") or 0.0)
                               for s in ("validation", "verify"))
                span = (arrived if stage == "backend" or published is None else published) - sent
                stats["latency"] = arrived - sent
                stats["node_overhead"] = span - own
                handling = stats.get("node_handling")
                if handling is not None:
                    stats["node_in_node"] = float(handling) - own
                    stats["node_transport"] = span - float(handling)
            sent = published if published is not None else arrived

    def _episode(self, rid, combo, seed, start, goal):
        msg = PlanRequest()
        msg.header.stamp = rospy.Time.now()
        msg.request_id = rid
        msg.start = Point(*start)
        msg.goal = Point(*goal)
        msg.seed = seed
        msg.frontend = combo.frontend
        msg.backend = combo.backend
        t0 = time.time()  # the wall clock the nodes stamp their answers with
        self.req_pub.publish(msg)
        traj = self.col.wait("trajectory", rid, self.plan_timeout)
        wall = time.time() - t0
        base = {"frontend": combo.frontend, "backend": combo.backend, "seed": seed,
                "params": {"combo_params": combo.params}, "mode": "ros",
                "worker": runner.worker_name(), "created": db.now_iso(), "wall_s": wall}
        if traj is None:
            base.update(status="timeout", failed_stage="",
                        message=f"no trajectory answer within {self.plan_timeout} s")
            return base
        path = self.col.msgs.get(("path", rid))
        corridor = self.col.msgs.get(("corridor", rid))
        base["params"] = self._used_params(combo, path, corridor, traj)
        if self.sweep.fly:  # what the simulator flies, as a batch run's `flight` section
            base["params"]["flight"] = {"profile": self.flight_profile,
                                        "disturbance": self.disturbance}
        doc = {"status": traj.status, "stages": {}}
        if path is not None:
            doc["stages"]["frontend"] = stage_doc(path.status if path.status.startswith(
                "frontend") else "success", path)
        if corridor is not None and path is not None and path.status == "success":
            doc["stages"]["corridor"] = stage_doc(corridor.status if corridor.status.startswith(
                "corridor") else "success", corridor)
        if corridor is not None and corridor.status == "success":
            stats = stats_of(traj)
            be_failed = traj.status.startswith("backend")
            doc["stages"]["backend"] = {"status": traj.status.split(":")[-1] if be_failed else
                                        "success", "time": traj.compute_time,
                                        "message": traj.message if be_failed else "",
                                        "stats": stats}
            if not be_failed:
                check_failed = traj.status.startswith("validation")
                doc["stages"]["validation"] = {
                    "status": "validation_failed" if check_failed else "success",
                    "time": stats.get("validation_time", 0.0),
                    "message": traj.message if check_failed else "", "stats": {}}
                if "verify_ok" in stats:  # the back-end node's independent verdict
                    ok = stats["verify_ok"] > 0.5
                    doc["stages"]["verify"] = {
                        "status": "success" if ok else "validation_failed",
                        "time": stats.get("verify_time", 0.0),
                        "message": traj.message if traj.status.startswith("verify") else "",
                        "stats": {"min_clearance": stats.get("min_clearance")}}
        metrics = {}
        if path is not None and path.positions:
            pts = np.array([[p.x, p.y, p.z] for p in path.positions])
            metrics["path_length"] = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
        if corridor is not None:
            metrics["num_polytopes"] = len(corridor.polytopes)
        stats = stats_of(traj)
        if traj.durations:
            T = sum(traj.durations)
            metrics["traj_duration"] = T
            metrics["jerk_integral"] = stats.get("jerk_integral")
            metrics["distance_to_goal"] = float(np.linalg.norm(poly_eval(traj, T) - goal))
            metrics["max_speed"] = stats.get("max_speed")
            metrics["max_acc"] = stats.get("max_acc")
            metrics["collision"] = bool(stats.get("collision", 0.0))
        doc["metrics"] = metrics
        self._record_latencies(doc, rid, t0)
        if traj.status == "success" and self.sweep.fly:
            doc["flight"] = self._fly(traj, goal, seed)
        rec = dict(base)
        rec.update(runner.record_from_plan(doc))
        flight_msg = (doc.get("flight") or {}).get("message")
        if flight_msg:
            rec["message"] = "; ".join(m for m in (rec.get("message"), f"flight: {flight_msg}") if m)
        if self.store and traj.durations:
            rec["_trajectory"] = {
                "path": [[p.x, p.y, p.z] for p in path.positions] if path else None,
                "corridor": None,
                "trajectory": {"duration": sum(traj.durations),
                               "jerk_integral": stats.get("jerk_integral"),
                               "samples": samples(traj)}}
        return rec

    @staticmethod
    def _used_params(combo, path, corridor, traj):
        """What each stage ran with, as its answer reports it: the planner's parameters (its
        params struct after configure, YAML) and the node's configuration hash."""
        out = {"combo_params": combo.params, "config_hash": {}}
        for stage, msg, name in (("frontend", path, combo.frontend),
                                 ("corridor", corridor, corridor.generator if corridor else ""),
                                 ("backend", traj, combo.backend)):
            if msg is None:
                continue
            if msg.config_hash:
                out["config_hash"][stage] = msg.config_hash
            if name and name != "none" and msg.params:
                out[name] = yaml.safe_load(msg.params)
        return out

    def _fly(self, traj, goal, seed):
        p0 = poly_eval(traj, 0.0)
        pose = Pose()
        pose.position = Point(*p0)
        pose.orientation.w = 1.0
        self.crash = None
        n_cmd = self.n_cmd
        # Paused, the simulator publishes the teleported state once; the tracker answers it with a
        # rotor command, so it has seen the new state before it is told to hover there. Hover,
        # trajectory and its acceptance all happen before time runs: the flight starts exactly at
        # the trajectory's start, hovering (as the in-process flight does).
        # The run seed restarts the noise and gust streams, as the batch runner seeds a flight.
        self.set_state(pose=pose, linear_velocity=Vector3(), angular_velocity=Vector3(),
                       hover_rotors=True, reseed=True, seed=seed)
        try:
            if not self._wait(lambda: self.n_cmd > n_cmd, 30.0):
                return {"crashed": False, "reached_goal": False,
                        "message": "tracker did not answer the teleported state"}
            h = self.hover()
            if not h.success:
                return {"crashed": False, "reached_goal": False, "message": h.message}
            before = self.status.command_id if self.status else 0
            self._wait(lambda: self.status is not None and self.status.command_id > before, 5.0)
            before = self.status.command_id if self.status else 0
            self.rpm3 = []
            self.truth = []
            fly = PolynomialTrajectory()
            fly.header = traj.header
            fly.header.stamp = rospy.Time(0)  # start now
            fly.degree, fly.durations, fly.coefficients = traj.degree, traj.durations, \
                traj.coefficients
            fly.source, fly.status, fly.result = traj.source, traj.status, traj.result
            self.fly_pub.publish(fly)
            if not self._wait(lambda: self.status is not None and
                              self.status.command_id > before, 15.0):
                return {"crashed": False, "reached_goal": False,
                        "message": "tracker did not accept the trajectory: " +
                        (self.status.message if self.status else "no status")}
            self.recording = True
            self.pause(False)
            ok = self._wait(lambda: self.crash is not None or (
                self.status is not None and self.status.command_id > before and
                self.status.command == "trajectory" and self.status.command_done),
                self.flight_timeout)
            st = self.status
            T = sum(traj.durations)
            t_start = st.command_time if st else 0.0
            # The status, odometry, rotor and ground-truth topics arrive independently and
            # their callbacks lag behind on a loaded machine: judge the end point on odometry
            # at least as new as the status that says the trajectory is done (a stale message
            # made a reached goal look missed), and integrate only once the samples cover
            # [0, T] (a cut-off tail made the energy 8 % short).
            if ok and st is not None:
                self._wait(lambda: self.odom is not None and
                           self.odom.header.stamp >= st.header.stamp and
                           self.rpm3 and self.rpm3[-1][0] >= t_start + T and
                           self.truth and self.truth[-1][0] >= t_start + T, 10.0)
            self.recording = False
            goal_tol = rospy.get_param("frontend/pipeline/goal_tolerance")
            pos = self.odom.pose.pose.position if self.odom else None
            end_dist = (math.dist([pos.x, pos.y, pos.z], goal) if pos else float("inf"))
            joules = running_between(self.rpm3, t_start, t_start + T)
            rpm3_s = running_between(self.rpm3, t_start, t_start + T, rate=1, total=4)
            errors = [float(np.linalg.norm(np.asarray(p) - poly_eval(traj, t - t_start)))
                      for t, p in self.truth if t_start <= t <= t_start + T]
            return {"tracking_error_mean": float(np.mean(errors)) if errors else None,
                    "tracking_error_max": max(errors) if errors else None,
                    "energy_rpm3": rpm3_s / T if rpm3_s is not None and T > 0 else None,
                    "energy_wh": joules / 3600.0 if joules is not None else None,
                    "mean_power_w": joules / T if joules is not None and T > 0 else None,
                    "profile": self.flight_profile,
                    "disturbance": self.disturbance,
                    "crashed": self.crash is not None, "reached_goal": bool(
                        ok and self.crash is None and end_dist <= goal_tol),
                    # Not done within ~flight_timeout (wall): not a missed goal.
                    "timed_out": bool(not ok and self.crash is None),
                    "message": "" if end_dist <= goal_tol else
                    f"ended {end_dist:.3f} m from the goal (tolerance {goal_tol} m)",
                    "duration": T}
        finally:
            self.recording = False
            self.pause(True)


def main():
    rospy.init_node("benchmark_orchestrator")
    try:
        Orchestrator().run()
    except Exception as e:  # a failed sweep must say why, then stop the launch
        rospy.logfatal(f"orchestrator: {type(e).__name__}: {e}")
        rospy.set_param("~finished", False)
        raise
    finally:
        if rospy.get_param("~shutdown_when_done", True):
            rospy.signal_shutdown("sweep finished")


if __name__ == "__main__":
    main()
