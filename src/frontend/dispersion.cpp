// Online A* over the tiled dispersion graph (dispersion.h).
#include "quadplan/frontend/dispersion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <queue>
#include <unordered_map>

#include "configure_yaml.h"
#include "geodesic_guide.h"
#include "quadplan/map/path_utils.h"

namespace quadplan {

std::string DispersionParams::validate() const {
  std::string err = checkRanges(*this);
  if (!err.empty()) return err;
  err = build.validate();
  if (!err.empty()) return "build." + err;
  if (stop_durations.empty()) return "stop_durations must not be empty";
  if (!std::is_sorted(stop_durations.begin(), stop_durations.end()))
    return "stop_durations must be ascending";
  return "";
}

std::string DispersionFrontEnd::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> DispersionFrontEnd::paramInfo() const { return describeParams(params_); }
std::string DispersionFrontEnd::configure(const std::string& yaml) {
  DispersionParams p = params_;
  const std::string err = detail::configureFromYaml(yaml, &p);
  if (!err.empty()) return err;
  return setParams(p);
}

std::string findDataFile(const std::string& name, std::vector<std::string>* tried) {
  namespace fs = std::filesystem;
  std::vector<std::string> cands;
  if (fs::path(name).is_absolute()) {
    cands.push_back(name);
  } else {
    if (const char* env = std::getenv("QUADPLAN_DATA_DIR"); env && *env)
      cands.push_back((fs::path(env) / name).string());
    cands.push_back(name);
#ifdef QP_SOURCE_MAPS_DIR
    cands.push_back((fs::path(QP_SOURCE_MAPS_DIR) / name).string());
#endif
#ifdef QP_INSTALL_MAPS_DIR
    cands.push_back((fs::path(QP_INSTALL_MAPS_DIR) / name).string());
#endif
  }
  for (const std::string& c : cands) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return c;
  }
  if (tried) *tried = cands;
  return "";
}

std::string DispersionFrontEnd::setParams(const DispersionParams& p) {
  const std::string err = p.validate();
  if (!err.empty()) return err;
  Stopwatch watch;
  std::shared_ptr<const DispersionGraph> g;
  std::string source;
  if (p.build_in_memory) {
    // Built graphs are shared by every instance of the process (the build is deterministic).
    static std::mutex mutex;
    static std::map<std::string, std::shared_ptr<const DispersionGraph>> built;
    const std::string key = toYaml(p.build);
    std::lock_guard<std::mutex> lock(mutex);
    auto it = built.find(key);
    if (it == built.end()) {
      auto b = buildDispersionGraph(p.build);
      if (!b.ok()) return "build: " + b.message;
      it = built.emplace(key, std::make_shared<const DispersionGraph>(std::move(b.value))).first;
    }
    g = it->second;
    source = "memory";
  } else {
    if (p.graph_file.empty()) return "graph_file is empty (name a graph file or set build_in_memory)";
    std::vector<std::string> tried;
    source = findDataFile(p.graph_file, &tried);
    if (source.empty()) {
      std::string where;
      for (const std::string& t : tried) where += (where.empty() ? "" : ", ") + t;
      return "graph_file '" + p.graph_file + "' not found (tried " + where + ")";
    }
    // Files are read per configure (they may change between runs).
    auto l = loadDispersionGraph(source);
    if (!l.ok()) return l.message;
    g = std::make_shared<const DispersionGraph>(std::move(l.value));
  }
  params_ = p;
  graph_ = std::move(g);
  graph_source_ = source;
  graph_load_time_ = watch.seconds();
  return "";
}

namespace {

using Key = std::array<int64_t, 4>;  // vertex, tile x, y, z
struct KeyHash {
  size_t operator()(const Key& k) const {
    uint64_t h = 1469598103934665603ull;
    for (int64_t x : k) h = (h ^ static_cast<uint64_t>(x)) * 1099511628211ull;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

constexpr int kRouteVertex = -2;  // Node::vertex of a route node (rest at a route voxel)

struct Node {
  int vertex = -1;  // -1: the start; kRouteVertex: a route node (tile = its voxel)
  Vec3i tile = Vec3i::Zero();
  State s;  // world state
  double g = INFINITY;  // cost when closed; before, the best g queued
  int parent = -1;
  int edge = -1;  // graph edge from the parent; -1 = start connection (see start_segs)
  int start_seg = -1;
  bool closed = false;
};

// Lazy A*: an entry carries the edge that reaches its node, checked only when popped.
struct Entry {
  double f, g;
  int id;
  int parent = -1, edge = -1, start_seg = -1;
  bool operator>(const Entry& o) const {
    if (f != o.f) return f > o.f;
    if (g != o.g) return g < o.g;
    return id > o.id;
  }
};

}  // namespace

Result<Path> DispersionFrontEnd::plan(const Problem& problem, const StopCondition& stop) {
  Stopwatch watch;
  using R = Result<Path>;
  const DispersionParams& P = params_;
  {
    auto c = checkProblem(problem);
    if (!c.ok()) return R::failureFrom(c);
  }
  if (stop.cancelled()) return R::failure(Status::kCancelled, "dispersion: cancelled");
  const State& start = problem.start;
  const DynamicLimits& lim = problem.limits;
  if (!start.vel.allFinite() || !start.acc.allFinite())
    return R::failure(Status::kInvalidInput,
                      "dispersion: start velocity/acceleration must be finite");
  if (start.vel.norm() > lim.v_max + 1e-9 || start.acc.norm() > lim.a_max + 1e-9)
    return R::failure(Status::kInvalidInput, "dispersion: start state exceeds v_max/a_max");
  if (!graph_) {
    // Never configured: the default graph file (a file read, never a build).
    const std::string err = setParams(params_);
    if (!err.empty()) return R::failure(Status::kIoError, "dispersion: " + err);
  }
  const DispersionGraph& G = *graph_;
  const int dim = static_cast<int>(G.build.dimension);
  if (dim == 2 && (std::abs(start.vel.z()) > 1e-9 || std::abs(start.acc.z()) > 1e-9))
    return R::failure(Status::kInvalidInput,
                      "dispersion: a 2-D graph plans at fixed height; the start has vertical "
                      "velocity/acceleration");
  const VoxelGrid& map = *problem.map;
  const double spacing = P.check_spacing * map.resolution();
  const double L = G.build.tile_size;
  // Tile lattice anchored half a voxel inside the map origin: anchored at the origin, every
  // tile corner (where the graph's rest vertex sits) was an exact voxel corner, on the boundary
  // of up to eight voxels, and the corridor built on such paths changed with 1e-15 m of
  // rounding. A 2-D graph lives at the start height.
  Vec3 anchor = map.origin() + Vec3::Constant(0.5 * map.resolution());
  if (dim == 2) anchor.z() = start.pos.z();
  auto tileOrigin = [&](const Vec3i& k) -> Vec3 { return anchor + k.cast<double>() * L; };
  const Vec3& goal = problem.goal.pos;
  const double tol = problem.goal_tolerance;
  const Vec3 h_v = Vec3::Constant(lim.v_max), h_a = Vec3::Constant(lim.a_max);
  detail::GeodesicGuide guide;
  if (P.guide_cells > 0 && !guide.build(map, goal, static_cast<int>(P.guide_cells), stop))
    return stop.cancelled() ? R::failure(Status::kCancelled, "dispersion: cancelled")
                            : R::failure(Status::kTimeout, "dispersion: deadline reached");
  detail::VoxelRoute route;
  if (P.route_heuristic &&
      !route.build(map, goal, tol, stop, P.route_budget_share * stop.remaining()) &&
      stop.shouldStop())  // past the route's share only: search without its bound
    return stop.cancelled() ? R::failure(Status::kCancelled, "dispersion: cancelled")
                            : R::failure(Status::kTimeout, "dispersion: deadline reached");
  auto heuristic = [&](const State& s) {
    double t = minTimeToGoal(s, goal, tol, h_v, h_a, lim.v_max);
    if (guide.built()) t = std::max(t, (guide.lowerBound(s.pos) - tol) / lim.v_max);
    if (P.route_heuristic && route.built())
      t = std::max(t, detail::routeLowerBound(route, s.pos, map) / lim.v_max);
    return P.heuristic_weight * G.build.rho * t;
  };
  if (!std::isfinite(heuristic(start)))
    return R::failure(Status::kNoSolution, "dispersion: the goal is not reachable from the start");
  // Graph edge segments with `from`'s tile at the origin, computed once per plan.
  std::vector<PolySegment> edge_seg(G.edges.size());
  for (size_t i = 0; i < G.edges.size(); ++i) edge_seg[i] = G.edgeSegment(G.edges[i]);

  // One A* over the graph, with route nodes or without (see route_hops).
  auto search = [&](bool route_nodes) -> R {
  std::vector<Node> nodes;
  // Graph edge `edge` from node `parent` to node `child`, placed in the map. It ends exactly at
  // the child's position, where the child's own segments start (PolySegment::end).
  auto placedEdge = [&](int edge, int parent, int child) {
    PolySegment s = edge_seg[edge];
    s.c.col(0) += tileOrigin(nodes[parent].tile);
    s.end = nodes[child].s.pos;
    return s;
  };
  std::unordered_map<Key, int, KeyHash> index;
  std::vector<PolySegment> start_segs;
  std::vector<std::pair<int, PolySegment>> goals;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  int64_t expansions = 0, edges_checked = 0, chord_checks = 0, end_collisions = 0,
          edges_rejected = 0, route_connections = 0;

  auto stats = [&]() {
    std::map<std::string, double> st;
    st["time"] = watch.seconds();
    st["expansions"] = static_cast<double>(expansions);
    st["edges_checked"] = static_cast<double>(edges_checked);
    st["collision_checks"] = static_cast<double>(chord_checks);
    st["graph_vertices"] = static_cast<double>(G.vertices.size());
    st["edge_end_collisions"] = static_cast<double>(end_collisions);
    st["edges_rejected"] = static_cast<double>(edges_rejected);
    st["start_connections"] = static_cast<double>(start_segs.size());
    st["graph_edges"] = static_cast<double>(G.edges.size());
    st["graph_load_time"] = graph_load_time_;
    st["route_connections"] = static_cast<double>(route_connections);
    return st;
  };
  auto failWith = [&](Status s, const std::string& msg) {
    R r = R::failure(s, "dispersion: " + msg);
    r.stats = stats();
    return r;
  };
  auto stopped = [&]() {
    return stop.cancelled() ? failWith(Status::kCancelled, "cancelled")
                            : failWith(Status::kTimeout, "deadline reached");
  };

  // Relaxes a node (vertex v in tile k) reached from `parent` by `seg` at cost g2.
  auto relax = [&](int parent, int vertex, const Vec3i& k, double g2, int edge, int sseg) {
    const Key key{vertex, k.x(), k.y(), k.z()};
    auto it = index.find(key);
    int id;
    if (it == index.end()) {
      id = static_cast<int>(nodes.size());
      nodes.emplace_back();
      index.emplace(key, id);
      nodes[id].vertex = vertex;
      nodes[id].tile = k;
      if (vertex == kRouteVertex) {
        nodes[id].s = State();
        nodes[id].s.pos = map.center(k);
      } else {
        nodes[id].s = G.vertices[vertex].s;
        nodes[id].s.pos += tileOrigin(k);
      }
    } else {
      id = it->second;
    }
    Node& n = nodes[id];
    n.g = std::min(n.g, g2);  // tentative until closed
    const double h = heuristic(n.s);
    if (std::isfinite(h)) open.push({g2 + h, g2, id, parent, edge, sseg});
  };
  // Entries worse than the best queued one are kept (its lazy check may fail), within a margin.
  auto better = [&](int vertex, const Vec3i& k, double g2) {  // vertex: kRouteVertex too
    auto it = index.find(Key{vertex, k.x(), k.y(), k.z()});
    if (it == index.end()) return true;
    const Node& n = nodes[it->second];
    return !n.closed && g2 < n.g + 4.0 * G.build.rho;
  };

  // Start node and its connections to nearby vertex copies (cheapest first).
  Node root;
  root.g = 0.0;
  root.s = start;
  root.s.t = 0.0;
  nodes.push_back(root);
  // Connections from node `from` (the start or a route node) to the `count` cheapest
  // collision-free vertex copies within r tiles of its own (checked here, not lazily).
  auto connectToGraph = [&](int from, int r, int64_t count) {
    const State fs = nodes[from].s;
    const double g0 = nodes[from].g;
    Vec3i k0 = ((fs.pos - anchor) / L).array().floor().cast<int>();
    if (dim == 2) k0.z() = 0;
    struct Cand {
      double cost, T;
      int vertex;
      Vec3i tile;
    };
    std::vector<Cand> cands;
    for (int dz = dim == 3 ? -r : 0; dz <= (dim == 3 ? r : 0); ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
          for (size_t v = 0; v < G.vertices.size(); ++v) {
            const Vec3i k = k0 + Vec3i(dx, dy, dz);
            State to = G.vertices[v].s;
            to.pos += tileOrigin(k);
            if (!map.inBounds(to.pos) || map.pointCollides(to.pos)) continue;
            double T = 0.0;
            const double c = dispersionCost(fs, to, G.build, &T);
            if (std::isfinite(c)) cands.push_back({c, T, static_cast<int>(v), k});
          }
    std::stable_sort(cands.begin(), cands.end(),
                     [](const Cand& a, const Cand& b) { return a.cost < b.cost; });
    int64_t taken = 0;
    for (const Cand& c : cands) {
      if (taken >= count) break;
      if (stop.shouldStop()) return false;
      State to = G.vertices[c.vertex].s;
      to.pos += tileOrigin(c.tile);
      const PolySegment seg = quinticConnection(fs, to, c.T);
      ++edges_checked;
      if (checkSegment(seg, map, lim, spacing, &chord_checks) != SegmentCheck::kFree) continue;
      ++taken;
      start_segs.push_back(seg);
      if (better(c.vertex, c.tile, g0 + c.cost))
        relax(from, c.vertex, c.tile, g0 + c.cost, -1, static_cast<int>(start_segs.size()) - 1);
    }
    return true;
  };
  // A quintic from node `from` to rest at the farthest of the next route_hops route voxels
  // that the straight segment reaches (two tries: a moving state's quintic may bulge out).
  auto connectAlongRoute = [&](int from) {
    const State fs = nodes[from].s;
    const double g0 = nodes[from].g;
    int tries = 0;
    route.visitVisibleAhead(fs.pos, static_cast<size_t>(P.route_hops), [&](const Vec3& q) {
      ++tries;
      State to;
      to.pos = q;
      double T = 0.0;
      const double cost = dispersionCost(fs, to, G.build, &T);
      if (!std::isfinite(cost)) return tries >= 2;
      const PolySegment seg = quinticConnection(fs, to, T);
      ++edges_checked;
      if (checkSegment(seg, map, lim, spacing, &chord_checks) != SegmentCheck::kFree)
        return tries >= 2;
      ++route_connections;
      start_segs.push_back(seg);
      const Vec3i c = map.toIndex(q);
      if (better(kRouteVertex, c, g0 + cost))
        relax(from, kRouteVertex, c, g0 + cost, -1, static_cast<int>(start_segs.size()) - 1);
      return true;
    });
  };
  if (!connectToGraph(0, static_cast<int>(G.build.edge_tiles), P.start_edges)) return stopped();
  open.push({heuristic(root.s), 0.0, 0});

  while (!open.empty()) {
    if (stop.shouldStop()) return stopped();
    const Entry e = open.top();
    open.pop();
    if (e.id < 0) {
      const auto& [last, terminal] = goals[-(e.id + 1)];
      std::vector<PolySegment> segs;
      if (terminal.duration > 0) segs.push_back(terminal);
      for (int v = last; nodes[v].parent >= 0; v = nodes[v].parent) {
        const Node& n = nodes[v];
        if (n.edge < 0) {
          segs.push_back(start_segs[n.start_seg]);
        } else {
          segs.push_back(placedEdge(n.edge, n.parent, v));
        }
      }
      std::reverse(segs.begin(), segs.end());
      R r = R::success(sampleSegments(start, segs, P.output_dt, map, spacing));
      r.stats = stats();
      r.stats["cost"] = e.g;
      r.stats["duration"] = r.value.times.back();
      return r;
    }
    if (nodes[e.id].closed) continue;
    if (e.edge >= 0) {
      const PolySegment seg = placedEdge(e.edge, e.parent, e.id);
      ++edges_checked;
      if (checkSegment(seg, map, lim, spacing, &chord_checks) != SegmentCheck::kFree) {
        ++edges_rejected;
        continue;
      }
    }
    nodes[e.id].closed = true;
    nodes[e.id].g = e.g;
    if (e.id != 0) {
      nodes[e.id].parent = e.parent;
      nodes[e.id].edge = e.edge;
      nodes[e.id].start_seg = e.start_seg;
    }
    if (++expansions > P.max_expansions)
      return failWith(Status::kNoSolution,
                      "expansion limit " + std::to_string(P.max_expansions) + " reached");
    const State s = nodes[e.id].s;
    const int vertex = nodes[e.id].vertex;
    const Vec3i tile = nodes[e.id].tile;
    const double g = nodes[e.id].g;
    const double dist = (s.pos - goal).norm();
    if (dist <= tol && atRest(s)) {
      goals.push_back({e.id, PolySegment()});
      open.push({g, g, -static_cast<int>(goals.size())});
    } else if (dist <= tol + P.goal_reach) {
      PolySegment term;
      if (stopManeuver(s, goal, tol, P.stop_durations, map, lim, spacing, &term, &chord_checks)) {
        const double gg = g + term.jerkCost() + G.build.rho * term.duration;
        goals.push_back({e.id, term});
        open.push({gg, gg, -static_cast<int>(goals.size())});
      }
    }
    if (route_nodes) connectAlongRoute(e.id);
    if (vertex == kRouteVertex && route_nodes && P.route_graph_edges > 0 &&
        !connectToGraph(e.id, 0, P.route_graph_edges))
      return stopped();
    if (vertex < 0) continue;  // the start's graph connections were pushed up front
    for (int ei : G.out[vertex]) {
      const DispersionEdge& ed = G.edges[ei];
      const Vec3i k = tile + ed.tile;
      const double g2 = g + ed.cost;
      if (!better(ed.to, k, g2)) continue;
      // Cheap pre-filter: an edge ending outside the map or in an occupied voxel.
      const Vec3 end = G.vertices[ed.to].s.pos + tileOrigin(k);
      if (map.pointCollides(end)) {
        ++end_collisions;
        continue;
      }
      relax(e.id, ed.to, k, g2, ei, -1);
    }
  }
  return failWith(Status::kNoSolution, "graph exhausted without reaching the goal");
  };  // search

  // The graph alone first (it is faster where it reaches); route nodes only when it is
  // exhausted (the thin free shells of obstacle maps). Route nodes move in z: 3-D graphs only
  // (a 2-D graph plans at the start height).
  R first = search(false);
  if (first.ok() || first.status != Status::kNoSolution || P.route_hops <= 0 || dim != 3)
    return first;
  if (!route.built() &&
      !route.build(map, goal, tol, stop, P.route_budget_share * stop.remaining())) {
    if (!stop.shouldStop()) return first;  // past the route's share: the graph's answer
    return stop.cancelled() ? R::failure(Status::kCancelled, "dispersion: cancelled")
                            : R::failure(Status::kTimeout, "dispersion: deadline reached");
  }
  R second = search(true);
  second.stats["route_fallback"] = 1.0;
  second.stats["graph_only_expansions"] = first.stats["expansions"];
  second.stats["time"] = watch.seconds();
  return second;
}

QP_REGISTER(frontEndRegistry(), "dispersion", DispersionFrontEnd);

}  // namespace quadplan
