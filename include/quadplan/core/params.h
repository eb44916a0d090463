// Parameter structs describe their fields once, through visit(), so YAML loading, ROS
// parameter loading, JSON/record dumping and validation share one definition.
//
//   struct FooParams {
//     double radius = 0.2;  // [m]
//     template <class V> void visit(V& v) {
//       v("radius", radius, "m", "robot radius", ParamRange::greaterThan(0.0));
//     }
//     std::string validate() const;  // "" when valid: checkRanges(*this) + cross-field rules
//   };
//
// The optional 5th visit() argument is the allowed range of a number (per element for
// vectors). It is the one statement of that range: checkRanges() (the generic validator that
// validate() calls first) and the schema of `quadplan list --json` both read it, so the
// schema cannot promise a range that validation does not enforce.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

namespace quadplan {

// Allowed interval of a numeric parameter; an unbounded side is +-infinity. Non-finite
// values are outside every range (a parameter that allows infinity, e.g. "no limit", says
// so with allow_inf).
struct ParamRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;
  bool allow_inf = false;  // +inf accepted (means "unbounded")
  bool bounded = false;    // false: no range stated (any value)

  static ParamRange atLeast(double a) { return {a, kInf(), false, false, false, true}; }
  static ParamRange greaterThan(double a) { return {a, kInf(), true, false, false, true}; }
  static ParamRange between(double a, double b) { return {a, b, false, false, false, true}; }
  ParamRange exclusiveMin() const {
    ParamRange r = *this;
    r.min_exclusive = true;
    return r;
  }
  ParamRange exclusiveMax() const {
    ParamRange r = *this;
    r.max_exclusive = true;
    return r;
  }
  ParamRange orInfinity() const {
    ParamRange r = *this;
    r.allow_inf = true;
    return r;
  }
  bool contains(double x) const {
    if (!bounded) return true;
    if (std::isnan(x)) return false;
    if (std::isinf(x)) return allow_inf && x > 0 && max == kInf();
    if (min_exclusive ? !(x > min) : !(x >= min)) return false;
    if (max_exclusive ? !(x < max) : !(x <= max)) return false;
    return true;
  }
  std::string text() const {  // e.g. "> 0", "[0, 1]", ">= 1"
    std::ostringstream os;
    os.precision(15);
    if (std::isfinite(min) && std::isfinite(max))
      os << (min_exclusive ? "(" : "[") << min << ", " << max << (max_exclusive ? ")" : "]");
    else if (std::isfinite(min))
      os << (min_exclusive ? "> " : ">= ") << min;
    else if (std::isfinite(max))
      os << (max_exclusive ? "< " : "<= ") << max;
    else
      os << "finite";
    if (allow_inf) os << " or .inf";
    return os.str();
  }
  static double kInf() { return std::numeric_limits<double>::infinity(); }
};

// Flat description of one parameter, produced by describeParams().
struct ParamInfo {
  std::string name;
  std::string unit;
  std::string doc;
  std::string value;  // current value as text
  std::string type;   // bool | int | number | string | vec3 | list
  ParamRange range;   // range.bounded == false: none stated
};

namespace detail {
template <class T>
std::string paramToString(const T& v) {
  std::ostringstream os;
  os.precision(17);
  if constexpr (std::is_same_v<T, bool>) {
    os << (v ? "true" : "false");
  } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
    os << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    os << "[";
    for (size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
    os << "]";
  } else if constexpr (std::is_same_v<T, std::string>) {
    os << v;
  } else {
    os << v;
  }
  return os.str();
}

template <class T>
constexpr bool kIsParamLeaf = !std::is_class_v<T> || std::is_same_v<T, std::string> ||
                              std::is_same_v<T, Eigen::Vector3d> ||
                              std::is_same_v<T, std::vector<double>>;

template <class T>
const char* paramTypeName() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_integral_v<T>) return "int";
  else if constexpr (std::is_floating_point_v<T>) return "number";
  else if constexpr (std::is_same_v<T, std::string>) return "string";
  else if constexpr (std::is_same_v<T, Eigen::Vector3d>) return "vec3";
  else return "list";
}

struct DescribeVisitor {
  std::string prefix;
  std::vector<ParamInfo>* out;
  template <class T>
  void operator()(const char* name, T& value, const char* unit, const char* doc,
                  const ParamRange& range = ParamRange()) {
    if constexpr (!kIsParamLeaf<T>) {
      DescribeVisitor sub{prefix + name + ".", out};
      value.visit(sub);
    } else {
      out->push_back({prefix + name, unit, doc, paramToString(value), paramTypeName<T>(), range});
    }
  }
};

// The generic validator: first parameter outside its stated range.
struct RangeCheckVisitor {
  std::string prefix;
  std::string* error;
  template <class T>
  void operator()(const char* name, T& value, const char*, const char*,
                  const ParamRange& range = ParamRange()) {
    if (!error->empty()) return;
    if constexpr (!kIsParamLeaf<T>) {
      RangeCheckVisitor sub{prefix + name + ".", error};
      value.visit(sub);
    } else if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (!range.contains(static_cast<double>(value)))
        *error = prefix + name + " must be " + range.text() + " (got " + paramToString(value) + ")";
    } else if constexpr (std::is_same_v<T, Eigen::Vector3d> ||
                         std::is_same_v<T, std::vector<double>>) {
      for (int i = 0; i < static_cast<int>(value.size()); ++i)
        if (!range.contains(value[i])) {
          *error = prefix + name + " elements must be " + range.text() + " (got " +
                   paramToString(value) + ")";
          return;
        }
    }
  }
};
}  // namespace detail

// Lists every (nested) parameter with its unit, documentation and value.
template <class P>
std::vector<ParamInfo> describeParams(P params) {
  std::vector<ParamInfo> out;
  detail::DescribeVisitor v{"", &out};
  params.visit(v);
  return out;
}

// "" or "<name> must be <range> (got <value>)" for the first parameter outside its range.
template <class P>
std::string checkRanges(P params) {
  std::string err;
  detail::RangeCheckVisitor v{"", &err};
  params.visit(v);
  return err;
}

}  // namespace quadplan
