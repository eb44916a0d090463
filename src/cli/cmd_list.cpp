// `list`: registered planners, map types and the parameter schema. `config`: the effective
// pipeline configuration as commented YAML (config/pipeline.yaml is its output for defaults).
#include <cstdio>

#include "args.h"
#include "common.h"
#include "pipeline_config.h"
#include "quadplan/mapgen/mapgen.h"
#include "schema.h"

namespace quadplan {
namespace cli {

int cmdList(int argc, char** argv) {
  Args args("list",
            "Registered front-ends, back-ends, corridor generators and map types; with --json "
            "also the parameter schema of every --config section (key \"schema\").");
  args.flag("json", "print JSON, including the schema");
  if (int rc = args.parse(argc, argv); rc >= 0) return rc;
  Json j;
  j["frontends"] = frontEndRegistry().names();
  j["backends"] = backEndNames();
  j["corridors"] = corridorRegistry().names();
  j["map_types"] = mapTypes();
  if (args.flag("json")) {
    j["schema"] = pipelineSchema();
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (const auto& kv : j.items()) {
      std::printf("%s:", kv.key().c_str());
      for (const auto& n : kv.value()) std::printf(" %s", n.get<std::string>().c_str());
      std::printf("\n");
    }
  }
  return kExitOk;
}

int cmdConfig(int argc, char** argv) {
  Args args("config",
            "Print the effective pipeline configuration (config/pipeline.yaml with --config "
            "merged over it, validated) as commented YAML, or as JSON.");
  args.option("config", "YAML", "sections merged over config/pipeline.yaml");
  args.flag("defaults", "the struct defaults, ignoring config/pipeline.yaml (regenerates it)");
  args.flag("json", "print JSON (what plan --json records under \"parameters\")");
  if (int rc = args.parse(argc, argv); rc >= 0) return rc;
  PipelineConfig cfg;
  std::string err;
  if (!args.flag("defaults") && !loadPipelineConfig(args.get("config").value_or(""), &cfg, &err))
    return fail(err);
  if (args.flag("json"))
    std::printf("%s\n", effectiveConfigJson(cfg).dump(2).c_str());
  else
    std::fputs(effectiveConfigYaml(cfg).c_str(), stdout);
  return kExitOk;
}

}  // namespace cli
}  // namespace quadplan
