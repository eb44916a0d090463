#include "quadplan/frontend/mpl.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <unordered_map>

#include "configure_yaml.h"
#include "geodesic_guide.h"
#include "quadplan/frontend/primitives.h"
#include "quadplan/map/path_utils.h"

namespace quadplan {

std::string MplParams::validate() const {
  std::string err = checkRanges(*this);
  if (!err.empty()) return err;
  if (control != "acceleration" && control != "jerk")
    return "control must be acceleration or jerk (got '" + control + "')";
  if (stop_durations.empty()) return "stop_durations must not be empty";
  if (!std::is_sorted(stop_durations.begin(), stop_durations.end()))
    return "stop_durations must be ascending";
  return "";
}

std::string MplFrontEnd::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> MplFrontEnd::paramInfo() const { return describeParams(params_); }
std::string MplFrontEnd::configure(const std::string& yaml) {
  return detail::configureFromYaml(yaml, &params_);
}

namespace {

using Key = std::array<int64_t, 9>;
struct KeyHash {
  size_t operator()(const Key& k) const {
    uint64_t h = 1469598103934665603ull;
    for (int64_t x : k) h = (h ^ static_cast<uint64_t>(x)) * 1099511628211ull;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

struct Node {
  State s;
  double g = INFINITY;  // cost when closed; before, the best g pushed so far
  int parent = -1;
  Vec3 u = Vec3::Zero();  // input of the primitive from the parent (set when closed)
  bool closed = false;
};

// Lazy A*: an entry carries the primitive that reaches its node, checked only when popped.
struct Entry {
  double f, g;
  int id;              // >= 0 lattice node, < 0 goal candidate -(id + 1)
  int parent = -1;     // node the primitive starts from (-1: the root / a goal entry)
  int input = -1;      // index into the input set
  bool operator>(const Entry& o) const {
    if (f != o.f) return f > o.f;
    if (g != o.g) return g < o.g;  // deeper first among ties
    return id > o.id;
  }
};

// Route stage: after the lattices, straight rest-to-rest moves along the exact voxel route
// (geodesic_guide.h VoxelRoute: a face-connected chain of free voxels to the goal region).
// From a state at rest at p: the goal itself if a straight segment to it is free and within
// route_hops voxels, else the farthest of the next route_hops route voxels (centres) that a
// straight segment reaches; the move along it is, with acceleration inputs, accelerate /
// cruise / brake at constant inputs along the segment (the largest input within a_max, the
// per-axis input bounds u_xy / u_z and the vertical bounds; cruise at v_max or the per-axis
// speed bounds), with jerk inputs the rest-to-rest quintic whose duration meets the same
// bounds. Every piece passes checkSegment as the lattice's primitives do (samples at
// check_spacing, chords exact, limits); a rejected move tries the next nearer voxel. A moving
// start first comes to rest (stopManeuver's quintic to its natural stopping point or back to
// the start). The lattices' time-outs on obstacle maps were in free shells of one or two voxels,
// which a lattice spaced by its primitives' displacements (0.25-1 m) rarely threads; the route's
// voxels lie in them. Cost as for primitives: effort + rho T.
Result<Path> routeStage(const MplParams& P, const Problem& problem,
                        const detail::VoxelRoute& route, const Vec3& input_bound, int order,
                        double spacing, const Vec3& axis_v, const Vec3& axis_a,
                        const StopCondition& stop, const Stopwatch& watch) {
  using R = Result<Path>;
  const VoxelGrid& map = *problem.map;
  const DynamicLimits& lim = problem.limits;
  const Vec3& goal = problem.goal.pos;
  const double tol = problem.goal_tolerance;
  int64_t moves = 0, rejected = 0, chord_checks = 0;
  double cost = 0.0;
  std::vector<PolySegment> segs;
  auto finish = [&](R r) {
    r.stats["time"] = watch.seconds();
    r.stats["route_stage"] = 1.0;
    r.stats["route_moves"] = static_cast<double>(moves);
    r.stats["route_moves_rejected"] = static_cast<double>(rejected);
    r.stats["route_collision_checks"] = static_cast<double>(chord_checks);
    return r;
  };
  auto stopped = [&]() {
    return finish(stop.cancelled() ? R::failure(Status::kCancelled, "mpl: cancelled")
                                   : R::failure(Status::kTimeout, "mpl: deadline reached"));
  };
  auto effort = [&](const PolySegment& seg) {
    return (order == 3 ? seg.jerkCost() : seg.accelerationCost()) + P.rho * seg.duration;
  };
  const State& start = problem.start;
  State at;  // the current state at rest
  at.pos = start.pos;
  const bool start_rest = start.vel.norm() <= 1e-9 && (order == 2 || start.acc.norm() <= 1e-9);
  if (!start_rest) {
    PolySegment brake;
    if (!stopManeuver(start, start.pos, INFINITY, P.stop_durations, map, lim, spacing, &brake,
                      &chord_checks, axis_v, axis_a))
      return finish(R::failure(Status::kNoSolution,
                               "mpl: lattices failed and the start cannot come to rest"));
    segs.push_back(brake);
    cost += effort(brake);
    at.pos = brake.state(brake.duration).pos;
  }
  // The move from rest at a to rest at b (one or three segments), empty if rejected.
  auto restToRest = [&](const Vec3& a, const Vec3& b) {
    std::vector<PolySegment> out;
    const Vec3 d = b - a;
    const double len = d.norm();
    if (len <= 1e-12) return out;
    const Vec3 dir = d / len;
    double acc = lim.a_max, vel = lim.v_max;
    for (int i = 0; i < 3; ++i) {
      const double c = std::abs(dir(i));
      if (c <= 1e-12) continue;
      acc = std::min({acc, axis_a(i) / c, order == 2 ? input_bound(i) / c : INFINITY});
      vel = std::min(vel, axis_v(i) / c);
    }
    // Inside the bounds by a hair: the checks compare at +1e-9.
    acc *= 1.0 - 1e-6;
    vel *= 1.0 - 1e-6;
    if (!(acc > 0) || !(vel > 0)) return out;
    State from;
    from.pos = a;
    if (order == 2) {
      double ta = std::sqrt(len / acc), tc = 0.0;
      if (acc * ta > vel) {
        ta = vel / acc;
        tc = (len - vel * ta) / vel;
      }
      out.push_back(constantInput(from, acc * dir, ta, 2));
      if (tc > 0) out.push_back(constantInput(out.back().state(ta), Vec3::Zero(), tc, 2));
      out.push_back(constantInput(out.back().state(out.back().duration), -acc * dir, ta, 2));
    } else {
      // Minimum-jerk rest-to-rest: peak speed 1.875 len / T, peak acceleration (10 / sqrt 3) len / T^2.
      const double T = std::max(1.875 * len / vel, std::sqrt(5.7736 * len / acc));
      State to;
      to.pos = b;
      out.push_back(quinticConnection(from, to, T));
    }
    for (const PolySegment& seg : out)
      if (checkSegment(seg, map, lim, spacing, &chord_checks, axis_v, axis_a) !=
          SegmentCheck::kFree) {
        out.clear();
        break;
      }
    return out;
  };
  const double reach = P.route_hops * map.resolution();
  // Each move ends at least one route voxel nearer the goal region (hop counts fall), so the
  // loop ends; the bound guards against a route that does not.
  const int32_t h0 = route.hops(at.pos);
  for (int32_t guard = 0; guard <= std::max<int32_t>(h0, 0) + 2; ++guard) {
    if (stop.shouldStop()) return stopped();
    if ((at.pos - goal).norm() <= tol) {
      R r = R::success(sampleSegments(start, segs, P.output_dt, map, spacing));
      if (order == 2 && r.value.size() > 1) r.value.accelerations[0] = start.acc;
      r.stats["cost"] = cost;
      r.stats["duration"] = r.value.times.back();
      return finish(r);
    }
    // The move to b if accepted: the goal first when near, else the farthest route voxel.
    bool moved = false;
    auto tryMove = [&](const Vec3& b) {
      const std::vector<PolySegment> move = restToRest(at.pos, b);
      if (move.empty()) {
        ++rejected;
        return false;
      }
      for (const PolySegment& seg : move) {
        segs.push_back(seg);
        cost += effort(seg);
      }
      at.pos = move.back().state(move.back().duration).pos;
      ++moves;
      return moved = true;
    };
    if ((goal - at.pos).norm() <= reach && map.inBounds(goal) && !map.pointCollides(goal) &&
        !segmentCollidesConservative(map, at.pos, goal))
      tryMove(goal);
    if (!moved) route.visitVisibleAhead(at.pos, static_cast<size_t>(P.route_hops), tryMove);
    if (!moved) break;
  }
  return finish(R::failure(Status::kNoSolution,
                           "mpl: lattices and the route stage failed to reach the goal"));
}

}  // namespace

Result<Path> MplFrontEnd::plan(const Problem& problem, const StopCondition& stop) {
  Stopwatch watch;
  using R = Result<Path>;
  const MplParams& P = params_;
  {
    auto c = checkProblem(problem);
    if (!c.ok()) return R::failureFrom(c);
  }
  if (stop.cancelled()) return R::failure(Status::kCancelled, "mpl: cancelled");
  // The lattices may use lattice_budget_share of the budget, then the route stage takes over
  // (no deadline: only the expansion counts switch).
  const double route_switch_remaining = (1.0 - P.lattice_budget_share) * stop.remaining();
  const State& start = problem.start;
  const DynamicLimits& lim = problem.limits;
  if (!start.vel.allFinite() || !start.acc.allFinite())
    return R::failure(Status::kInvalidInput, "mpl: start velocity/acceleration must be finite");
  if (start.vel.norm() > lim.v_max + 1e-9 || start.acc.norm() > lim.a_max + 1e-9)
    return R::failure(Status::kInvalidInput, "mpl: start state exceeds v_max/a_max");
  const int order = P.control == "jerk" ? 3 : 2;
  const VoxelGrid& map = *problem.map;
  const double spacing = P.check_spacing * map.resolution();
  const double inf = INFINITY;
  const Vec3 axis_v(inf, inf, P.v_max_z > 0 ? P.v_max_z : inf);
  const Vec3 axis_a(inf, inf, P.a_max_z > 0 ? P.a_max_z : inf);
  // Heuristic bounds: the norm limits (and vertical ones); the terminal quintic is bounded by
  // them, not by the primitive inputs, so they keep the heuristic admissible.
  const Vec3 h_v = axis_v.cwiseMin(Vec3::Constant(lim.v_max));
  const Vec3 h_a = axis_a.cwiseMin(Vec3::Constant(lim.a_max));
  const Vec3& goal = problem.goal.pos;
  const double tol = problem.goal_tolerance;
  detail::GeodesicGuide guide;
  if (P.guide_cells > 0 && !guide.build(map, goal, static_cast<int>(P.guide_cells), stop))
    return stop.cancelled() ? R::failure(Status::kCancelled, "mpl: cancelled")
                            : R::failure(Status::kTimeout, "mpl: deadline reached");
  detail::VoxelRoute route;
  if (P.route_heuristic &&
      !route.build(map, goal, tol, stop, P.route_budget_share * stop.remaining()) &&
      stop.shouldStop())  // past the route's share only: search without its bound
    return stop.cancelled() ? R::failure(Status::kCancelled, "mpl: cancelled")
                            : R::failure(Status::kTimeout, "mpl: deadline reached");
  // +inf: the goal cannot be reached from s (the state is not worth keeping).
  auto heuristic = [&](const State& s) {
    double t = minTimeToGoal(s, goal, tol, h_v, h_a, lim.v_max);
    if (guide.built()) t = std::max(t, (guide.lowerBound(s.pos) - tol) / lim.v_max);
    if (route.built()) t = std::max(t, detail::routeLowerBound(route, s.pos, map) / lim.v_max);
    return P.heuristic_weight * P.rho * t;
  };

  // Input set. a_max is a norm bound: acceleration inputs of the per-axis grid beyond it (the
  // diagonals of {-u, 0, u}^3 for u = 2) are scaled onto the a_max ball, so every direction of
  // the grid stays available and the limit holds.
  std::vector<Vec3> inputs;
  const int n = static_cast<int>(P.input_levels);
  const Vec3 ub(P.u_xy, P.u_xy, P.u_z);
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        Vec3 u(ub.x() * i / n, ub.y() * j / n, ub.z() * k / n);
        if (order == 2 && u.norm() > lim.a_max) u *= lim.a_max / u.norm();
        if (order == 2 && (u.cwiseAbs().array() > axis_a.array() + 1e-9).any()) continue;
        inputs.push_back(u);
      }

  auto keyOf = [&](const State& s) {
    Key k;
    for (int i = 0; i < 3; ++i) {
      k[i] = std::llround(s.pos[i] / P.state_resolution);
      k[3 + i] = std::llround(s.vel[i] / P.state_resolution);
      k[6 + i] = order == 3 ? std::llround(s.acc[i] / P.state_resolution) : 0;
    }
    return k;
  };

  // Durations tried in turn: a lattice exhausted at the primary duration (a start boxed in
  // at the lattice's 1 m spacing) is searched again with the shorter fallback duration.
  std::vector<double> durations = {P.primitive_duration};
  if (P.fallback_duration > 0 && P.fallback_duration < P.primitive_duration)
    durations.push_back(P.fallback_duration);
  // The route stage (see routeStage below) needs the exact voxel route.
  const bool route_stage = P.route_hops > 0 && route.built();
  std::map<std::string, double> exhausted_stats;
  bool lattice_time_up = false;
  for (const double T : durations) {
    if (lattice_time_up) break;
    std::vector<Node> nodes;
    std::unordered_map<Key, int, KeyHash> index;
    std::vector<std::pair<int, PolySegment>> goals;  // (node, terminal segment or empty)
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
    int64_t expansions = 0, primitives = 0, chord_checks = 0, terminal_attempts = 0;
    int64_t rejected_limits = 0, rejected_collision = 0;

    Node root;
    root.s = start;
    root.s.t = 0.0;
    root.g = 0.0;
    if (order == 2) root.s.acc = Vec3::Zero();  // acceleration is an input, not state
    nodes.push_back(root);
    index[keyOf(root.s)] = 0;

    auto stats = [&]() {
      std::map<std::string, double> st;
      st["time"] = watch.seconds();
      st["expansions"] = static_cast<double>(expansions);
      st["primitives_checked"] = static_cast<double>(primitives);
      st["collision_checks"] = static_cast<double>(chord_checks);
      st["lattice_states"] = static_cast<double>(nodes.size());
      st["terminal_attempts"] = static_cast<double>(terminal_attempts);
      st["rejected_limits"] = static_cast<double>(rejected_limits);
      st["rejected_collision"] = static_cast<double>(rejected_collision);
      st["open_entries"] = static_cast<double>(open.size());
      st["primitive_duration"] = T;
      return st;
    };
    auto failWith = [&](Status s, const std::string& msg) {
      R r = R::failure(s, "mpl: " + msg);
      r.stats = stats();
      return r;
    };
    {
      const double h0 = heuristic(root.s);
      if (!std::isfinite(h0)) return failWith(Status::kNoSolution, "the goal is not reachable from the start");
      open.push({h0, 0.0, 0});
    }
    // Speeds of a constant-acceleration primitive are convex in t: the end points bound them, so
    // the limit check of acceleration primitives needs no curve and is done when pushing.
    const Vec3 v_axis_tol = axis_v.array() + 1e-9;

    while (!open.empty()) {
      if (stop.shouldStop())
        return stop.cancelled() ? failWith(Status::kCancelled, "cancelled")
                                : failWith(Status::kTimeout, "deadline reached");
      const Entry e = open.top();
      open.pop();
      if (e.id < 0) {
        // Goal node: rebuild the primitive chain.
        const auto& [last, terminal] = goals[-(e.id + 1)];
        std::vector<PolySegment> segs;
        if (terminal.duration > 0) segs.push_back(terminal);
        for (int v = last; nodes[v].parent >= 0; v = nodes[v].parent)
          segs.push_back(constantInput(nodes[nodes[v].parent].s, nodes[v].u, T,
                                       order));
        std::reverse(segs.begin(), segs.end());
        R r = R::success(sampleSegments(start, segs, P.output_dt, map, spacing));
        if (!segs.empty() && order == 2 && r.value.size() > 1) r.value.accelerations[0] = start.acc;
        r.stats = stats();
        r.stats["cost"] = e.g;
        r.stats["duration"] = r.value.times.back();
        return r;
      }
      if (nodes[e.id].closed) continue;
      if (e.parent >= 0) {
        // The lazy check: only primitives that reach the front of the queue are checked.
        State from = nodes[e.parent].s;
        if (order == 2) from.acc = Vec3::Zero();
        const PolySegment seg = constantInput(from, inputs[e.input], T, order);
        ++primitives;
        const SegmentCheck check = checkSegment(seg, map, lim, spacing, &chord_checks, axis_v, axis_a);
        if (check != SegmentCheck::kFree) {
          ++(check == SegmentCheck::kLimits ? rejected_limits : rejected_collision);
          continue;  // another entry may still reach this state
        }
      }
      Node& cur = nodes[e.id];
      cur.closed = true;
      cur.g = e.g;
      if (e.parent >= 0) {
        cur.parent = e.parent;
        cur.u = inputs[e.input];
      }
      if (++expansions > P.max_expansions)
        return failWith(Status::kNoSolution,
                        "expansion limit " + std::to_string(P.max_expansions) + " reached");
      if (T != durations.back() && P.primary_expansions > 0 &&
          expansions > P.primary_expansions)
        break;  // on to the fallback lattice
      if (T == durations.back() && route_stage && P.fallback_expansions > 0 &&
          expansions > P.fallback_expansions)
        break;  // on to the route stage
      if (route_stage && stop.remaining() < route_switch_remaining) {
        lattice_time_up = true;  // on to the route stage, whichever lattice this is
        break;
      }
      const State s = cur.s;
      const double g = e.g;
      const double dist = (s.pos - goal).norm();
      // With acceleration inputs a lattice state holds no acceleration: it is at rest when v = 0.
      const bool rest = s.vel.norm() <= 1e-9 && (order == 2 || s.acc.norm() <= 1e-9);
      if (dist <= tol && rest) {
        goals.push_back({e.id, PolySegment()});
        open.push({g, g, -static_cast<int>(goals.size())});
      } else if (dist <= tol + P.goal_reach) {
        ++terminal_attempts;
        PolySegment term;
        State from = s;
        if (order == 2) from.acc = e.id == 0 ? start.acc : cur.u;
        if (stopManeuver(from, goal, tol, P.stop_durations, map, lim, spacing, &term,
                         &chord_checks, axis_v, axis_a)) {
          const double effort = order == 3 ? term.jerkCost() : term.accelerationCost();
          const double gg = g + effort + P.rho * term.duration;
          goals.push_back({e.id, term});
          open.push({gg, gg, -static_cast<int>(goals.size())});
        }
      }
      for (size_t ui = 0; ui < inputs.size(); ++ui) {
        const Vec3& u = inputs[ui];
        State from = s;
        if (order == 2) from.acc = Vec3::Zero();
        const PolySegment seg = constantInput(from, u, T, order);
        State next = seg.state(T);
        if (order == 2) {
          next.acc = Vec3::Zero();
          if (next.vel.norm() > lim.v_max + 1e-9 ||
              (next.vel.cwiseAbs().array() > v_axis_tol.array()).any()) {
            ++rejected_limits;
            continue;
          }
        }
        const double g2 = g + (u.squaredNorm() + P.rho) * T;
        const Key k = keyOf(next);
        auto it = index.find(k);
        int id;
        if (it == index.end()) {
          const double h2 = heuristic(next);
          if (!std::isfinite(h2)) continue;
          id = static_cast<int>(nodes.size());
          nodes.emplace_back();
          nodes[id].s = next;
          index.emplace(k, id);
        } else {
          id = it->second;
          if (nodes[id].closed) continue;
        }
        Node& nn = nodes[id];
        // Entries worse than one already queued are kept (lazy checks may reject the better
        // one), but not beyond a small factor: they would almost never be reached.
        if (g2 >= nn.g + P.rho * T * 4) continue;
        nn.g = std::min(nn.g, g2);
        open.push({g2 + heuristic(next), g2, id, e.id, static_cast<int>(ui)});
      }
    }
    exhausted_stats = stats();
  }
  if (route_stage) {
    R r = routeStage(P, problem, route, ub, order, spacing, axis_v, axis_a, stop, watch);
    for (const auto& [k, v] : exhausted_stats)
      if (!r.stats.count(k)) r.stats[k] = v;
    return r;
  }
  R r = R::failure(Status::kNoSolution, "mpl: lattice exhausted without reaching the goal");
  r.stats = exhausted_stats;
  return r;
}

QP_REGISTER(frontEndRegistry(), "mpl", MplFrontEnd);

}  // namespace quadplan
