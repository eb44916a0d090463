// Name -> factory registry: front-ends, back-ends, corridor generators and map generators are
// created by name so callers (nodes, batch runner, tests, sweeps) enumerate instead of
// branching.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace quadplan {

template <class BaseT>
class Registry {
 public:
  using Base = BaseT;
  using Factory = std::function<std::unique_ptr<BaseT>()>;

  void add(const std::string& name, Factory f) { factories_[name] = std::move(f); }
  bool has(const std::string& name) const { return factories_.count(name) != 0; }
  // nullptr for unknown names; callers report Status::kUnknownName with names().
  std::unique_ptr<BaseT> create(const std::string& name) const {
    auto it = factories_.find(name);
    return it == factories_.end() ? nullptr : it->second();
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& kv : factories_) out.push_back(kv.first);
    return out;
  }
  std::string namesJoined() const {
    std::string s;
    for (const auto& n : names()) s += (s.empty() ? "" : ", ") + n;
    return s;
  }

 private:
  std::map<std::string, Factory> factories_;  // ordered: deterministic enumeration
};

}  // namespace quadplan

namespace quadplan {
// Static self-registration: `QP_REGISTER(frontEndRegistry(), "jps", JpsFrontEnd);` in the
// implementation file. Safe because registries are function-local statics and all modules
// live in one shared library.
template <class Base>
struct Registrar {
  Registrar(Registry<Base>& registry, const std::string& name,
            typename Registry<Base>::Factory factory) {
    registry.add(name, std::move(factory));
  }
};
}  // namespace quadplan

#define QP_REGISTER_CAT2(a, b) a##b
#define QP_REGISTER_CAT(a, b) QP_REGISTER_CAT2(a, b)
#define QP_REGISTER(REGISTRY, NAME, CLASS)                                             \
  static ::quadplan::Registrar<typename std::remove_reference_t<decltype(REGISTRY)>::Base> \
      QP_REGISTER_CAT(qp_registrar_, __LINE__)(REGISTRY, NAME,                           \
                                               [] { return std::make_unique<CLASS>(); })
