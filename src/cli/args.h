// Command-line parsing for quadplan_cli on CLI11: each subcommand declares its options with a
// help text, so `quadplan <command> --help` documents it. Values stay text here and are parsed
// by the typed getters below, so every malformed value gives the same one-line error. An
// option that takes a value accepts negative numbers: `--origin -10,-5,0` and
// `--origin=-10,-5,0` both work (CLI11 reads "-1..." as a value when no option "-1" exists).
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "quadplan/core/types.h"

namespace CLI {
class App;
}

namespace quadplan {
namespace cli {

class Args {
 public:
  // `command`: e.g. "plan" (used in the usage line and error messages).
  Args(const std::string& command, const std::string& description);
  ~Args();

  // Declarations (before parse()). `meta` names the value in the help, e.g. "x,y,z".
  void option(const std::string& name, const std::string& meta, const std::string& help,
              bool required = false);
  void flag(const std::string& name, const std::string& help);
  // Positional argument(s): `count` exactly (or any number if -1).
  void positional(const std::string& name, const std::string& help, int count = 1);

  // Returns -1 to go on, else the exit status: 0 after printing --help, 2 after one
  // `quadplan: error:` line (unknown option, missing value, missing required option ...).
  int parse(int argc, char** argv);

  bool has(const std::string& name) const { return values_.count(name) || flags_.count(name); }
  bool flag(const std::string& name) const { return flags_.count(name) != 0; }
  std::optional<std::string> get(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }

  // Typed getters: return false with *error naming the option if malformed.
  bool getDouble(const std::string& name, double* out, std::string* error) const;
  bool getUint64(const std::string& name, uint64_t* out, std::string* error) const;
  bool getVec3(const std::string& name, Vec3* out, std::string* error) const;

 private:
  std::string command_;
  std::unique_ptr<CLI::App> app_;
  std::map<std::string, std::string> raw_values_;
  std::map<std::string, bool> raw_flags_;
  std::vector<std::string> raw_positional_;
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
  std::vector<std::string> positional_;
};

bool parseDouble(const std::string& s, double* out);
bool parseVec3(const std::string& s, Vec3* out);  // "x,y,z"

}  // namespace cli
}  // namespace quadplan
