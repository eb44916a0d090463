// libFuzzer target: one cloud loader (QP_FUZZ_EXT picks it by extension). The contract under
// test (include/quadplan/map/cloud_io.h): any bytes give success with finite points or a
// failure with a one-line message; never a crash, a hang or a sanitizer report.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "quadplan/core/log.h"
#include "quadplan/map/cloud_io.h"

namespace {

std::string inputPath() {
  const char* dir = std::getenv("QP_FUZZ_TMPDIR");
  std::string d = dir && *dir ? dir : (access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
  return d + "/qp_fuzz_" + std::to_string(getpid()) + QP_FUZZ_EXT;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  quadplan::setLogSink([](quadplan::LogLevel, const std::string&) {});  // warnings expected
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = inputPath();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  quadplan::CloudLoadStats st;
  auto r = quadplan::loadCloud(path, &st);
  if (r.ok()) {
    for (const quadplan::Vec3& p : r.value) {
      if (!p.allFinite()) std::abort();  // non-finite points must be dropped
    }
    if (static_cast<int64_t>(r.value.size()) != st.points_read - st.non_finite_dropped)
      std::abort();
  } else if (r.message.find('\n') != std::string::npos || r.message.empty()) {
    std::abort();  // failures are one non-empty line
  }
  return 0;
}
