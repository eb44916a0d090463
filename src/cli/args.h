// Command-line parsing for quadplan_cli. Each subcommand declares its options; an option that
// takes a value consumes the next argument even if it starts with '-', so negative numbers are
// values: `--origin -10,-5,0` and `--origin=-10,-5,0` both work.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "quadplan/core/types.h"

namespace quadplan {
namespace cli {

struct OptionSpec {
  std::set<std::string> with_value;  // e.g. "seed", "origin"
  std::set<std::string> flags;       // e.g. "json"
};

class Args {
 public:
  // Returns false with *error set on an unknown option or a missing value.
  bool parse(const std::vector<std::string>& argv, const OptionSpec& spec, std::string* error);

  bool has(const std::string& name) const { return values_.count(name) || flags_.count(name); }
  bool flag(const std::string& name) const { return flags_.count(name) != 0; }
  std::optional<std::string> get(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }

  // Typed getters: return false with *error naming the option if malformed.
  bool getDouble(const std::string& name, double* out, std::string* error) const;
  bool getUint64(const std::string& name, uint64_t* out, std::string* error) const;
  bool getVec3(const std::string& name, Vec3* out, std::string* error) const;

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
  std::vector<std::string> positional_;
};

bool parseDouble(const std::string& s, double* out);
bool parseVec3(const std::string& s, Vec3* out);  // "x,y,z"

}  // namespace cli
}  // namespace quadplan
