#include "args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace quadplan {
namespace cli {

bool Args::parse(const std::vector<std::string>& argv, const OptionSpec& spec,
                 std::string* error) {
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::string name = a.substr(2), value;
      const size_t eq = name.find('=');
      const bool inline_value = eq != std::string::npos;
      if (inline_value) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      if (spec.flags.count(name)) {
        if (inline_value) {
          *error = "option --" + name + " takes no value";
          return false;
        }
        flags_.insert(name);
      } else if (spec.with_value.count(name)) {
        if (!inline_value) {
          if (i + 1 >= argv.size()) {
            *error = "option --" + name + " needs a value";
            return false;
          }
          value = argv[++i];
        }
        values_[name] = value;
      } else {
        *error = "unknown option --" + name;
        return false;
      }
    } else {
      positional_.push_back(a);
    }
  }
  return true;
}

std::optional<std::string> Args::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

bool parseDouble(const std::string& s, double* out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (errno != 0 || end != s.c_str() + s.size()) return false;
  *out = v;
  return true;
}

bool parseVec3(const std::string& s, Vec3* out) {
  std::stringstream ss(s);
  std::string item;
  Vec3 v;
  int n = 0;
  while (std::getline(ss, item, ',')) {
    if (n >= 3 || !parseDouble(item, &v(n)) || !std::isfinite(v(n))) return false;
    ++n;
  }
  if (n != 3) return false;
  *out = v;
  return true;
}

bool Args::getDouble(const std::string& name, double* out, std::string* error) const {
  auto v = get(name);
  if (!v) return true;
  if (!parseDouble(*v, out) || !std::isfinite(*out)) {
    *error = "--" + name + ": expected a number, got '" + *v + "'";
    return false;
  }
  return true;
}

bool Args::getUint64(const std::string& name, uint64_t* out, std::string* error) const {
  auto v = get(name);
  if (!v) return true;
  errno = 0;
  char* end = nullptr;
  const unsigned long long x = std::strtoull(v->c_str(), &end, 10);
  if (v->empty() || (*v)[0] == '-' || errno != 0 || end != v->c_str() + v->size()) {
    *error = "--" + name + ": expected a non-negative integer, got '" + *v + "'";
    return false;
  }
  *out = x;
  return true;
}

bool Args::getVec3(const std::string& name, Vec3* out, std::string* error) const {
  auto v = get(name);
  if (!v) return true;
  if (!parseVec3(*v, out)) {
    *error = "--" + name + ": expected x,y,z (three finite numbers), got '" + *v + "'";
    return false;
  }
  return true;
}

}  // namespace cli
}  // namespace quadplan
