// Parameter structs describe their fields once, through visit(), so YAML loading, ROS
// parameter loading, JSON/record dumping and validation share one definition.
//
//   struct FooParams {
//     double radius = 0.2;  // [m]
//     template <class V> void visit(V& v) { v("radius", radius, "m", "robot radius"); }
//     std::string validate() const;  // "" when valid
//   };
#pragma once

#include <cstdint>
#include <map>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

namespace quadplan {

// Flat description of one parameter, produced by describeParams().
struct ParamInfo {
  std::string name;
  std::string unit;
  std::string doc;
  std::string value;  // current value as text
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

struct DescribeVisitor {
  std::string prefix;
  std::vector<ParamInfo>* out;
  template <class T>
  void operator()(const char* name, T& value, const char* unit, const char* doc) {
    if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string> &&
                  !std::is_same_v<T, Eigen::Vector3d> &&
                  !std::is_same_v<T, std::vector<double>>) {
      DescribeVisitor sub{prefix + name + ".", out};
      value.visit(sub);
    } else {
      out->push_back({prefix + name, unit, doc, paramToString(value)});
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

}  // namespace quadplan
