// Parameter loading for nodes: every node reads its library parameter struct from the YAML file
// in ~config (the same files as config/*.yaml) and then applies the YAML string ~overrides, so
// config/ stays the single source of defaults.
#pragma once

#include <string>

#include <ros/node_handle.h>

#include "quadplan/core/yaml_params.h"

namespace quadplan {
namespace ros_conv {

// `section`: key inside the file ("" = whole document). Returns false with *error on failure.
template <class P>
bool loadNodeParams(const ros::NodeHandle& pnh, const std::string& section, P* params,
                    std::string* error) {
  std::string path, overrides;
  pnh.param<std::string>("config", path, "");
  pnh.param<std::string>("overrides", overrides, "");
  if (!path.empty()) {
    auto r = loadYamlFile<P>(path, section, *params);
    if (!r.ok()) {
      *error = r.message;
      return false;
    }
    *params = r.value;
  }
  if (!overrides.empty()) {
    try {
      if (!readYaml(YAML::Load(overrides), params, error)) return false;
    } catch (const YAML::Exception& e) {
      *error = std::string("~overrides: ") + e.what();
      return false;
    }
  }
  *error = params->validate();
  return error->empty();
}

}  // namespace ros_conv
}  // namespace quadplan
