// Internal: FrontEnd/CorridorGenerator::configure() from a YAML mapping string.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

#include "quadplan/core/yaml_params.h"

namespace quadplan::detail {

// Parses `yaml` (a mapping of the struct's keys; empty = keep everything), validates and
// only then assigns. Returns "" or a one-line error naming the bad key.
template <class P>
std::string configureFromYaml(const std::string& yaml, P* params) {
  YAML::Node node;
  try {
    node = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    return std::string("malformed YAML: ") + e.what();
  }
  P copy = *params;
  std::string err;
  if (!readYaml(node, &copy, &err)) return err;
  err = copy.validate();
  if (!err.empty()) return err;
  *params = copy;
  return "";
}

}  // namespace quadplan::detail
