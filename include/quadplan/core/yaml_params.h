// Loads / dumps any parameter struct with a visit() method from / to YAML (yaml-cpp).
// Unknown keys are errors (a typo must not silently keep a default); missing keys keep the
// struct's default.
#pragma once

#include <sys/stat.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "quadplan/core/params.h"
#include "quadplan/core/result.h"

namespace quadplan {

namespace detail {
template <class T>
constexpr bool kIsLeaf = !std::is_class_v<T> || std::is_same_v<T, std::string> ||
                         std::is_same_v<T, Eigen::Vector3d> ||
                         std::is_same_v<T, std::vector<double>>;

struct YamlReadVisitor {
  YAML::Node node;
  std::string prefix;
  std::string* error;
  std::set<std::string> seen;

  template <class T>
  void operator()(const char* name, T& value, const char*, const char*,
                  const ParamRange& = ParamRange()) {
    if (!error->empty()) return;
    seen.insert(name);
    const YAML::Node child = node[name];
    if (!child) return;
    const std::string full = prefix + name;
    try {
      if constexpr (!kIsLeaf<T>) {
        readYamlInto(child, value, full + ".", error);
      } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
        if (!child.IsSequence() || child.size() != 3) {
          *error = full + ": expected a list of 3 numbers";
          return;
        }
        for (int i = 0; i < 3; ++i) value(i) = child[i].as<double>();
      } else {
        value = child.as<T>();
      }
    } catch (const YAML::Exception& e) {
      *error = full + ": " + e.what();
    }
  }

  template <class P>
  static void readYamlInto(const YAML::Node& node, P& params, const std::string& prefix,
                           std::string* error) {
    if (!node.IsMap()) {
      *error = (prefix.empty() ? std::string("parameters") : prefix) + ": expected a mapping";
      return;
    }
    YamlReadVisitor v{node, prefix, error, {}};
    params.visit(v);
    if (!error->empty()) return;
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!v.seen.count(key)) {
        *error = "unknown parameter '" + prefix + key + "'";
        return;
      }
    }
  }
};

struct YamlWriteVisitor {
  YAML::Emitter* out;
  template <class T>
  void operator()(const char* name, T& value, const char*, const char*,
                  const ParamRange& = ParamRange()) {
    *out << YAML::Key << name << YAML::Value;
    if constexpr (!kIsLeaf<T>) {
      *out << YAML::BeginMap;
      value.visit(*this);
      *out << YAML::EndMap;
    } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      *out << YAML::Flow << std::vector<double>{value.x(), value.y(), value.z()};
    } else {
      *out << value;
    }
  }
};
}  // namespace detail

// Reads the params from a YAML mapping node; on error returns false with a message naming
// the key. Does not validate(): callers do, after all overrides.
template <class P>
bool readYaml(const YAML::Node& node, P* params, std::string* error) {
  error->clear();
  if (!node || node.IsNull()) return true;
  detail::YamlReadVisitor::readYamlInto(node, *params, "", error);
  return error->empty();
}

inline bool loadYamlDocument(const std::string& path, YAML::Node* out, std::string* error);

// Reads `section` (or the whole document if empty) of a YAML file into params and validates.
template <class P>
Result<P> loadYamlFile(const std::string& path, const std::string& section, P defaults = P()) {
  YAML::Node root;
  std::string lerr;
  if (!loadYamlDocument(path, &root, &lerr)) return Result<P>::failure(Status::kIoError, lerr);
  YAML::Node node = section.empty() ? root : root[section];
  std::string err;
  if (!readYaml(node, &defaults, &err)) return Result<P>::failure(Status::kInvalidInput, path + ": " + err);
  err = defaults.validate();
  if (!err.empty()) return Result<P>::failure(Status::kInvalidInput, path + ": " + err);
  return Result<P>::success(defaults);
}

template <class P>
std::string toYaml(P params) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  detail::YamlWriteVisitor v{&out};
  params.visit(v);
  out << YAML::EndMap;
  return out.c_str();
}

// Loads one YAML document from a regular file. Refuses a directory, an unreadable file, a file
// with more than one document ("---": the rest would be ignored) and a non-mapping top level.
inline bool loadYamlDocument(const std::string& path, YAML::Node* out, std::string* error) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    *error = "cannot read config '" + path + "': no such file";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    *error = "config '" + path + "' is " +
             (S_ISDIR(st.st_mode) ? "a directory" : "not a regular file") +
             ", expected a YAML file";
    return false;
  }
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  if (!in) {
    *error = "cannot read config '" + path + "'";
    return false;
  }
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(ss.str());
  } catch (const YAML::Exception& e) {
    *error = "cannot parse config '" + path + "': " + e.what();
    return false;
  }
  if (docs.size() > 1) {
    *error = "config '" + path + "' has " + std::to_string(docs.size()) +
             " YAML documents ('---'); put every section in one document";
    return false;
  }
  *out = docs.empty() ? YAML::Node() : docs[0];
  if (!out->IsNull() && !out->IsMap()) {
    *error = "config '" + path + "': expected a mapping of sections";
    return false;
  }
  return true;
}

// Deep merge: mappings merge key by key, anything else in `over` replaces `base`.
inline YAML::Node mergeYaml(const YAML::Node& base, const YAML::Node& over) {
  if (!over || over.IsNull()) return base ? YAML::Clone(base) : YAML::Node();
  if (!base || !base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    out[key] = mergeYaml(base[key], kv.second);
  }
  return out;
}

// `defaults_path` with `override_path` (may be empty) merged over it, as YAML text.
inline bool loadLayeredYaml(const std::string& defaults_path, const std::string& override_path,
                            std::string* yaml_text, std::string* error) {
  YAML::Node defaults, over;
  if (!defaults_path.empty() && !loadYamlDocument(defaults_path, &defaults, error)) return false;
  if (!override_path.empty() && !loadYamlDocument(override_path, &over, error)) return false;
  YAML::Emitter out;
  out << mergeYaml(defaults, over);
  *yaml_text = out.c_str();
  return true;
}

}  // namespace quadplan
