// The CLI's configuration files. `plan` reads the package's config/pipeline.yaml (every section
// at its default) and merges the file given with --config over it; `generate` does the same
// with config/mapgen.yaml. The config directory is, in this order:
//   1. $QUADPLAN_CONFIG_DIR, if set;
//   2. <prefix>/share/quadplan/config next to an installed quadplan_cli (lib/quadplan/);
//   3. the source tree's config/ (the compiled-in QP_SOURCE_CONFIG_DIR, devel builds).
#pragma once

#include <string>

#include "quadplan/core/yaml_params.h"

namespace quadplan {
namespace cli {

// The directory above (never empty: the compiled-in one is the last resort).
std::string configDir();

// defaults file (configDir()/<name>) with the optional user file merged over it, as YAML text.
bool loadLayeredConfig(const std::string& defaults_name, const std::string& user_path,
                       std::string* yaml_text, std::string* error);

}  // namespace cli
}  // namespace quadplan
