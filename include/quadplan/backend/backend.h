// Back-end interface: corridor + timed reference -> a dynamically feasible trajectory.
// Implementations register by name in backEndRegistry() (gcopter; later altro).
#pragma once

#include <memory>
#include <string>

#include "quadplan/core/registry.h"
#include "quadplan/core/result.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/core/types.h"
#include "quadplan/dynamics/vehicle_model.h"
#include "quadplan/core/limits.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

struct BackEndInput {
  State start;
  State goal;
  Path reference;  // front-end path, timed (positions, velocities, accelerations, times)
  Corridor corridor;
  DynamicLimits limits;
  VehicleModel vehicle;  // mass, drag and thrust range the trajectory must respect
  // Collision map (raw occupancy inflated by the robot radius) for the post-check; the corridor
  // was built on the planning map (inflated by radius + safety margin).
  std::shared_ptr<const VoxelGrid> map;
};

class BackEnd {
 public:
  virtual ~BackEnd() = default;
  virtual std::string name() const = 0;
  virtual std::string configure(const std::string& yaml) = 0;
  // The parameters in effect (after configure()): a YAML mapping of the params struct, read
  // back for the run record, and their schema (type, unit, range, current value).
  virtual std::string paramsYaml() const = 0;
  virtual std::vector<ParamInfo> paramInfo() const = 0;
  // Success only if the result passed the back-end's own post-check; stats include
  // "time" [s], "iterations".
  virtual Result<Trajectory> optimize(const BackEndInput& input, const StopCondition& stop) = 0;
};

Registry<BackEnd>& backEndRegistry();

}  // namespace quadplan
