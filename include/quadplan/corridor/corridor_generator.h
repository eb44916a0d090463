// Safe-flight-corridor interface: a path on the inflated map -> ordered overlapping polytopes.
#pragma once

#include <memory>
#include <string>

#include "quadplan/core/params.h"
#include "quadplan/core/registry.h"
#include "quadplan/core/result.h"
#include "quadplan/core/stop_condition.h"
#include "quadplan/core/types.h"
#include "quadplan/map/voxel_grid.h"

namespace quadplan {

class CorridorGenerator {
 public:
  virtual ~CorridorGenerator() = default;
  virtual std::string name() const = 0;
  virtual std::string configure(const std::string& yaml) = 0;
  // The parameters in effect (after configure()): a YAML mapping of the params struct, read
  // back for the run record, and their schema (type, unit, range, current value).
  virtual std::string paramsYaml() const = 0;
  virtual std::vector<ParamInfo> paramInfo() const = 0;
  // `map` is the inflated map. If the path is timed, Corridor::time_windows is filled.
  virtual Result<Corridor> generate(const Path& path, const VoxelGrid& map,
                                    const StopCondition& stop) = 0;
};

Registry<CorridorGenerator>& corridorRegistry();

}  // namespace quadplan
