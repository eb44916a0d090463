// Private to src/map/cloud_io*.cpp: per-format decoders/encoders and shared helpers.
#pragma once

#include <cmath>
#include <cstdint>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

#include "quadplan/core/result.h"
#include "quadplan/core/types.h"
#include "quadplan/map/cloud_io.h"

namespace quadplan {
namespace cloud_io_internal {

// Outcome of one decoder/encoder: kSuccess or a status with a one-line reason (without the
// file name, which the caller prepends).
struct Outcome {
  Status status = Status::kSuccess;
  std::string what;
  bool ok() const { return status == Status::kSuccess; }
  static Outcome success() { return {}; }
  static Outcome io(std::string w) { return {Status::kIoError, std::move(w)}; }
  static Outcome invalid(std::string w) { return {Status::kInvalidInput, std::move(w)}; }
};

// Receives decoded points; drops and counts non-finite ones.
class PointCollector {
 public:
  void reserve(size_t n) { points_.reserve(n); }
  void add(double x, double y, double z) {
    ++read_;
    if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) {
      points_.emplace_back(x, y, z);
    } else {
      ++dropped_;
    }
  }
  int64_t read() const { return read_; }
  int64_t dropped() const { return dropped_; }
  std::vector<Vec3>& points() { return points_; }
  // Oddities a decoder accepted (loadCloud logs each one with the file name).
  void warn(std::string w) { warnings_.push_back(std::move(w)); }
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::vector<Vec3> points_;
  std::vector<std::string> warnings_;
  int64_t read_ = 0;
  int64_t dropped_ = 0;
};

// Decoders get the whole file (non-empty; the caller rejects zero-byte files).
Outcome decodePcd(std::string_view bytes, PointCollector* out);
Outcome decodePly(std::string_view bytes, PointCollector* out);
Outcome decodeOctomapBt(std::string_view bytes, PointCollector* out);
Outcome decodeOctomapOt(std::string_view bytes, PointCollector* out);

// Encoders into a byte string (points already checked finite).
Outcome encodePly(const std::vector<Vec3>& points, bool ascii, std::string* bytes);
Outcome encodeOctomap(const std::vector<Vec3>& points, double resolution, bool binary_bt,
                      std::string* bytes);
// PCD goes through PCL's writer, which needs a path.
Outcome writePcd(const std::string& path, const std::vector<Vec3>& points,
                 const CloudSaveOptions& opt);

// Read-only std::streambuf over a byte range, seekable (PCL and OctoMap call tellg/seekg), so
// the libraries parse the buffer we already validated instead of reopening the file.
class MemoryStreamBuf : public std::streambuf {
 public:
  explicit MemoryStreamBuf(std::string_view bytes) {
    char* b = const_cast<char*>(bytes.data());  // never written: no put area
    setg(b, b, b + bytes.size());
  }

 protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                   std::ios_base::openmode which = std::ios_base::in) override {
    if (!(which & std::ios_base::in)) return pos_type(off_type(-1));
    const off_type base = dir == std::ios_base::beg   ? 0
                          : dir == std::ios_base::cur ? gptr() - eback()
                                                      : egptr() - eback();
    const off_type target = base + off;
    if (target < 0 || target > egptr() - eback()) return pos_type(off_type(-1));
    setg(eback(), eback() + target, egptr());
    return pos_type(target);
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode which = std::ios_base::in) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }
};

// --- small parsing helpers shared by the text formats ---------------------------------------

// Parses a whole token as a double (C locale; accepts a leading '+', "nan", "inf").
// A well-formed number beyond the double range ("1e309") is rejected here; see parseNumber.
bool parseDouble(std::string_view tok, double* v);
// Like parseDouble, but a well-formed number beyond the double range is accepted as what it
// rounds to (+-inf for overflow, +-0 for underflow) and reported in *out_of_range.
bool parseNumber(std::string_view tok, double* v, bool* out_of_range);
// Parses a whole token as an unsigned decimal integer.
bool parseUint(std::string_view tok, uint64_t* v);
// Splits on any character of `seps`, dropping empty tokens.
void splitTokens(std::string_view line, std::string_view seps, std::vector<std::string_view>* out);
// A token quoted for a one-line message: non-printable bytes escaped, long tokens cut.
std::string quoted(std::string_view tok);
// Next line of `text` from *pos (without '\n' and a trailing '\r'); false at the end.
bool nextLine(std::string_view text, size_t* pos, std::string_view* line);
// Trims spaces, tabs and '\r' on both sides.
std::string_view trim(std::string_view s);
// Shortest round-trip text of a value.
void appendNumber(std::string* out, double v);
void appendNumber(std::string* out, float v);

}  // namespace cloud_io_internal
}  // namespace quadplan
