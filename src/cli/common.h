// Helpers shared by the quadplan_cli subcommands: JSON conversion and error exits.
#pragma once

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "quadplan/core/result.h"
#include "quadplan/core/types.h"
#include "quadplan/ecs/ecs.h"

namespace quadplan {
namespace cli {

using Json = nlohmann::ordered_json;

// Exit codes: 0 success, 1 the operation ran and failed (e.g. no path), 2 bad input/usage.
constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

inline int fail(const std::string& msg, int code = kExitBadInput) {
  std::fprintf(stderr, "quadplan: error: %s\n", msg.c_str());
  return code;
}

inline Json toJson(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

// JSON has no infinity: an undefined clutter (no free voxel) is written as null.
inline Json finiteOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

inline Json toJson(const Ecs& e, const EcsParams& p) {
  Json j;
  j["density"] = e.density;
  j["clutter"] = finiteOrNull(e.clutter);
  j["structure"] = e.structure;
  j["occupied"] = e.occupied;
  j["voxels"] = e.voxels;
  j["max_free_distance"] = finiteOrNull(e.max_free_distance);
  j["resolution"] = p.grid.resolution;
  j["robot_radius"] = p.robot_radius;
  j["origin"] = toJson(p.grid.origin);
  j["size"] = toJson(p.grid.size);
  return j;
}

int cmdGenerate(int argc, char** argv);
int cmdEcs(int argc, char** argv);
int cmdPlan(int argc, char** argv);
int cmdPlanBatch(int argc, char** argv);
int cmdList(int argc, char** argv);
int cmdConfig(int argc, char** argv);
int cmdBench(int argc, char** argv);
int cmdDispersionBuild(int argc, char** argv);

}  // namespace cli
}  // namespace quadplan

namespace quadplan {
namespace cli {
// Converts a YAML document (as written by toYaml) to JSON text, for embedding parameters.
std::string yamlToJsonText(const std::string& yaml);
}  // namespace cli
}  // namespace quadplan
