// Dispersion-minimizing motion primitives ("dispersion", after Jarin-Lipschitz et al., ICRA
// 2021): an offline graph of states and minimum-cost connections that tiles space, searched
// online with A*.
//
// Offline (buildDispersionGraph):
//  * Metric: cost(x -> y) = min over durations T of the duration grid of
//    integral |jerk|^2 + rho T for the quintic connecting the full states (p, v, a), among the
//    T whose quintic keeps |v| <= v_max and |a| <= a_max (sampled); +inf if none. Asymmetric.
//  * States: `samples` states drawn from a seeded RNG: position uniform in the tile
//    [0, tile_size)^d, velocity uniform in the ball |v| <= v_max, acceleration in |a| <= a_max
//    (d = 2: x, y only, z components 0 — a graph at fixed height; d = 3: full 9-D state).
//  * Tiling: a graph vertex at p stands for all its copies p + k tile_size, k in Z^d, so the
//    graph repeats over any map. The distance of a sample x to the graph is the min over
//    vertices y and tiles k in {-1, 0, 1}^d of cost(y + k -> x).
//  * Greedy dispersion minimisation (farthest-point, Gonzalez): the first vertex is the rest
//    state at the tile origin; then repeatedly the sample farthest from the graph becomes a
//    vertex, until `vertices` vertices. Samples at infinite distance (no vertex copy connects
//    to them within the limits, e.g. fast states accelerating outwards) are never chosen and
//    are counted as unreachable_samples. The claimed dispersion is the max over the other
//    samples of the distance to the final graph.
//  * Edges: from every vertex i to every copy j + k (|k_a| <= edge_tiles, not i itself), the
//    `max_edges` cheapest finite connections.
//
// File format (text YAML, version 1; saveDispersionGraph / loadDispersionGraph):
//   format: quadplan-dispersion-graph
//   version: 1
//   dimension: 2 | 3
//   tile_size, rho, v_max, a_max: numbers the graph was built with
//   build: { ...DispersionBuildParams... }   (for the record)
//   dispersion: claimed dispersion (cost units); unreachable_samples: count
//   vertices: list of [px, py, pz, vx, vy, vz, ax, ay, az] (position relative to the tile origin)
//   edges: list of [from, to, kx, ky, kz, duration, cost]   (to lies in tile k relative to from)
// Numbers are written with 17 significant digits (exact round trip). A file of another format or
// version is refused with a message naming it.
//
// Online (DispersionFrontEnd): the graph is loaded (or built) in configure(), never in plan();
// a default-constructed instance loads the default graph_file on its first plan. Nodes are
// (vertex, tile); tiles are anchored at the map origin
// (d = 2: at the start height). The start connects to the `start_edges` cheapest collision-free
// vertex copies around it (same metric); edges are checked along the curve (checkSegment) on the
// inflated map and Problem::limits; heuristic rho * minimum time (admissible); the goal is
// reached as in "mpl" (heuristic with the coarse geodesic guide as there; rest within tolerance, or a terminal quintic to rest). Output: timed
// Path every output_dt (sampleSegments).
//
// Stats: "time", "expansions", "edges_checked", "collision_checks", "graph_vertices",
// "graph_edges", "graph_load_time" [s] (configure()'s load / build), "cost", "duration" [s].
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "quadplan/frontend/frontend.h"
#include "quadplan/frontend/primitives.h"

namespace quadplan {

struct DispersionBuildParams {
  int64_t dimension = 3;  // 2 (x, y at fixed height) or 3
  double tile_size = 1.0;  // [m] lattice period
  int64_t vertices = 16;   // graph vertices per tile
  int64_t samples = 200;   // sampled states for the dispersion
  int64_t edge_tiles = 1;  // edges reach this many tiles per axis
  int64_t max_edges = 40;  // cheapest connections kept per vertex
  double v_max = 3.0;      // [m/s] speed bound of states and connections
  double a_max = 2.0;      // [m/s^2] acceleration bound of states and connections
  double rho = 300.0;      // [1/s] cost = integral |jerk|^2 + rho T
  double t_min = 0.2;      // [s] shortest connection duration
  double t_max = 4.0;      // [s] longest connection duration
  int64_t t_steps = 16;    // durations on a geometric grid from t_min to t_max
  int64_t limit_samples = 16;  // points per connection for the v/a check while building
  uint64_t seed = 1;           // sampling seed

  template <class V>
  void visit(V& v) {
    v("dimension", dimension, "", "2 (planar at fixed height) or 3", ParamRange::between(2, 3));
    v("tile_size", tile_size, "m", "lattice period of the repeating graph",
      ParamRange::between(0.1, 10));
    v("vertices", vertices, "", "vertices per tile", ParamRange::between(1, 2000));
    v("samples", samples, "", "sampled states for the dispersion", ParamRange::between(1, 1e6));
    v("edge_tiles", edge_tiles, "", "edge reach in tiles per axis", ParamRange::between(1, 4));
    v("max_edges", max_edges, "", "cheapest connections kept per vertex",
      ParamRange::between(1, 10000));
    v("v_max", v_max, "m/s", "speed bound of states and connections", ParamRange::greaterThan(0));
    v("a_max", a_max, "m/s^2", "acceleration bound", ParamRange::greaterThan(0));
    v("rho", rho, "1/s", "time weight of the cost", ParamRange::atLeast(0));
    v("t_min", t_min, "s", "shortest connection", ParamRange::greaterThan(0));
    v("t_max", t_max, "s", "longest connection", ParamRange::greaterThan(0));
    v("t_steps", t_steps, "", "durations tried per connection", ParamRange::between(1, 1000));
    v("limit_samples", limit_samples, "", "v/a check points per connection while building",
      ParamRange::between(2, 1000));
    v("seed", seed, "", "sampling seed");
  }
  std::string validate() const;
};

struct DispersionVertex {
  State s;  // position relative to the tile origin, velocity, acceleration
};

struct DispersionEdge {
  int from = 0, to = 0;
  Vec3i tile = Vec3i::Zero();  // `to` lies in tile `from`'s tile + this
  double duration = 0.0;       // [s]
  double cost = 0.0;           // integral |jerk|^2 + rho T
};

struct DispersionGraph {
  static constexpr int kVersion = 1;
  DispersionBuildParams build;  // dimension, tile_size, rho, limits are read from here
  double dispersion = 0.0;      // claimed (max over reached samples of the min cost from the graph)
  int64_t unreachable_samples = 0;  // samples no vertex copy connects to (excluded)
  std::vector<DispersionVertex> vertices;
  std::vector<DispersionEdge> edges;
  // Per vertex, the indices of its outgoing edges (filled by index()).
  std::vector<std::vector<int>> out;
  void index();
  // The connection of an edge with `from`'s tile at the origin.
  PolySegment edgeSegment(const DispersionEdge& e) const;
};

// The sampled states of a build (deterministic in params.seed); exposed so tests can recompute
// the dispersion independently.
std::vector<State> dispersionSamples(const DispersionBuildParams& params);

// cost(from -> to) of the metric above; +inf if no duration of the grid is feasible.
// `duration` (optional) receives the minimising T.
double dispersionCost(const State& from, const State& to, const DispersionBuildParams& params,
                      double* duration = nullptr);

Result<DispersionGraph> buildDispersionGraph(const DispersionBuildParams& params,
                                             const StopCondition& stop = StopCondition());

Result<bool> saveDispersionGraph(const DispersionGraph& graph, const std::string& path);
Result<DispersionGraph> loadDispersionGraph(const std::string& path);
// Same on text (the file contents); `what` names the source in messages.
std::string dispersionGraphToText(const DispersionGraph& graph);
Result<DispersionGraph> dispersionGraphFromText(const std::string& text, const std::string& what);

// Where a graph file named by a relative path is looked for, in order: $QUADPLAN_DATA_DIR,
// the working directory, the source tree's maps/ (compiled in, devel builds) and the installed
// share/quadplan/maps/. An absolute path is used as is. Returns the first existing file, or ""
// with `tried` (optional) listing the candidates.
std::string findDataFile(const std::string& name, std::vector<std::string>* tried = nullptr);

struct DispersionParams {
  // A file of `quadplan_cli dispersion-build`, loaded (and checked) by configure(); relative
  // names are resolved by findDataFile. maps/dispersion_3d.yaml and dispersion_2d.yaml ship.
  std::string graph_file = "dispersion_3d.yaml";
  // true: ignore graph_file and build `build` in memory in configure() (offline, never inside a
  // plan's budget; cached per process).
  bool build_in_memory = false;
  DispersionBuildParams build;
  int64_t start_edges = 16;       // collision-free connections tried from the start
  int64_t max_expansions = 20000;  // graph nodes expanded before giving up
  // >= 1 inflates the heuristic (weighted A*: cost <= w x optimal); 5 as mpl.
  double heuristic_weight = 5.0;
  double check_spacing = 1.0;      // [voxels] sample spacing along edges (chords exact)
  double output_dt = 0.1;          // [s] output sample spacing
  double goal_reach = 2.0;         // [m] terminal manoeuvre from within tolerance + this
  std::vector<double> stop_durations = {0.5, 1.0, 1.5, 2.0, 3.0, 4.0};  // [s]
  int64_t guide_cells = 4;  // voxels per coarse geodesic-heuristic cell (as mpl), 0 = off
  bool route_heuristic = false;  // also bound the heuristic by the exact voxel route (as mpl)
  // [1] the exact voxel route's search may take this share of the remaining budget (it is one
  // pass over the map; at 5 cm voxels it took the whole 0.2 s); past it, no route.
  double route_budget_share = 0.25;
  // Route nodes: the 1 m tiled graph has almost no vertex copies in the 0.1-0.3 m free shells
  // of obstacle maps. Rest states at voxels of the exact voxel route (geodesic_guide.h) join
  // the search: from the start, from every expanded graph node and from every route node, a
  // quintic to rest at the farthest of the next route_hops route voxels visible in a straight
  // line (rest to rest: a straight motion, so the passage's own voxels carry it); a route node
  // connects back to the route_graph_edges cheapest free vertex copies of its tile. Same
  // metric (jerk + rho T), same exact checks; A* prefers the graph where it reaches.
  int64_t route_hops = 20;         // [voxels] 0 = off
  int64_t route_graph_edges = 4;   // graph connections tried from a route node

  template <class V>
  void visit(V& v) {
    v("graph_file", graph_file, "",
      "graph file (relative: $QUADPLAN_DATA_DIR, cwd, maps/, share/quadplan/maps)");
    v("build_in_memory", build_in_memory, "",
      "build `build` in configure() instead of reading graph_file (offline, cached)");
    v("build", build, "", "graph built when build_in_memory is true");
    v("start_edges", start_edges, "", "collision-free connections from the start",
      ParamRange::between(1, 10000));
    v("max_expansions", max_expansions, "", "expansion limit", ParamRange::between(1, 1e9));
    v("heuristic_weight", heuristic_weight, "", "heuristic inflation (1 = admissible A*)",
      ParamRange::between(1, 100));
    v("check_spacing", check_spacing, "voxels", "collision/limit sample spacing along edges",
      ParamRange::between(0.05, 1));
    v("output_dt", output_dt, "s", "time between output samples",
      ParamRange::between(0, 10).exclusiveMin());
    v("goal_reach", goal_reach, "m", "terminal manoeuvre from within goal_tolerance + this",
      ParamRange::atLeast(0));
    v("stop_durations", stop_durations, "s", "terminal manoeuvre durations, tried in order",
      ParamRange::greaterThan(0));
    v("guide_cells", guide_cells, "voxels",
      "cell size of the coarse geodesic heuristic (0 = Euclidean minimum time only)",
      ParamRange::between(0, 64));
    v("route_heuristic", route_heuristic, "",
      "also bound the heuristic by the exact voxel route to the goal (drops cut-off states)");
    v("route_budget_share", route_budget_share, "",
      "share of the remaining front-end budget the exact voxel route search may take; if it "
      "does not finish (fine grids), the planner goes on without the route",
      ParamRange::between(0, 1));
    v("route_hops", route_hops, "voxels",
      "route nodes: rest states up to this many route voxels ahead (0 = graph only)",
      ParamRange::between(0, 1000));
    v("route_graph_edges", route_graph_edges, "",
      "graph connections tried from a route node", ParamRange::between(0, 10000));
  }
  std::string validate() const;
};

class DispersionFrontEnd : public FrontEnd {
 public:
  std::string name() const override { return "dispersion"; }
  std::string configure(const std::string& yaml) override;
  std::string paramsYaml() const override;
  std::vector<ParamInfo> paramInfo() const override;
  Result<Path> plan(const Problem& problem, const StopCondition& stop) override;

  const DispersionParams& params() const { return params_; }
  // As configure(): loads or builds the graph; "" or the error (the old state is kept).
  std::string setParams(const DispersionParams& p);
  // The graph in use (after a successful configure / setParams) and where it came from.
  const std::shared_ptr<const DispersionGraph>& graph() const { return graph_; }
  const std::string& graphSource() const { return graph_source_; }

 private:
  DispersionParams params_;
  std::shared_ptr<const DispersionGraph> graph_;
  std::string graph_source_;  // resolved file path or "memory"
  double graph_load_time_ = 0.0;  // [s] of the last load / build
};

}  // namespace quadplan
