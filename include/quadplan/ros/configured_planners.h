// Configured planners kept between a planner node's requests.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include "quadplan/core/registry.h"

namespace quadplan {

// Configuring a planner parses its YAML section, and printing its parameters for the answer
// emits YAML again: 1-3 ms per request for GCOPTER and ALTRO, most of a node's own work
// besides the stage. A planner's answer does not depend on its earlier requests (the
// contract suites plan with reused instances and compare them with fresh ones), so a node
// keeps one configured instance per name while its configuration (hash) stays the same.
template <class Base>
class ConfiguredPlanners {
 public:
  struct Lease {
    std::unique_ptr<Base> planner;  // nullptr: unknown name, or `error`
    std::string params;             // planner->paramsYaml() after configuring
    std::string error;              // configure()'s refusal
  };

  // The planner `name` configured with `yaml` under the configuration `config_hash`: the
  // kept instance if one is idle, else a new one. Unknown names give a null planner.
  Lease take(const Registry<Base>& registry, const std::string& name, const std::string& yaml,
             const std::string& config_hash) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = kept_.find(name);
      if (it != kept_.end() && it->second.hash == config_hash && it->second.planner)
        return Lease{std::move(it->second.planner), it->second.params, ""};
    }
    Lease lease;
    lease.planner = registry.create(name);
    if (!lease.planner) return lease;
    lease.error = lease.planner->configure(yaml);
    if (!lease.error.empty()) {
      lease.planner.reset();
      return lease;
    }
    lease.params = lease.planner->paramsYaml();
    return lease;
  }

  // Keeps a configured planner for the next request under the same configuration.
  void give(const std::string& name, const std::string& config_hash, Lease lease) {
    if (!lease.planner || !lease.error.empty()) return;
    std::lock_guard<std::mutex> lock(mutex_);
    Kept& k = kept_[name];
    k.hash = config_hash;
    k.params = std::move(lease.params);
    k.planner = std::move(lease.planner);
  }

 private:
  struct Kept {
    std::string hash;
    std::string params;
    std::unique_ptr<Base> planner;
  };
  std::mutex mutex_;  // requests of one node may run on several callback threads
  std::map<std::string, Kept> kept_;
};

}  // namespace quadplan
