#include "config_files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

namespace quadplan {
namespace cli {

namespace {
bool isDir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string exeDir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "";
  std::string p(buf, static_cast<size_t>(n));
  const size_t slash = p.rfind('/');
  return slash == std::string::npos ? "" : p.substr(0, slash);
}
}  // namespace

std::string configDir() {
  if (const char* env = std::getenv("QUADPLAN_CONFIG_DIR"); env && *env) return env;
  const std::string installed = exeDir() + "/../../share/quadplan/config";
  if (isDir(installed)) return installed;
  return QP_SOURCE_CONFIG_DIR;
}

bool loadLayeredConfig(const std::string& defaults_name, const std::string& user_path,
                       std::string* yaml_text, std::string* error) {
  YAML::Node defaults;
  const std::string dpath = configDir() + "/" + defaults_name;
  if (!loadYamlDocument(dpath, &defaults, error)) {
    *error += " (the defaults; set QUADPLAN_CONFIG_DIR to the package's config directory)";
    return false;
  }
  return loadLayeredYaml(dpath, user_path, yaml_text, error);
}

}  // namespace cli
}  // namespace quadplan
