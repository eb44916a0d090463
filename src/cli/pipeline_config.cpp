#include "pipeline_config.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

#include "config_files.h"
#include "quadplan/core/yaml_params.h"
#include "schema.h"

namespace quadplan {
namespace cli {

namespace {
// Calls f(name, paramInfo, paramsYaml, configure error) for every registered planner,
// configured with cfg's section.
void forEachPlanner(const PipelineConfig& cfg,
                    const std::function<void(const std::string&, const std::vector<ParamInfo>&,
                                             const std::string&, const std::string&)>& f) {
  auto visit = [&](auto& registry) {
    for (const auto& n : registry.names()) {
      auto p = registry.create(n);
      const std::string err = p->configure(cfg.plannerYaml(n));
      f(n, p->paramInfo(), p->paramsYaml(), err);
    }
  };
  visit(frontEndRegistry());
  visit(corridorRegistry());
  visit(backEndRegistry());
}

template <class P>
void sectionInfo(std::vector<std::pair<std::string, std::vector<ParamInfo>>>* out,
                 const char* name, const P& p) {
  out->push_back({name, describeParams(p)});
}

std::vector<std::pair<std::string, std::vector<ParamInfo>>> fixedSections(
    const PipelineConfig& c) {
  std::vector<std::pair<std::string, std::vector<ParamInfo>>> s;
  sectionInfo(&s, "pipeline", c.pipeline);
  sectionInfo(&s, "time_parametrization", c.time_param);
  sectionInfo(&s, "check", c.check);
  sectionInfo(&s, "limits", c.limits);
  sectionInfo(&s, "vehicle", c.vehicle);
  sectionInfo(&s, "tracker", c.tracker);
  sectionInfo(&s, "flight", c.flight);
  return s;
}

// Shortest decimal text that reads back as the same double (0.1, not 0.10000000000000001).
std::string shortNumber(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) return text;
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  // Whole numbers as "20.0" (a float in YAML, and no "2e+01").
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.1f", v);
    return buf;
  }
  for (int prec = 1; prec <= 17; ++prec) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) {
      // "1e-06" is a string to YAML 1.1 readers (PyYAML); "1.0e-06" is a float everywhere.
      std::string s = buf;
      const size_t e = s.find('e');
      if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
      return s;
    }
  }
  return text;
}

std::string yamlValue(const ParamInfo& p) {
  if (p.type == "int") return p.value;
  if (p.type == "number") return shortNumber(p.value);
  if (p.type == "string") {
    YAML::Emitter e;
    e << YAML::DoubleQuoted << p.value;
    return e.c_str();
  }
  if (p.type == "vec3" || p.type == "list") {
    std::string s = "[";
    const YAML::Node n = YAML::Load(p.value);
    for (size_t i = 0; i < n.size(); ++i)
      s += (i ? ", " : "") + shortNumber(n[i].Scalar());
    return s + "]";
  }
  return p.value;
}

std::string comment(const ParamInfo& p) {
  std::string c = "# ";
  if (!p.unit.empty() && p.unit != "-") c += "[" + p.unit + "] ";
  c += p.doc;
  if (p.range.bounded) c += " (" + p.range.text() + ")";
  return c;
}

// Nested YAML with a comment per key; groups are contiguous in visit() order.
void emitSection(std::ostringstream& os, const std::string& name,
                 const std::vector<ParamInfo>& params) {
  os << name << ":\n";
  std::vector<std::string> open;  // current nested group path
  for (const ParamInfo& p : params) {
    if (name == "limits" && p.name == "v_max") {
      // Stated once, in pipeline.limits (fromYaml refuses a differing second value).
      os << "  # v_max: the speed limit is pipeline.limits.v_max\n";
      continue;
    }
    std::vector<std::string> parts;
    std::stringstream ss(p.name);
    for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
    size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common])
      ++common;
    open.resize(common);
    for (size_t i = common; i + 1 < parts.size(); ++i) {
      os << std::string(2 * (i + 1), ' ') << parts[i] << ":\n";
      open.push_back(parts[i]);
    }
    std::string line = std::string(2 * parts.size(), ' ') + parts.back() + ": " + yamlValue(p);
    if (line.size() < 40) line.resize(40, ' ');
    os << line << "  " << comment(p) << "\n";
  }
}
}  // namespace

bool loadPipelineConfig(const std::string& user_path, PipelineConfig* cfg, std::string* error) {
  std::string text;
  if (!loadLayeredConfig("pipeline.yaml", user_path, &text, error)) return false;
  auto loaded = PipelineConfig::fromYaml(text);
  if (!loaded.ok()) {
    *error = (user_path.empty() ? std::string() : user_path + " (over pipeline.yaml): ") +
             loaded.message;
    return false;
  }
  // Planner sections are checked now, not when the stage starts: a bad value is bad input.
  std::string perr;
  forEachPlanner(loaded.value, [&](const std::string& n, const std::vector<ParamInfo>&,
                                   const std::string&, const std::string& err) {
    if (perr.empty() && !err.empty())
      perr = "config: " + (err.compare(0, n.size() + 1, n + ":") == 0 ? err : n + ": " + err);
  });
  if (!perr.empty()) {
    *error = perr;
    return false;
  }
  *cfg = loaded.value;
  return true;
}

Json effectiveConfigJson(const PipelineConfig& cfg,
                         const std::map<std::string, std::string>& applied) {
  auto parse = [](const std::string& yaml) { return Json::parse(yamlToJsonText(yaml)); };
  Json j = Json::object();
  j["pipeline"] = parse(toYaml(cfg.pipeline));
  j["time_parametrization"] = parse(toYaml(cfg.time_param));
  j["check"] = parse(toYaml(cfg.check));
  j["limits"] = parse(toYaml(cfg.limits));
  j["vehicle"] = parse(toYaml(cfg.vehicle));
  j["tracker"] = parse(toYaml(cfg.tracker));
  j["flight"] = parse(toYaml(cfg.flight));
  forEachPlanner(cfg, [&](const std::string& n, const std::vector<ParamInfo>&,
                          const std::string& yaml, const std::string&) {
    // A run's record: the planners that ran, read back from their instances. Otherwise
    // (`config --json`) every planner, configured from cfg.
    auto it = applied.find(n);
    if (it != applied.end())
      j[n] = parse(it->second);
    else if (applied.empty())
      j[n] = parse(yaml);
  });
  return j;
}

std::string effectiveConfigYaml(const PipelineConfig& cfg) {
  std::ostringstream os;
  os << "# quadplan pipeline configuration: every section, every key.\n"
        "# This file is the default that `quadplan plan`, the batch runner, tune, the launch\n"
        "# files and the nodes load; a --config file is merged over it. Generated by\n"
        "# `scripts/quadplan config` from the parameter structs' visit() (units, ranges and\n"
        "# descriptions are theirs); test_quadplan_cli checks that it equals the defaults.\n";
  for (const auto& s : fixedSections(cfg)) {
    os << "\n";
    emitSection(os, s.first, s.second);
  }
  forEachPlanner(cfg, [&](const std::string& n, const std::vector<ParamInfo>& info,
                          const std::string&, const std::string&) {
    os << "\n";
    emitSection(os, n, info);
  });
  return os.str();
}

}  // namespace cli
}  // namespace quadplan
