// Parameter schema of every `plan --config` section, from the structs' visit(): what
// `list --json` exports under "schema" and what the Python sweep/tune validation reads.
#pragma once

#include <string>
#include <vector>

#include "common.h"
#include "quadplan/core/params.h"

namespace quadplan {
namespace cli {

// {"<key>": {"type", "unit", "default", "min", "max", "min_exclusive", "max_exclusive",
//  "allow_inf", "description"}} for one section; nested keys are flattened with dots
// ("grid.origin"). Non-finite numbers are written as the YAML spelling ".inf" / "-.inf".
Json schemaJson(const std::vector<ParamInfo>& params);

// Every section: the fixed ones of PipelineConfig and one per registered planner.
Json pipelineSchema();

// Parses the text form of a ParamInfo value into JSON of its type.
Json paramValueJson(const ParamInfo& p);

}  // namespace cli
}  // namespace quadplan
