// quadplan_cli: the ROS-free command line behind scripts/quadplan generate|ecs|plan|bench.
#include <cstring>
#include <string>

#include "common.h"

namespace {
const char* kUsage =
    "usage: quadplan_cli <command> [options]\n"
    "  generate maze|obstacles|real [--seed N] [--p P] [--cloud FILE] [--config YAML]\n"
    "           --out FILE.pcd [--json]\n"
    "  ecs CLOUD [--origin x,y,z --size sx,sy,sz] [--resolution 0.1] [--robot-radius 0.2]\n"
    "           [--json]\n"
    "  plan --map FILE --start x,y,z --goal x,y,z --frontend NAME [--backend NAME|none]\n"
    "       [--origin x,y,z --size sx,sy,sz] [--seed N] [--config YAML] [--fly]\n"
    "       [--samples-dt 0.01] [--json]\n"
    "  plan-batch --map FILE --start x,y,z --goal x,y,z --episodes FILE.json [--fly] ...\n"
    "                         episodes on one map in one process, one plan --json line each\n"
    "  list [--json]          registered front-ends, back-ends, corridors, map types;\n"
    "                         --json adds the parameter schema of every section\n"
    "  config [--config YAML] [--defaults] [--json]   the effective pipeline parameters\n"
    "  dispersion-build --out FILE.yaml [--dimension 2|3] [--vertices N] [--samples N]\n"
    "           [--seed N] [--config YAML] [--json]   offline graph of the dispersion planner\n"
    "Every command takes --help. Defaults: config/pipeline.yaml (plan), config/mapgen.yaml\n"
    "(generate); --config files are merged over them.\n";
}

int main(int argc, char** argv) {
  using namespace quadplan::cli;
  if (argc < 2 || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? kExitBadInput : kExitOk;
  }
  const std::string cmd = argv[1];
  if (cmd == "generate") return cmdGenerate(argc - 2, argv + 2);
  if (cmd == "ecs") return cmdEcs(argc - 2, argv + 2);
  if (cmd == "plan") return cmdPlan(argc - 2, argv + 2);
  if (cmd == "plan-batch") return cmdPlanBatch(argc - 2, argv + 2);
  if (cmd == "list") return cmdList(argc - 2, argv + 2);
  if (cmd == "config") return cmdConfig(argc - 2, argv + 2);
  if (cmd == "dispersion-build") return cmdDispersionBuild(argc - 2, argv + 2);
  return fail("unknown command '" + cmd + "'\n" + kUsage);
}
