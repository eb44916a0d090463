#include <cstdio>
#include <vector>

#include "args.h"
#include "common.h"
#include "config_files.h"
#include "quadplan/core/atomic_file.h"
#include "quadplan/eval/map_feasibility.h"
#include "quadplan/core/yaml_params.h"
#include "quadplan/map/cloud_io.h"
#include "quadplan/mapgen/mapgen.h"

namespace quadplan {
namespace cli {

int cmdGenerate(int argc, char** argv) {
  std::string types;
  for (const auto& t : mapTypes()) types += (types.empty() ? "" : "|") + t;
  Args args("generate", "Generate a benchmark map (point cloud) with its start and goal. "
                        "Parameters: config/mapgen.yaml with --config merged over it.");
  args.positional("TYPE", "map type: " + types);
  args.option("out", "FILE.pcd", "output cloud", true);
  args.option("seed", "N", "map seed");
  args.option("p", "P", "maze wall-deletion probability (overrides maze.p)");
  args.option("cloud", "FILE", "source cloud of a real map (overrides real.cloud)");
  args.option("config", "YAML", "sections merged over config/mapgen.yaml");
  args.flag("json", "print one JSON object");
  if (int rc = args.parse(argc, argv); rc >= 0) return rc;
  std::string err;
  const std::string type = args.positional()[0];
  const auto out = args.get("out");

  MapGenParams params;
  {
    std::string text;
    if (!loadLayeredConfig("mapgen.yaml", args.get("config").value_or(""), &text, &err))
      return fail(err);
    std::string rerr;
    if (!readYaml(YAML::Load(text), &params, &rerr))
      return fail("generate: " + (args.get("config") ? *args.get("config") + ": " : "") + rerr);
  }
  uint64_t seed = 0;
  if (!args.getUint64("seed", &seed, &err) || !args.getDouble("p", &params.maze.p, &err))
    return fail(err);
  if (auto c = args.get("cloud")) params.real.cloud = *c;
  err = params.validate();
  if (!err.empty()) return fail("generate: " + err);

  std::vector<Vec3> cloud;
  const std::vector<Vec3>* cloud_ptr = nullptr;
  if (type == "real") {
    if (params.real.cloud.empty()) return fail("generate real: --cloud FILE is required");
    // Same inode, not same spelling: "./s.pcd", a symlink or a hard link would also overwrite
    // the source cloud.
    if (sameFile(params.real.cloud, *out))
      return fail("generate real: --out '" + *out + "' is the input cloud '" +
                  params.real.cloud + "'; write the map to another file");
    auto loaded = loadCloud(params.real.cloud);
    if (!loaded.ok()) return fail(loaded.message);
    cloud = std::move(loaded.value);
    cloud_ptr = &cloud;
  }
  auto map = generateMap(type, seed, params, cloud_ptr, productMapGenHooks(params));
  if (!map.ok())
    return fail("generate " + type + ": " + map.message,
                map.status == Status::kUnknownName || map.status == Status::kInvalidInput
                    ? kExitBadInput
                    : kExitFailed);
  const GeneratedMap& m = map.value;
  auto saved = saveCloud(*out, m.points);
  if (!saved.ok()) return fail(saved.message);

  EcsParams ep;
  ep.grid = m.box;
  auto ecs = computeEcs(m.points, ep);
  if (!ecs.ok()) return fail("generate: ECS failed: " + ecs.message, kExitFailed);

  if (args.flag("json")) {
    Json j;
    j["type"] = m.type;
    j["seed"] = m.seed;
    j["out"] = *out;
    j["points"] = m.points.size();
    j["start"] = toJson(m.start.pos);
    j["goal"] = toJson(m.goal.pos);
    j["attempts"] = m.attempts;
    j["ecs"] = toJson(ecs.value, ep);
    Json info = Json::object();
    for (const auto& kv : m.info) info[kv.first] = kv.second;
    j["info"] = info;
    try {
      j["parameters"] = Json::parse(yamlToJsonText(m.params_yaml));
    } catch (const std::exception&) {
      j["parameters"] = m.params_yaml;
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s seed %llu: %zu points -> %s\n", m.type.c_str(),
                static_cast<unsigned long long>(m.seed), m.points.size(), out->c_str());
    std::printf("start %.2f,%.2f,%.2f goal %.2f,%.2f,%.2f\n", m.start.pos.x(), m.start.pos.y(),
                m.start.pos.z(), m.goal.pos.x(), m.goal.pos.y(), m.goal.pos.z());
    std::printf("ECS density %.5f clutter %.5f structure %.5f\n", ecs.value.density,
                ecs.value.clutter, ecs.value.structure);
  }
  return kExitOk;
}

}  // namespace cli
}  // namespace quadplan
