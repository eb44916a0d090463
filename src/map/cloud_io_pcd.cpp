// PCD through PCL's PCDReader/PCDWriter, behind our own header and size validation.
//
// Why validate first: on PCL 1.13, PCDReader::read() dies with SIGSEGV on a zero-byte file and
// on random bytes; it resizes the cloud to POINTS * point_step before checking the file size
// (a header claiming 1e9 points allocates 12 GB); it accepts non-numeric ascii values as 0;
// and it cannot read back an empty binary_compressed file it wrote itself. So we parse the
// header, check every size the body implies against the bytes present (and, for ascii, every
// token), and only then let PCL decode the already-read buffer (readHeader + readBodyBinary /
// readBodyASCII on a memory stream), cross-checking PCL's header interpretation with ours.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "cloud_io_internal.h"

namespace quadplan {
namespace cloud_io_internal {

namespace {

constexpr int kPcdAscii = 0, kPcdBinary = 1, kPcdCompressed = 2;  // PCL's data_type codes
// LZF encodes at most 264 output bytes per 3 input bytes (a back-reference), so a declared
// uncompressed size beyond 100x the compressed one is corrupt and must not be allocated.
constexpr uint64_t kMaxLzfExpansion = 100;
// Significant digits for ascii float32 output: 9 round-trips every float exactly.
constexpr int kAsciiFloatDigits = 9;

// PCL prints its own diagnostics to stderr; ours are the one-line messages, so PCL is muted
// while it runs. The verbosity is process-global, hence the mutex.
class QuietPcl {
 public:
  QuietPcl() : lock_(mutex()), prev_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(prev_); }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  pcl::console::VERBOSITY_LEVEL prev_;
};

struct PcdHeader {
  std::vector<std::string> names;
  std::vector<uint64_t> sizes;
  std::vector<char> types;
  std::vector<uint64_t> counts;
  uint64_t width = 0, height = 0, points = 0;
  bool have_width = false, have_height = false, have_points = false;
  int data_type = -1;
  size_t data_idx = 0;
  uint64_t point_step = 0;
  uint64_t values_per_point = 0;
  std::vector<std::string> warnings;  // accepted oddities, logged by loadCloud
};

std::string headerWhere(int line_no) { return "header line " + std::to_string(line_no) + ": "; }

Outcome parseHeader(std::string_view bytes, PcdHeader* h) {
  size_t pos = 0;
  int line_no = 0;
  std::string_view line;
  std::vector<std::string_view> tok;
  bool any_keyword = false;
  while (nextLine(bytes, &pos, &line)) {
    ++line_no;
    splitTokens(line, " \t\r", &tok);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string_view key = tok[0];
    const std::string where = headerWhere(line_no);
    const size_t nargs = tok.size() - 1;
    auto perField = [&](const char* what) -> Outcome {
      if (h->names.empty()) return Outcome::io(where + what + " before FIELDS");
      if (nargs != h->names.size()) {
        return Outcome::io(where + what + " has " + std::to_string(nargs) + " entries for " +
                           std::to_string(h->names.size()) + " FIELDS");
      }
      return Outcome::success();
    };
    auto oneUint = [&](uint64_t* v) -> Outcome {
      if (nargs != 1 || !parseUint(tok[1], v)) {
        return Outcome::io(where + "expected one non-negative integer after " + std::string(key));
      }
      return Outcome::success();
    };
    Outcome o;
    if (key == "VERSION") {
      // PCL reads 0.5-0.7 alike; another version may mean another layout, so say so (the body
      // is still checked against the sizes the header declares).
      const bool known = nargs == 1 && (tok[1] == "0.7" || tok[1] == ".7" || tok[1] == "0.6" ||
                                        tok[1] == ".6" || tok[1] == "0.5" || tok[1] == ".5");
      if (!known) {
        h->warnings.push_back(where + "unknown VERSION " +
                              (nargs ? quoted(tok[1]) : std::string("(none)")) +
                              " (read as 0.7; known: 0.5, 0.6, 0.7)");
      }
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (nargs == 0) return Outcome::io(where + "FIELDS lists no field");
      h->names.assign(tok.begin() + 1, tok.end());
    } else if (key == "SIZE") {
      if (!(o = perField("SIZE")).ok()) return o;
      h->sizes.resize(nargs);
      for (size_t i = 0; i < nargs; ++i) {
        uint64_t s;
        if (!parseUint(tok[i + 1], &s) || (s != 1 && s != 2 && s != 4 && s != 8)) {
          return Outcome::io(where + "SIZE must be 1, 2, 4 or 8, got " + quoted(tok[i + 1]));
        }
        h->sizes[i] = s;
      }
    } else if (key == "TYPE") {
      if (!(o = perField("TYPE")).ok()) return o;
      if (h->sizes.empty()) return Outcome::io(where + "TYPE before SIZE");
      h->types.resize(nargs);
      for (size_t i = 0; i < nargs; ++i) {
        const std::string_view t = tok[i + 1];
        const bool ok =
            t == "I" || t == "U" || (t == "F" && (h->sizes[i] == 4 || h->sizes[i] == 8));
        if (!ok) {
          return Outcome::io(where + "TYPE " + quoted(t) + " with SIZE " +
                             std::to_string(h->sizes[i]) + " is not a PCD type");
        }
        h->types[i] = t.front();
      }
    } else if (key == "COUNT") {
      if (!(o = perField("COUNT")).ok()) return o;
      if (h->sizes.empty() || h->types.empty())
        return Outcome::io(where + "COUNT before SIZE/TYPE");
      h->counts.resize(nargs);
      for (size_t i = 0; i < nargs; ++i) {
        if (!parseUint(tok[i + 1], &h->counts[i]) || h->counts[i] == 0 ||
            h->counts[i] > UINT32_MAX) {
          return Outcome::io(where + "COUNT must be a positive integer, got " + quoted(tok[i + 1]));
        }
      }
    } else if (key == "WIDTH") {
      if (!(o = oneUint(&h->width)).ok()) return o;
      h->have_width = true;
    } else if (key == "HEIGHT") {
      if (!(o = oneUint(&h->height)).ok()) return o;
      h->have_height = true;
    } else if (key == "POINTS") {
      if (!(o = oneUint(&h->points)).ok()) return o;
      h->have_points = true;
    } else if (key == "VIEWPOINT") {
      double v;
      bool ok = nargs == 7;
      for (size_t i = 1; ok && i <= nargs; ++i) ok = parseDouble(tok[i], &v);
      if (!ok) return Outcome::io(where + "VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
    } else if (key == "DATA") {
      if (nargs != 1) return Outcome::io(where + "expected DATA ascii|binary|binary_compressed");
      if (tok[1] == "ascii") {
        h->data_type = kPcdAscii;
      } else if (tok[1] == "binary") {
        h->data_type = kPcdBinary;
      } else if (tok[1] == "binary_compressed") {
        h->data_type = kPcdCompressed;
      } else {
        return Outcome::io(where + "unknown DATA encoding " + quoted(tok[1]));
      }
      h->data_idx = pos;
      break;
    } else {
      return Outcome::io(any_keyword
                             ? where + "unknown header keyword " + quoted(key)
                             : "wrong magic: not a PCD file (first line " + quoted(line) + ")");
    }
    any_keyword = true;
  }
  if (h->data_type < 0) {
    return Outcome::io(any_keyword ? "truncated or malformed header: no DATA line"
                                   : "wrong magic: not a PCD file (no header)");
  }
  if (h->names.empty() || h->sizes.empty() || h->types.empty()) {
    return Outcome::io("malformed header: FIELDS, SIZE and TYPE are required");
  }
  if (h->counts.empty()) h->counts.assign(h->names.size(), 1);
  // The per-field lines may come in any order, so their lengths are compared only here (a
  // fuzzer-found SIZE line shorter than FIELDS read past the sizes).
  if (h->sizes.size() != h->names.size() || h->types.size() != h->names.size() ||
      h->counts.size() != h->names.size()) {
    return Outcome::io("malformed header: FIELDS, SIZE, TYPE and COUNT must list the same number "
                       "of fields");
  }
  if (!h->have_points) return Outcome::io("malformed header: no POINTS line");
  // Same defaults as PCL for old files: no WIDTH -> unorganized, no HEIGHT -> 1 row.
  if (!h->have_width && !h->have_height) h->width = h->points;
  if (!h->have_height) h->height = 1;
  if (h->width > UINT32_MAX || h->height > UINT32_MAX || h->points > INT_MAX) {
    return Outcome::io("malformed header: WIDTH/HEIGHT/POINTS beyond PCL's 32-bit limits");
  }
  if (h->width * h->height != h->points) {
    return Outcome::io("malformed header: WIDTH " + std::to_string(h->width) + " x HEIGHT " +
                       std::to_string(h->height) + " != POINTS " + std::to_string(h->points));
  }
  for (size_t i = 0; i < h->names.size(); ++i) {
    h->point_step += h->sizes[i] * h->counts[i];
    h->values_per_point += h->counts[i];
  }
  if (h->point_step > UINT32_MAX) return Outcome::io("malformed header: point size too large");
  for (const char* axis : {"x", "y", "z"}) {
    size_t i = 0;
    while (i < h->names.size() && h->names[i] != axis) ++i;
    if (i == h->names.size()) return Outcome::io(std::string("no field '") + axis + "'");
    if (h->types[i] != 'F') {
      return Outcome::io(std::string("field '") + axis + "' is not floating point (TYPE F)");
    }
  }
  return Outcome::success();
}

uint32_t readLE32(const char* p) {
  const auto* q = reinterpret_cast<const unsigned char*>(p);
  return static_cast<uint32_t>(q[0]) | (static_cast<uint32_t>(q[1]) << 8) |
         (static_cast<uint32_t>(q[2]) << 16) | (static_cast<uint32_t>(q[3]) << 24);
}

// PCL's writer maps the output file in whole pages, so its binary files end in up to a page of
// zero bytes: that tail is expected and not worth a warning.
bool isPclPadding(std::string_view tail) {
  constexpr size_t kPage = 4096;
  return tail.size() < kPage && tail.find_first_not_of('\0') == std::string_view::npos;
}

// Checks that the body holds what the header promises, so PCL never reads past the buffer.
// Bytes after a binary body are ignored with a warning (h->warnings): the declared points are
// intact, but the extra bytes often mean a wrong POINTS or a concatenated file.
Outcome checkBody(std::string_view bytes, PcdHeader* hp) {
  const PcdHeader& h = *hp;
  const uint64_t avail = bytes.size() - h.data_idx;
  const uint64_t expected = h.points * h.point_step;  // < 2^31 * 2^32: no overflow
  if (h.data_type == kPcdBinary) {
    if (avail < expected) {
      return Outcome::io("truncated: binary body has " + std::to_string(avail) + " of " +
                         std::to_string(expected) + " bytes");
    }
    if (avail > expected && !isPclPadding(bytes.substr(h.data_idx + expected))) {
      hp->warnings.push_back(std::to_string(avail - expected) +
                             " trailing bytes after the binary body of " +
                             std::to_string(h.points) + " points ignored");
    }
    return Outcome::success();
  }
  if (h.data_type == kPcdCompressed) {
    if (avail < 8) return Outcome::io("truncated: binary_compressed body lacks its size words");
    const uint64_t csize = readLE32(bytes.data() + h.data_idx);
    const uint64_t usize = readLE32(bytes.data() + h.data_idx + 4);
    if (avail - 8 < csize) {
      return Outcome::io("truncated: compressed body has " + std::to_string(avail - 8) + " of " +
                         std::to_string(csize) + " bytes");
    }
    if (usize != expected) {
      return Outcome::io("malformed body: uncompressed size " + std::to_string(usize) +
                         " != POINTS x point size " + std::to_string(expected));
    }
    if (usize > csize * kMaxLzfExpansion) {
      return Outcome::io("malformed body: uncompressed size " + std::to_string(usize) +
                         " impossible for " + std::to_string(csize) + " compressed bytes");
    }
    if (avail - 8 > csize && !isPclPadding(bytes.substr(h.data_idx + 8 + csize))) {
      hp->warnings.push_back(std::to_string(avail - 8 - csize) +
                             " trailing bytes after the binary_compressed body ignored");
    }
    return Outcome::success();
  }
  // ascii: exactly POINTS non-blank lines of values_per_point numbers each.
  size_t pos = h.data_idx;
  uint64_t rows = 0;
  int64_t line_no = 0;
  std::string_view line;
  std::vector<std::string_view> tok;
  for (size_t i = 0; i < h.data_idx; ++i) line_no += bytes[i] == '\n';
  while (nextLine(bytes, &pos, &line)) {
    ++line_no;
    splitTokens(line, " \t\r", &tok);
    if (tok.empty()) continue;
    if (rows == h.points) {
      return Outcome::io("line " + std::to_string(line_no) + ": more data lines than POINTS " +
                         std::to_string(h.points));
    }
    if (tok.size() != h.values_per_point) {
      return Outcome::io("line " + std::to_string(line_no) + ": " + std::to_string(tok.size()) +
                         " values, expected " + std::to_string(h.values_per_point));
    }
    double v;
    for (std::string_view t : tok) {
      if (!parseDouble(t, &v)) {
        return Outcome::io("line " + std::to_string(line_no) + ": not a number: " + quoted(t));
      }
    }
    ++rows;
  }
  if (rows < h.points) {
    return Outcome::io("truncated: ascii body has " + std::to_string(rows) + " of " +
                       std::to_string(h.points) + " points");
  }
  return Outcome::success();
}

bool fieldReader(const pcl::PCLPointCloud2& c, const char* name, uint32_t* offset,
                 bool* is_double) {
  for (const pcl::PCLPointField& f : c.fields) {
    if (f.name != name) continue;
    if (f.datatype == pcl::PCLPointField::FLOAT32 || f.datatype == pcl::PCLPointField::FLOAT64) {
      *offset = f.offset;
      *is_double = f.datatype == pcl::PCLPointField::FLOAT64;
      return f.offset + (*is_double ? 8u : 4u) <= c.point_step;
    }
    return false;
  }
  return false;
}

double readValue(const uint8_t* p, bool is_double) {
  // PCD bodies are little endian (PCL writes host order; every supported host is LE).
  if (is_double) {
    double d;
    std::memcpy(&d, p, sizeof(d));
    return d;
  }
  float f;
  std::memcpy(&f, p, sizeof(f));
  return f;
}

}  // namespace

Outcome decodePcd(std::string_view bytes, PointCollector* out) {
  PcdHeader h;
  Outcome o = parseHeader(bytes, &h);
  if (!o.ok()) return o;
  if (h.points > 0 && !(o = checkBody(bytes, &h)).ok()) return o;
  for (std::string& w : h.warnings) out->warn(std::move(w));
  if (h.points == 0) return Outcome::success();  // PCL cannot read some empty bodies

  QuietPcl quiet;
  // PCL reads the header only up to our DATA line: its readHeader keeps parsing lines after
  // DATA that start with a keyword, and a body line "POINTS 99999999999999999" made it
  // allocate POINTS x point size (fuzzer-found) before any check of ours could run.
  MemoryStreamBuf header_buf(bytes.substr(0, h.data_idx));
  std::istream header_is(&header_buf);
  MemoryStreamBuf buf(bytes);
  std::istream is(&buf);
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = -1;
  unsigned int data_idx = 0;
  if (reader.readHeader(header_is, cloud, origin, orientation, version, data_type, data_idx) !=
      0) {
    return Outcome::io("PCL rejected the header");
  }
  if (data_type != h.data_type || data_idx != h.data_idx || cloud.point_step != h.point_step ||
      static_cast<uint64_t>(cloud.width) * cloud.height != h.points) {
    return Outcome::io("malformed header: PCL and the validator disagree on its layout");
  }
  int r;
  if (h.data_type == kPcdAscii) {
    is.clear();
    is.seekg(static_cast<std::streamoff>(data_idx));
    r = reader.readBodyASCII(is, cloud, version);
  } else {
    r = reader.readBodyBinary(reinterpret_cast<const unsigned char*>(bytes.data()), cloud, version,
                              h.data_type == kPcdCompressed, data_idx);
  }
  if (r != 0) {
    return Outcome::io(h.data_type == kPcdCompressed ? "corrupt binary_compressed body (LZF)"
                                                     : "PCL could not decode the body");
  }
  const uint64_t n = static_cast<uint64_t>(cloud.width) * cloud.height;
  if (n != h.points || cloud.data.size() < n * cloud.point_step) {
    return Outcome::io("PCL decoded fewer points than POINTS");
  }
  uint32_t off[3];
  bool dbl[3];
  if (!fieldReader(cloud, "x", &off[0], &dbl[0]) || !fieldReader(cloud, "y", &off[1], &dbl[1]) ||
      !fieldReader(cloud, "z", &off[2], &dbl[2])) {
    return Outcome::io("PCL's cloud lacks float fields x, y, z");
  }
  out->reserve(n);
  const uint8_t* p = cloud.data.data();
  for (uint64_t i = 0; i < n; ++i, p += cloud.point_step) {
    out->add(readValue(p + off[0], dbl[0]), readValue(p + off[1], dbl[1]),
             readValue(p + off[2], dbl[2]));
  }
  return Outcome::success();
}

Outcome writePcd(const std::string& path, const std::vector<Vec3>& points,
                 const CloudSaveOptions& opt) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Outcome::io("is a directory, not a file");
  if (points.size() > INT_MAX) return Outcome::invalid("too many points for a PCD file");
  pcl::PCLPointCloud2 c;
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = static_cast<uint32_t>(k * sizeof(float));
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  c.height = 1;
  c.width = static_cast<uint32_t>(points.size());
  c.point_step = 3 * sizeof(float);
  c.row_step = c.point_step * c.width;
  c.is_dense = true;
  c.data.resize(static_cast<size_t>(c.row_step));
  uint8_t* p = c.data.data();
  for (const Vec3& q : points) {
    for (int k = 0; k < 3; ++k, p += sizeof(float)) {
      const float f = static_cast<float>(q(k));
      std::memcpy(p, &f, sizeof(f));
    }
  }

  QuietPcl quiet;
  pcl::PCDWriter writer;
  int r;
  errno = 0;
  if (opt.ascii) {
    r = writer.writeASCII(path, c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(),
                          kAsciiFloatDigits);
  } else if (opt.pcd_compressed) {
    r = writer.writeBinaryCompressed(path, c);
  } else {
    r = writer.writeBinary(path, c);
  }
  if (r != 0) {
    return Outcome::io(std::string("PCL could not write the file") +
                       (errno ? std::string(": ") + std::strerror(errno) : std::string()));
  }
  return Outcome::success();
}

}  // namespace cloud_io_internal
}  // namespace quadplan
