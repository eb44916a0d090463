// Format dispatch, whole-file reading/writing, and the two trivial formats (KITTI .bin, XYZ).
// PCD, PLY and OctoMap live in cloud_io_{pcd,ply,octomap}.cpp.
#include "quadplan/map/cloud_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>

#include "cloud_io_internal.h"
#include "quadplan/core/atomic_file.h"
#include "quadplan/core/log.h"

namespace quadplan {

namespace cloud_io_internal {

bool parseDouble(std::string_view tok, double* v) {
  if (tok.empty()) return false;
  // from_chars rejects a leading '+', which text exporters do write.
  if (tok.front() == '+') {
    tok.remove_prefix(1);
    if (tok.empty() || tok.front() == '-' || tok.front() == '+') return false;
  }
  const char* end = tok.data() + tok.size();
  auto r = std::from_chars(tok.data(), end, *v);  // C locale, independent of setlocale()
  return r.ec == std::errc() && r.ptr == end;
}

bool parseNumber(std::string_view tok, double* v, bool* out_of_range) {
  *out_of_range = false;
  if (parseDouble(tok, v)) return true;
  std::string_view t = tok;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty() || t.front() == '+') return false;
  const char* end = t.data() + t.size();
  double ignored;
  auto r = std::from_chars(t.data(), end, ignored);
  if (r.ec != std::errc::result_out_of_range || r.ptr != end) return false;
  // Well formed but not representable: overflow when the exponent is positive.
  const size_t e = t.find_first_of("eE");
  const bool underflow = e != std::string_view::npos && e + 1 < t.size() && t[e + 1] == '-';
  const bool negative = t.front() == '-';
  *v = underflow ? (negative ? -0.0 : 0.0)
                 : (negative ? -std::numeric_limits<double>::infinity()
                             : std::numeric_limits<double>::infinity());
  *out_of_range = true;
  return true;
}

bool parseUint(std::string_view tok, uint64_t* v) {
  if (tok.empty()) return false;
  const char* end = tok.data() + tok.size();
  auto r = std::from_chars(tok.data(), end, *v);
  return r.ec == std::errc() && r.ptr == end;
}

void splitTokens(std::string_view line, std::string_view seps, std::vector<std::string_view>* out) {
  out->clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && seps.find(line[i]) != std::string_view::npos) ++i;
    const size_t start = i;
    while (i < line.size() && seps.find(line[i]) == std::string_view::npos) ++i;
    if (i > start) out->push_back(line.substr(start, i - start));
  }
}

std::string quoted(std::string_view tok) {
  constexpr size_t kMaxShown = 32;  // keep messages one short line
  std::string s = "'";
  for (size_t i = 0; i < tok.size() && i < kMaxShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(tok[i]);
    if (std::isprint(c)) {
      s += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      s += buf;
    }
  }
  if (tok.size() > kMaxShown) s += "...";
  return s + "'";
}

bool nextLine(std::string_view text, size_t* pos, std::string_view* line) {
  if (*pos >= text.size()) return false;
  const size_t nl = text.find('\n', *pos);
  const size_t end = nl == std::string_view::npos ? text.size() : nl;
  *line = text.substr(*pos, end - *pos);
  if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
  *pos = nl == std::string_view::npos ? text.size() : nl + 1;
  return true;
}

std::string_view trim(std::string_view s) {
  const char* ws = " \t\r";
  const size_t b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  const size_t e = s.find_last_not_of(ws);
  return s.substr(b, e - b + 1);
}

void appendNumber(std::string* out, double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, r.ptr);
}

void appendNumber(std::string* out, float v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, r.ptr);
}

}  // namespace cloud_io_internal

namespace {

using cloud_io_internal::Outcome;
using cloud_io_internal::PointCollector;
namespace fs = std::filesystem;

constexpr size_t kKittiPointBytes = 16;  // float32 x, y, z, reflectance

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// "<op>: '<path>': <what>" on one line whatever the path or reason contain.
std::string oneLine(const char* op, const std::string& path, const std::string& what) {
  std::string msg = std::string(op) + ": '" + path + "': " + what;
  std::replace_if(
      msg.begin(), msg.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return msg;
}

Outcome readWholeFile(const std::string& path, std::string* bytes) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found) return Outcome::io("no such file");
  if (ec) return Outcome::io("cannot stat: " + ec.message());
  if (fs::is_directory(st)) return Outcome::io("is a directory, not a file");
  if (!fs::is_regular_file(st)) return Outcome::io("not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Outcome::io(std::string("cannot open: ") + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) return Outcome::io("cannot determine the file size");
  in.seekg(0, std::ios::beg);
  bytes->resize(static_cast<size_t>(size));
  in.read(bytes->data(), size);
  if (in.gcount() != size) return Outcome::io("read error (file changed while reading?)");
  return Outcome::success();
}

// Atomically (temporary sibling + rename): a killed writer never leaves a partial cloud at
// the final name, and a failed write leaves the previous file intact.
Outcome writeWholeFile(const std::string& path, const std::string& bytes) {
  const std::string err = writeFileAtomic(path, bytes);
  return err.empty() ? Outcome::success() : Outcome::io(err);
}

uint32_t readLE32(const unsigned char* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

void appendLE32(std::string* out, float v) {
  uint32_t u;
  std::memcpy(&u, &v, sizeof(u));
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<char>((u >> (8 * b)) & 0xFFu));
}

float floatFromBits(uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof(f));
  return f;
}

Outcome decodeKitti(std::string_view bytes, PointCollector* out) {
  if (bytes.size() % kKittiPointBytes != 0) {
    return Outcome::io("truncated: size " + std::to_string(bytes.size()) +
                       " bytes is not a multiple of 16 (float32 x, y, z, reflectance)");
  }
  const size_t n = bytes.size() / kKittiPointBytes;
  out->reserve(n);
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  for (size_t i = 0; i < n; ++i, p += kKittiPointBytes) {
    out->add(floatFromBits(readLE32(p)), floatFromBits(readLE32(p + 4)),
             floatFromBits(readLE32(p + 8)));
  }
  return Outcome::success();
}

Outcome decodeXyz(std::string_view text, PointCollector* out) {
  constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";
  if (text.substr(0, kUtf8Bom.size()) == kUtf8Bom) text.remove_prefix(kUtf8Bom.size());
  size_t pos = 0;
  int64_t line_no = 0;
  bool first_content_line = true;
  int64_t out_of_range_lines = 0;
  std::string_view line;
  std::vector<std::string_view> tok;
  double v[3];
  while (cloud_io_internal::nextLine(text, &pos, &line)) {
    ++line_no;
    const std::string_view t = cloud_io_internal::trim(line);
    if (t.empty() || t.front() == '#') continue;
    cloud_io_internal::splitTokens(t, " \t,", &tok);
    const bool header_allowed = first_content_line;
    first_content_line = false;
    bool ok = tok.size() >= 3;
    bool out_of_range = false;
    for (int k = 0; ok && k < 3; ++k) {
      bool oor = false;
      ok = cloud_io_internal::parseNumber(tok[k], &v[k], &oor);
      out_of_range = out_of_range || oor;
    }
    if (!ok && header_allowed) {
      // A column-name row ("x,y,z,intensity"): no token of it is a number.
      double ignored;
      bool oor;
      bool any_number = false;
      for (std::string_view s : tok) any_number = any_number || cloud_io_internal::parseNumber(s, &ignored, &oor);
      if (!any_number) continue;
    }
    if (!ok) {
      return Outcome::io("line " + std::to_string(line_no) +
                         ": fewer than 3 numbers (x y z): " + cloud_io_internal::quoted(t));
    }
    if (out_of_range && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])) {
      // Only underflow (rounded to 0) keeps a point finite; say so but keep it.
      out->warn("line " + std::to_string(line_no) +
                ": a coordinate below the double range was read as 0: " +
                cloud_io_internal::quoted(t));
    } else if (out_of_range && ++out_of_range_lines == 1) {
      out->warn("line " + std::to_string(line_no) +
                ": a coordinate beyond the double range is not finite (point dropped): " +
                cloud_io_internal::quoted(t));
    }
    out->add(v[0], v[1], v[2]);
  }
  return Outcome::success();
}

std::string encodeXyz(const std::vector<Vec3>& points) {
  std::string s = "# x y z\n";
  s.reserve(s.size() + points.size() * 3 * 20);
  for (const Vec3& p : points) {
    for (int k = 0; k < 3; ++k) {
      if (k) s += ' ';
      cloud_io_internal::appendNumber(&s, p(k));
    }
    s += '\n';
  }
  return s;
}

std::string encodeKitti(const std::vector<Vec3>& points) {
  std::string s;
  s.reserve(points.size() * kKittiPointBytes);
  for (const Vec3& p : points) {
    for (int k = 0; k < 3; ++k) appendLE32(&s, static_cast<float>(p(k)));
    appendLE32(&s, 0.0f);  // reflectance: unknown
  }
  return s;
}

}  // namespace

bool cloudFormatFromPath(const std::string& path, CloudFormat* out) {
  const std::string ext = lowerExtension(path);
  CloudFormat f;
  if (ext == ".pcd") {
    f = CloudFormat::kPcd;
  } else if (ext == ".ply") {
    f = CloudFormat::kPly;
  } else if (ext == ".bt") {
    f = CloudFormat::kOctomapBt;
  } else if (ext == ".ot") {
    f = CloudFormat::kOctomapOt;
  } else if (ext == ".bin") {
    f = CloudFormat::kKittiBin;
  } else if (ext == ".xyz" || ext == ".txt" || ext == ".csv") {
    f = CloudFormat::kXyz;
  } else {
    return false;
  }
  if (out) *out = f;
  return true;
}

const char* toString(CloudFormat f) {
  switch (f) {
    case CloudFormat::kPcd:
      return "pcd";
    case CloudFormat::kPly:
      return "ply";
    case CloudFormat::kOctomapBt:
      return "octomap_bt";
    case CloudFormat::kOctomapOt:
      return "octomap_ot";
    case CloudFormat::kKittiBin:
      return "kitti_bin";
    case CloudFormat::kXyz:
      return "xyz";
  }
  return "unknown";
}

Result<std::vector<Vec3>> loadCloud(const std::string& path, CloudLoadStats* stats) {
  using R = Result<std::vector<Vec3>>;
  if (stats) *stats = CloudLoadStats{};
  CloudFormat format;
  if (!cloudFormatFromPath(path, &format)) {
    return R::failure(
        Status::kInvalidInput,
        oneLine("loadCloud", path,
                "unknown extension " + cloud_io_internal::quoted(lowerExtension(path)) +
                    " (expected .pcd .ply .bt .ot .bin .xyz .txt .csv)"));
  }
  std::string bytes;
  Outcome o = readWholeFile(path, &bytes);
  if (o.ok() && bytes.empty()) o = Outcome::io("empty file (0 bytes)");
  PointCollector pts;
  if (o.ok()) {
    // Decoders validate sizes before allocating; this is the last line of defence against a
    // library (PCL, OctoMap) throwing on input we did not foresee.
    try {
      switch (format) {
        case CloudFormat::kPcd:
          o = cloud_io_internal::decodePcd(bytes, &pts);
          break;
        case CloudFormat::kPly:
          o = cloud_io_internal::decodePly(bytes, &pts);
          break;
        case CloudFormat::kOctomapBt:
          o = cloud_io_internal::decodeOctomapBt(bytes, &pts);
          break;
        case CloudFormat::kOctomapOt:
          o = cloud_io_internal::decodeOctomapOt(bytes, &pts);
          break;
        case CloudFormat::kKittiBin:
          o = decodeKitti(bytes, &pts);
          break;
        case CloudFormat::kXyz:
          o = decodeXyz(bytes, &pts);
          break;
      }
    } catch (const std::bad_alloc&) {
      o = Outcome::io("out of memory while decoding");
    } catch (const std::exception& e) {
      o = Outcome::io(std::string("decoder failed: ") + e.what());
    } catch (...) {
      o = Outcome::io("decoder failed with an unknown exception");
    }
  }
  if (!o.ok()) return R::failure(o.status, oneLine("loadCloud", path, o.what));

  for (const std::string& w : pts.warnings()) logWarn(oneLine("loadCloud", path, w));
  if (pts.dropped() > 0) {
    logWarn("loadCloud: '", path, "': dropped ", pts.dropped(), " of ", pts.read(),
            " points with a coordinate that is not finite (NaN, inf or beyond the double range)");
  }
  if (stats) {
    stats->points_read = pts.read();
    stats->non_finite_dropped = pts.dropped();
    stats->warnings = static_cast<int64_t>(pts.warnings().size());
  }
  return R::success(std::move(pts.points()),
                    {{"points_read", static_cast<double>(pts.read())},
                     {"non_finite_dropped", static_cast<double>(pts.dropped())},
                     {"warnings", static_cast<double>(pts.warnings().size())}});
}

Result<bool> saveCloud(const std::string& path, const std::vector<Vec3>& points,
                       const CloudSaveOptions& opt) {
  using R = Result<bool>;
  CloudFormat format;
  if (!cloudFormatFromPath(path, &format)) {
    return R::failure(
        Status::kInvalidInput,
        oneLine("saveCloud", path,
                "unknown extension " + cloud_io_internal::quoted(lowerExtension(path)) +
                    " (expected .pcd .ply .bt .ot .bin .xyz .txt .csv)"));
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      std::ostringstream os;
      os << "point " << i << " has a non-finite coordinate (" << points[i].transpose() << ")";
      return R::failure(Status::kInvalidInput, oneLine("saveCloud", path, os.str()));
    }
  }
  Outcome o;
  std::string bytes;
  try {
    switch (format) {
      case CloudFormat::kPcd: {
        Outcome inner;
        const std::string err = writeAtomically(path, [&](const std::string& tmp) {
          inner = cloud_io_internal::writePcd(tmp, points, opt);
          return inner.ok() ? std::string() : inner.what;
        });
        o = !inner.ok() ? inner : err.empty() ? Outcome::success() : Outcome::io(err);
        break;
      }
      case CloudFormat::kPly:
        o = cloud_io_internal::encodePly(points, opt.ascii, &bytes);
        break;
      case CloudFormat::kOctomapBt:
      case CloudFormat::kOctomapOt:
        o = cloud_io_internal::encodeOctomap(points, opt.octomap_resolution,
                                             format == CloudFormat::kOctomapBt, &bytes);
        break;
      case CloudFormat::kKittiBin:
        if (points.empty()) {
          o = Outcome::invalid(
              "a KITTI .bin cannot hold an empty cloud (a zero-byte file reads as an error)");
        } else {
          bytes = encodeKitti(points);
        }
        break;
      case CloudFormat::kXyz:
        bytes = encodeXyz(points);
        break;
    }
    if (o.ok() && format != CloudFormat::kPcd) o = writeWholeFile(path, bytes);
  } catch (const std::bad_alloc&) {
    o = Outcome::io("out of memory while encoding");
  } catch (const std::exception& e) {
    o = Outcome::io(std::string("encoder failed: ") + e.what());
  } catch (...) {
    o = Outcome::io("encoder failed with an unknown exception");
  }
  if (!o.ok()) return R::failure(o.status, oneLine("saveCloud", path, o.what));
  return R::success(true, {{"points_written", static_cast<double>(points.size())}});
}

}  // namespace quadplan
