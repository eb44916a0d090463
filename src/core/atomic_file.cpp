#include "quadplan/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace quadplan {

namespace fs = std::filesystem;

std::string atomicTempPath(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  const fs::path p(path);
  const std::string name = ".";
  return (p.parent_path() / (name + p.filename().string() + ".tmp" + std::to_string(getpid()) +
                             "-" + std::to_string(counter++)))
      .string();
}

namespace {

// fsync of the file's data, so the rename cannot expose an empty file after a power cut.
std::string syncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::string("cannot reopen the temporary file: ") + std::strerror(errno);
  const int r = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (r != 0) return std::string("fsync failed: ") + std::strerror(err);
  return "";
}

}  // namespace

std::string writeAtomically(const std::string& path,
                            const std::function<std::string(const std::string& tmp)>& write) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return "is a directory, not a file";
  const std::string tmp = atomicTempPath(path);
  std::string err = write(tmp);
  if (err.empty()) err = syncFile(tmp);
  if (err.empty() && std::rename(tmp.c_str(), path.c_str()) != 0) {
    err = std::string("cannot rename the temporary file into place: ") + std::strerror(errno);
  }
  if (!err.empty()) fs::remove(tmp, ec);
  return err;
}

std::string writeFileAtomic(const std::string& path, std::string_view bytes) {
  return writeAtomically(path, [&](const std::string& tmp) -> std::string {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) return std::string("cannot open for writing: ") + std::strerror(errno);
    const size_t n = bytes.empty() ? 0 : std::fwrite(bytes.data(), 1, bytes.size(), f);
    const int err_write = n == bytes.size() ? 0 : errno;
    const bool closed = std::fclose(f) == 0;
    if (n != bytes.size() || !closed) {
      return std::string("write failed: ") + std::strerror(err_write ? err_write : errno);
    }
    return "";
  });
}

bool sameFile(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace quadplan
