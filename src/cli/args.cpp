#include "args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <algorithm>
#include <cstdio>
#include <sstream>

#include <CLI/CLI.hpp>

namespace quadplan {
namespace cli {

Args::Args(const std::string& command, const std::string& description)
    : command_(command), app_(std::make_unique<CLI::App>(description, "quadplan " + command)) {
  app_->set_help_flag("-h,--help", "print this help and exit");
}

Args::~Args() = default;

void Args::option(const std::string& name, const std::string& meta, const std::string& help,
                  bool required) {
  CLI::Option* o = app_->add_option("--" + name, raw_values_[name], help);
  o->type_name(meta);
  o->allow_extra_args(false);
  if (required) o->required();
}

void Args::flag(const std::string& name, const std::string& help) {
  app_->add_flag("--" + name, raw_flags_[name], help);
}

void Args::positional(const std::string& name, const std::string& help, int count) {
  CLI::Option* o = app_->add_option(name, raw_positional_, help);
  if (count >= 0) o->expected(count)->required();
}

int Args::parse(int argc, char** argv) {
  // argv[0] is the first argument after the subcommand; CLI11 wants a program name first.
  std::vector<std::string> args(argv, argv + argc);
  std::reverse(args.begin(), args.end());
  try {
    app_->parse(args);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app_->help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    const std::string extras = "The following argument";
    if (msg.compare(0, extras.size(), extras) == 0)
      msg = "unknown option or argument:" + msg.substr(msg.find(':') + 1);
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "quadplan: error: %s: %s (see quadplan %s --help)\n", command_.c_str(),
                 msg.c_str(), command_.c_str());
    return 2;
  }
  for (const auto& kv : raw_values_)
    if (app_->count("--" + kv.first)) values_[kv.first] = kv.second;
  for (const auto& kv : raw_flags_)
    if (kv.second) flags_.insert(kv.first);
  positional_ = raw_positional_;
  return -1;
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
