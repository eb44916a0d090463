// `plan`'s configuration: config/pipeline.yaml with --config merged over it, every section
// validated (planner sections too, by configuring each registered planner) before a run.
#pragma once

#include <map>
#include <string>

#include "common.h"
#include "quadplan/eval/pipeline.h"

namespace quadplan {
namespace cli {

// Returns false with a one-line *error (bad file, unknown key, value out of range).
bool loadPipelineConfig(const std::string& user_path, PipelineConfig* cfg, std::string* error);

// Effective values as nested JSON: the fixed sections from `cfg`; with `applied` (name -> YAML
// read back from each planner that ran) those planners only, else every registered planner
// configured with cfg's section.
Json effectiveConfigJson(const PipelineConfig& cfg,
                         const std::map<std::string, std::string>& applied = {});

// The same as commented YAML (`quadplan config`): config/pipeline.yaml is this output for the
// defaults.
std::string effectiveConfigYaml(const PipelineConfig& cfg);

}  // namespace cli
}  // namespace quadplan
