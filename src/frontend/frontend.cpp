#include "quadplan/frontend/frontend.h"

#include <cmath>
#include <sstream>

namespace quadplan {

Registry<FrontEnd>& frontEndRegistry() {
  static Registry<FrontEnd> registry;
  return registry;
}

Result<bool> checkProblem(const Problem& p) {
  using R = Result<bool>;
  if (!p.map) return R::failure(Status::kInvalidInput, "problem has no map");
  if (!p.start.pos.allFinite() || !p.goal.pos.allFinite())
    return R::failure(Status::kInvalidInput, "start/goal must be finite");
  if (!(p.goal_tolerance >= 0.0)) return R::failure(Status::kInvalidInput, "goal tolerance < 0");
  const std::string lim = p.limits.validate();
  if (!lim.empty()) return R::failure(Status::kInvalidInput, lim);
  std::ostringstream os;
  if (!p.map->inBounds(p.start.pos)) {
    os << "start " << p.start.pos.transpose() << " is outside the map";
    return R::failure(Status::kOutOfBounds, os.str());
  }
  if (!p.map->inBounds(p.goal.pos)) {
    os << "goal " << p.goal.pos.transpose() << " is outside the map";
    return R::failure(Status::kOutOfBounds, os.str());
  }
  if (p.map->pointCollides(p.start.pos)) {
    os << "start " << p.start.pos.transpose() << " is in collision on the inflated map";
    return R::failure(Status::kStartInCollision, os.str());
  }
  if (p.map->pointCollides(p.goal.pos)) {
    os << "goal " << p.goal.pos.transpose() << " is in collision on the inflated map";
    return R::failure(Status::kGoalInCollision, os.str());
  }
  return R::success(true);
}

}  // namespace quadplan
