#include "quadplan/frontend/jps.h"

#include "configure_yaml.h"
#include "grid_search.h"

namespace quadplan {

JpsFrontEnd::JpsFrontEnd() : search_(std::make_unique<detail::GridSearch>(true)) {}
JpsFrontEnd::~JpsFrontEnd() = default;

std::string JpsFrontEnd::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> JpsFrontEnd::paramInfo() const { return describeParams(params_); }

std::string JpsFrontEnd::configure(const std::string& yaml) {
  return detail::configureFromYaml(yaml, &params_);
}

Result<Path> JpsFrontEnd::plan(const Problem& problem, const StopCondition& stop) {
  return search_->plan(problem, stop, params_);
}

QP_REGISTER(frontEndRegistry(), "jps", JpsFrontEnd);

}  // namespace quadplan
