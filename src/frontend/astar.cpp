#include "quadplan/frontend/astar.h"

#include "configure_yaml.h"
#include "grid_search.h"

namespace quadplan {

AStarFrontEnd::AStarFrontEnd() : search_(std::make_unique<detail::GridSearch>(false)) {}
AStarFrontEnd::~AStarFrontEnd() = default;

std::string AStarFrontEnd::paramsYaml() const { return toYaml(params_); }
std::vector<ParamInfo> AStarFrontEnd::paramInfo() const { return describeParams(params_); }

std::string AStarFrontEnd::configure(const std::string& yaml) {
  return detail::configureFromYaml(yaml, &params_);
}

Result<Path> AStarFrontEnd::plan(const Problem& problem, const StopCondition& stop) {
  return search_->plan(problem, stop, params_);
}

QP_REGISTER(frontEndRegistry(), "astar", AStarFrontEnd);

}  // namespace quadplan
