// The two-stage planning pipeline as library functions: map preparation, front-end, time
// parametrisation, corridor, back-end, independent check, optional flight. The CLI (`plan`),
// the batch benchmark and the ROS nodes all call these same functions, so the node graph and
// the in-process runner give the same results on the same seeds.
#pragma once

#include <algorithm>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "quadplan/backend/backend.h"
#include "quadplan/corridor/corridor_generator.h"
#include "quadplan/control/so3_controller.h"
#include "quadplan/dynamics/vehicle_model.h"
#include "quadplan/eval/flight.h"
#include "quadplan/check/trajectory_check.h"
#include "quadplan/frontend/frontend.h"
#include "quadplan/frontend/time_parametrization.h"
#include "quadplan/map/voxel_grid.h"
#include "quadplan/verify/verify.h"

namespace quadplan {

struct PipelineParams {
  GridSpec grid;                  // planning map box and voxel size (0.1 m)
  double inflation = kDefaultInflation;           // [m] margin added to the vehicle radius
  double goal_tolerance = kDefaultGoalTolerance;  // [m] goal region (verify and flight)
  // [m] the front-ends aim for the region shrunk by this much (goal_tolerance - goal_margin,
  // at least 0): a back-end's terminal tolerance (ALTRO's 2 cm box) and the flight's tracking
  // error must not carry the end of a path that reached the region's edge out of it.
  double goal_margin = 0.05;
  double frontend_timeout = 0.2;  // [s]
  // Clock of the front-end budget: "cpu" (CPU time of the planning thread: independent of
  // machine load) or "wall".
  std::string budget_clock = "cpu";
  double corridor_timeout = 1.0;  // [s]
  double backend_timeout = 5.0;   // [s]
  DynamicLimits limits;           // v_max 3 m/s, a_max 2 m/s^2
  std::string corridor = "ellipsoid";  // corridor generator name

  template <class V>
  void visit(V& v) {
    v("grid", grid, "", "planning voxel grid (box and resolution)");
    v("inflation", inflation, "m", "extra obstacle inflation beyond the robot radius");
    v("goal_tolerance", goal_tolerance, "m",
      "goal region radius: the trajectory's end (verify) and the flight must end inside it");
    v("goal_margin", goal_margin, "m",
      "front-ends aim for the goal region shrunk by this (goal_tolerance - goal_margin, >= 0)");
    v("frontend_timeout", frontend_timeout, "s", "front-end budget");
    v("budget_clock", budget_clock, "",
      "clock of the front-end budget: cpu (planning thread CPU time) or wall");
    v("corridor_timeout", corridor_timeout, "s", "corridor budget");
    v("backend_timeout", backend_timeout, "s", "back-end budget");
    v("limits", limits, "", "dynamic limits");
    v("corridor", corridor, "", "corridor generator name");
  }
  std::string validate() const;
  // [m] the goal region the front-ends are given (Problem::goal_tolerance).
  double frontEndGoalTolerance() const { return std::max(0.0, goal_tolerance - goal_margin); }
};

// Everything configurable for an episode, read from one YAML document whose top-level keys
// are `pipeline`, `time_parametrization`, `check`, `limits` (vehicle limits of the check and
// of verify: thrust, body rate, tilt; the speed limit is pipeline.limits.v_max, stated once),
// `verify` (sampling of the independent validation), `vehicle`, `tracker`, `flight` and one
// section per
// planner name (e.g. `jps`, `rrt_star`, `ellipsoid`, `gcopter`) handed to its configure().
struct PipelineConfig {
  PipelineParams pipeline;
  TimeParamParams time_param;
  TrajectoryCheckParams check;
  TrajectoryLimits limits;  // limits.v_max always equals pipeline.limits.v_max
  VerifyParams verify;
  VehicleModel vehicle;
  TrackerParams tracker;
  FlightOptions flight;
  std::map<std::string, std::string> planner_yaml;  // name -> YAML text of its section

  // Parses the document (empty = defaults). Unknown top-level keys that are not planner names
  // are errors.
  static Result<PipelineConfig> fromYaml(const std::string& yaml_text);
  static Result<PipelineConfig> fromFile(const std::string& path);
  std::string plannerYaml(const std::string& name) const;
};

// The floor of the map box (z = grid origin z) is the ground, an obstacle in every grid
// below; the box's sides and top bound the centre only.
struct PlanningMap {
  std::shared_ptr<const VoxelGrid> raw;       // occupancy of the points at grid resolution
  // raw and floor inflated by vehicle radius + inflation (voxel-centre distances): planning.
  std::shared_ptr<const VoxelGrid> inflated;
  // What "collision-free" means for the vehicle sphere, conservatively: a voxel is occupied
  // iff a point in it can come closer than the vehicle radius to a point of an occupied raw voxel
  // or to the floor (VoxelGrid::clearanceGrid), so a free voxel keeps robot_radius from every
  // raw point whatever the inflation and resolution. The back-ends' post-checks and the check
  // stage use it; the extra `inflation` margin is for planning.
  std::shared_ptr<const VoxelGrid> collision;
  // The raw points themselves (kd-tree) for the independent verify stage.
  std::shared_ptr<const RawPointIndex> points;
  InsertStats insert_stats;
  // Wall time [s] of each preparation step, so users see where time goes before the stages.
  struct PrepTimes {
    double voxelise = 0.0;        // points -> raw occupancy
    double distance_field = 0.0;  // truncated EDT + inflation + floor (planning grid)
    double collision_grid = 0.0;  // clearance grid of the vehicle sphere
    double point_index = 0.0;     // kd-tree over the raw points (verify stage)
    double total() const { return voxelise + distance_field + collision_grid + point_index; }
  } prep_times;
};
// Grids for the vehicle sphere of `radius` [m] (VehicleModel::radius).
Result<PlanningMap> buildPlanningMap(const std::vector<Vec3>& points, const PipelineParams& p,
                                     double radius);

// Stage outcome for records: status, wall time, message, statistics.
struct StageRecord {
  Status status = Status::kInternalError;
  double time = 0.0;  // [s]
  std::string message;
  std::map<std::string, double> stats;
};
template <class T>
StageRecord toRecord(const Result<T>& r, double time) {
  return {r.status, time, r.message, r.stats};
}

// Front-end by name + time parametrisation of geometric paths (a kinodynamic front-end's own
// timing is kept). The timed path's first knot carries the start state and its last the goal
// velocity/acceleration: the later stages read the boundary states from it.
// The front-end's Problem of an episode: the planning map's inflated grid, the dynamic limits
// and the goal region shrunk by pipeline.goal_margin; runFrontEndStage plans it, and the
// benches that call a front-end directly build theirs here too.
Problem frontEndProblem(const PlanningMap& map, const State& start, const State& goal,
                        uint64_t seed, const PipelineConfig& cfg);
Result<Path> runFrontEndStage(FrontEnd& frontend, const PlanningMap& map, const State& start,
                              const State& goal, uint64_t seed, const PipelineConfig& cfg);
Result<Corridor> runCorridorStage(CorridorGenerator& gen, const Path& timed_path,
                                  const PlanningMap& map, const PipelineConfig& cfg);
// backend == nullptr ("none"): the timed reference itself becomes the trajectory.
// The back-end starts at the path's first knot and ends at its last position with the
// requested `goal_velocity` (default: at rest) and zero acceleration, whatever velocity a
// kinodynamic front-end arrived with: its reference may reach the goal region at speed.
Result<Trajectory> runBackEndStage(BackEnd* backend, const Path& timed_path,
                                   const Corridor& corridor, const PlanningMap& map,
                                   const PipelineConfig& cfg,
                                   const Vec3& goal_velocity = Vec3::Zero());
// Independent check on the collision map (not the corridor: every back-end is judged the
// same way) against the vehicle limits, the path's end points and the requested goal velocity.
TrajectoryCheckReport runValidationStage(const Trajectory& traj, const Path& timed_path,
                                         const PlanningMap& map, const PipelineConfig& cfg,
                                         const Vec3& goal_velocity = Vec3::Zero());
// Independent verdict (module verify): clearance from the raw points and the floor, bounds
// and limits, computed without the check's code, and with a requested `goal` the end inside
// its region (pipeline.goal_tolerance) at the requested `goal_velocity` or at rest
// (check.endpoint_vel_tol).
VerifyReport runVerifyStage(const Trajectory& traj, const PlanningMap& map,
                            const PipelineConfig& cfg, const Vec3* goal = nullptr,
                            const Vec3& goal_velocity = Vec3::Zero());

struct EpisodeRequest {
  State start;  // position, velocity, acceleration (zero: at rest); t ignored
  State goal;
  std::string frontend;
  std::string backend;  // "none" for the timed reference
  uint64_t seed = 0;
  bool fly = false;
};

// Status: "success" only if the check (stage `validation`) and verify both pass and, when
// flown, the flight neither crashed nor missed the goal; else the first failure in the order
// frontend, corridor, backend, validation, verify, flight ("flight:crashed",
// "flight:goal_not_reached", "flight:<status>" when the flight could not run).
struct EpisodeResult {
  std::string status;        // "success" or "<stage>:<status>"
  std::string failed_stage;  // "" on success
  // frontend, corridor, backend, validation, verify, flight
  std::map<std::string, StageRecord> stages;
  Path path;                 // timed front-end path
  Corridor corridor;
  Trajectory trajectory;
  std::optional<TrajectoryCheckReport> check;
  std::optional<VerifyReport> verify;  // run whenever there is a trajectory
  // check and verify both ran and gave different verdicts
  bool verdicts_disagree() const { return check && verify && check->ok != verify->ok; }
  std::optional<FlightResult> flight;
  double distance_to_goal = -1.0;  // [m] trajectory end (or path end) to the requested goal
  // Planner name -> paramsYaml() after configure(): the parameters that actually ran.
  std::map<std::string, std::string> applied_params;
  bool success() const { return status == "success"; }
};

// Runs one episode; unknown planner names give status "<stage>:unknown_name".
EpisodeResult runEpisode(const PlanningMap& map, const EpisodeRequest& req,
                         const PipelineConfig& cfg);

// Names for the CLI's `list` and the sweeps: registries plus "none" for back-ends.
std::vector<std::string> backEndNames();

}  // namespace quadplan
