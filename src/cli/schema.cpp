#include "schema.h"

#include <cmath>
#include <cstdlib>

#include <yaml-cpp/yaml.h>

#include "quadplan/eval/pipeline.h"

namespace quadplan {
namespace cli {

namespace {
Json numberJson(double v, bool integral) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (integral) return static_cast<int64_t>(v);
  return v;
}

Json scalarNumber(const std::string& s, bool integral) {
  if (s == "inf") return ".inf";
  if (s == "-inf") return "-.inf";
  if (integral) return static_cast<int64_t>(std::strtoll(s.c_str(), nullptr, 10));
  return numberJson(std::strtod(s.c_str(), nullptr), false);
}

template <class P>
void addSection(Json* out, const char* name) {
  (*out)[name] = schemaJson(describeParams(P()));
}
}  // namespace

Json paramValueJson(const ParamInfo& p) {
  if (p.type == "bool") return p.value == "true";
  if (p.type == "int") return scalarNumber(p.value, true);
  if (p.type == "number") return scalarNumber(p.value, false);
  if (p.type == "string") return p.value;
  // vec3 / list: "[a, b, c]"
  Json arr = Json::array();
  const YAML::Node n = YAML::Load(p.value);
  for (const auto& e : n) arr.push_back(scalarNumber(e.Scalar(), false));
  return arr;
}

Json schemaJson(const std::vector<ParamInfo>& params) {
  Json section = Json::object();
  for (const ParamInfo& p : params) {
    Json k;
    k["type"] = p.type;
    k["unit"] = p.unit;
    k["default"] = paramValueJson(p);
    const bool integral = p.type == "int";
    k["min"] = p.range.bounded && std::isfinite(p.range.min) ? numberJson(p.range.min, integral)
                                                              : Json(nullptr);
    k["max"] = p.range.bounded && std::isfinite(p.range.max) ? numberJson(p.range.max, integral)
                                                              : Json(nullptr);
    k["min_exclusive"] = p.range.bounded && p.range.min_exclusive;
    k["max_exclusive"] = p.range.bounded && p.range.max_exclusive;
    k["allow_inf"] = !p.range.bounded || p.range.allow_inf;
    k["description"] = p.doc;
    section[p.name] = k;
  }
  return section;
}

Json pipelineSchema() {
  Json s = Json::object();
  addSection<PipelineParams>(&s, "pipeline");
  addSection<TimeParamParams>(&s, "time_parametrization");
  addSection<TrajectoryCheckParams>(&s, "check");
  addSection<TrajectoryLimits>(&s, "limits");
  addSection<VehicleModel>(&s, "vehicle");
  addSection<TrackerParams>(&s, "tracker");
  addSection<FlightOptions>(&s, "flight");
  for (const auto& n : frontEndRegistry().names())
    s[n] = schemaJson(frontEndRegistry().create(n)->paramInfo());
  for (const auto& n : corridorRegistry().names())
    s[n] = schemaJson(corridorRegistry().create(n)->paramInfo());
  for (const auto& n : backEndRegistry().names())
    s[n] = schemaJson(backEndRegistry().create(n)->paramInfo());
  return s;
}

}  // namespace cli
}  // namespace quadplan
