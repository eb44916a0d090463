// PLY reader/writer, hand-written rather than pcl::PLYReader. Checked against PCL 1.13 on
// malformed files: a vertex count larger than the file (e.g. 4e9) makes PLYReader throw
// std::bad_alloc out of read(); a non-numeric ascii value ("4 x 6") is accepted silently as a
// number; a truncated body is reported as "problem parsing header"; list properties of faces
// print "not handled" warnings. We only need x, y, z, and the format is small, so a bounded
// reader that checks every size against the bytes present is simpler than wrapping PCL's.
#include <algorithm>
#include <cstring>
#include <limits>

#include "cloud_io_internal.h"

namespace quadplan {
namespace cloud_io_internal {

namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool plyTypeFromName(std::string_view n, PlyType* t) {
  struct Entry {
    const char* name;
    PlyType type;
  };
  static const Entry kTypes[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const Entry& e : kTypes) {
    if (n == e.name) {
      *t = e.type;
      return true;
    }
  }
  return false;
}

size_t plyTypeSize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool plyTypeIsInteger(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // item type for lists
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};

enum class PlyEncoding { kAscii, kBinaryLittle, kBinaryBig };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  size_t body_offset = 0;
};

Outcome parseHeader(std::string_view bytes, PlyHeader* h) {
  size_t pos = 0;
  std::string_view line;
  if (!nextLine(bytes, &pos, &line) || trim(line) != "ply") {
    return Outcome::io("wrong magic: not a PLY file (first line must be 'ply')");
  }
  bool have_format = false;
  int line_no = 1;
  std::vector<std::string_view> tok;
  while (true) {
    if (!nextLine(bytes, &pos, &line)) return Outcome::io("header has no 'end_header' line");
    ++line_no;
    const std::string where = "header line " + std::to_string(line_no) + ": ";
    splitTokens(line, " \t\r", &tok);
    if (tok.empty()) continue;
    const std::string_view key = tok[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") break;
    if (key == "format") {
      if (tok.size() != 3 || tok[2] != "1.0") {
        return Outcome::io(where + "expected 'format <encoding> 1.0', got " + quoted(line));
      }
      if (tok[1] == "ascii") {
        h->encoding = PlyEncoding::kAscii;
      } else if (tok[1] == "binary_little_endian") {
        h->encoding = PlyEncoding::kBinaryLittle;
      } else if (tok[1] == "binary_big_endian") {
        h->encoding = PlyEncoding::kBinaryBig;
      } else {
        return Outcome::io(where + "unknown encoding " + quoted(tok[1]));
      }
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      if (tok.size() != 3 || !parseUint(tok[2], &e.count)) {
        return Outcome::io(where + "expected 'element <name> <count>', got " + quoted(line));
      }
      e.name = std::string(tok[1]);
      h->elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h->elements.empty()) return Outcome::io(where + "property before any element");
      PlyProperty p;
      bool ok;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        ok = plyTypeFromName(tok[2], &p.count_type) && plyTypeIsInteger(p.count_type) &&
             plyTypeFromName(tok[3], &p.type);
        p.name = std::string(tok[4]);
      } else {
        ok = tok.size() == 3 && plyTypeFromName(tok[1], &p.type);
        if (ok) p.name = std::string(tok[2]);
      }
      if (!ok) return Outcome::io(where + "malformed property " + quoted(line));
      h->elements.back().props.push_back(std::move(p));
    } else {
      return Outcome::io(where + "unknown keyword " + quoted(key));
    }
  }
  if (!have_format) return Outcome::io("header has no 'format' line");
  h->body_offset = pos;
  return Outcome::success();
}

// Sequential reader over the binary body; every read is bounds-checked.
class BinaryCursor {
 public:
  BinaryCursor(std::string_view body, bool big_endian)
      : p_(reinterpret_cast<const unsigned char*>(body.data())),
        end_(p_ + body.size()),
        big_(big_endian) {}

  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  bool skip(uint64_t n) {
    if (n > remaining()) return false;
    p_ += n;
    return true;
  }
  bool read(PlyType t, double* v) {
    const size_t n = plyTypeSize(t);
    if (n > remaining()) return false;
    *v = decode(p_, t);
    p_ += n;
    return true;
  }
  const unsigned char* here() const { return p_; }
  double decode(const unsigned char* q, PlyType t) const {
    unsigned char b[8];
    const size_t n = plyTypeSize(t);
    for (size_t i = 0; i < n; ++i) b[i] = big_ ? q[n - 1 - i] : q[i];
    // b now holds the value little-endian; assemble it independently of host byte order.
    uint64_t u = 0;
    for (size_t i = 0; i < n; ++i) u |= static_cast<uint64_t>(b[i]) << (8 * i);
    switch (t) {
      case PlyType::kInt8:
        return static_cast<int8_t>(u);
      case PlyType::kUint8:
        return static_cast<uint8_t>(u);
      case PlyType::kInt16:
        return static_cast<int16_t>(u);
      case PlyType::kUint16:
        return static_cast<uint16_t>(u);
      case PlyType::kInt32:
        return static_cast<int32_t>(u);
      case PlyType::kUint32:
        return static_cast<uint32_t>(u);
      case PlyType::kFloat32: {
        const uint32_t u32 = static_cast<uint32_t>(u);
        float f;
        std::memcpy(&f, &u32, sizeof(f));
        return f;
      }
      case PlyType::kFloat64: {
        double d;
        std::memcpy(&d, &u, sizeof(d));
        return d;
      }
    }
    return 0.0;
  }

 private:
  const unsigned char* p_;
  const unsigned char* end_;
  bool big_;
};

// Sequential whitespace-separated token reader over the ascii body.
class TokenCursor {
 public:
  explicit TokenCursor(std::string_view body) : s_(body) {}
  bool next(std::string_view* tok) {
    while (i_ < s_.size() && isSpace(s_[i_])) ++i_;
    if (i_ >= s_.size()) return false;
    const size_t start = i_;
    while (i_ < s_.size() && !isSpace(s_[i_])) ++i_;
    *tok = s_.substr(start, i_ - start);
    return true;
  }

 private:
  static bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  std::string_view s_;
  size_t i_ = 0;
};

struct VertexLayout {
  int x = -1, y = -1, z = -1;  // property indices
};

Outcome vertexLayout(const PlyElement& e, VertexLayout* l) {
  for (size_t i = 0; i < e.props.size(); ++i) {
    const PlyProperty& p = e.props[i];
    int* slot = p.name == "x" ? &l->x : p.name == "y" ? &l->y : p.name == "z" ? &l->z : nullptr;
    if (!slot) continue;
    if (p.is_list) return Outcome::io("vertex property '" + p.name + "' is a list");
    *slot = static_cast<int>(i);
  }
  if (l->x < 0 || l->y < 0 || l->z < 0) {
    return Outcome::io("element 'vertex' lacks one of the properties x, y, z");
  }
  return Outcome::success();
}

std::string instanceName(const PlyElement& e, uint64_t i) {
  return "element '" + e.name + "' #" + std::to_string(i);
}

Outcome decodeBinary(const PlyHeader& h, std::string_view body, const PlyElement* vertex,
                     const VertexLayout& vl, PointCollector* out) {
  BinaryCursor cur(body, h.encoding == PlyEncoding::kBinaryBig);
  for (const PlyElement& e : h.elements) {
    bool has_list = false;
    uint64_t stride = 0;
    for (const PlyProperty& p : e.props) {
      has_list |= p.is_list;
      stride += p.is_list ? plyTypeSize(p.count_type) : plyTypeSize(p.type);
    }
    // Fixed-size records: one size check for the whole element (stride*count cannot overflow
    // in the division form), then direct decoding.
    if (!has_list) {
      if (stride > 0 && e.count > cur.remaining() / stride) {
        return Outcome::io("truncated: element '" + e.name + "' declares " +
                           std::to_string(e.count) + " records of " + std::to_string(stride) +
                           " bytes but only " + std::to_string(cur.remaining()) + " bytes remain");
      }
      if (&e == vertex) {
        size_t off[3] = {0, 0, 0};
        const int idx[3] = {vl.x, vl.y, vl.z};
        for (int k = 0; k < 3; ++k) {
          for (int j = 0; j < idx[k]; ++j) off[k] += plyTypeSize(e.props[j].type);
        }
        const PlyType tx = e.props[vl.x].type, ty = e.props[vl.y].type, tz = e.props[vl.z].type;
        out->reserve(e.count);
        const unsigned char* rec = cur.here();
        for (uint64_t i = 0; i < e.count; ++i, rec += stride) {
          out->add(cur.decode(rec + off[0], tx), cur.decode(rec + off[1], ty),
                   cur.decode(rec + off[2], tz));
        }
      }
      cur.skip(stride * e.count);
      continue;
    }
    // Records with lists: walk property by property.
    const bool is_vertex = &e == vertex;
    if (is_vertex && e.count <= cur.remaining()) out->reserve(e.count);
    for (uint64_t i = 0; i < e.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (size_t j = 0; j < e.props.size(); ++j) {
        const PlyProperty& p = e.props[j];
        double v;
        if (!cur.read(p.is_list ? p.count_type : p.type, &v)) {
          return Outcome::io("truncated in " + instanceName(e, i));
        }
        if (p.is_list) {
          if (v < 0) return Outcome::io("negative list length in " + instanceName(e, i));
          const uint64_t n = static_cast<uint64_t>(v);
          const uint64_t item = plyTypeSize(p.type);
          if (n > cur.remaining() / item || !cur.skip(n * item)) {
            return Outcome::io("truncated in " + instanceName(e, i));
          }
        } else if (is_vertex) {
          if (static_cast<int>(j) == vl.x) xyz[0] = v;
          if (static_cast<int>(j) == vl.y) xyz[1] = v;
          if (static_cast<int>(j) == vl.z) xyz[2] = v;
        }
      }
      if (is_vertex) out->add(xyz[0], xyz[1], xyz[2]);
    }
  }
  return Outcome::success();
}

Outcome decodeAscii(const PlyHeader& h, std::string_view body, const PlyElement* vertex,
                    const VertexLayout& vl, PointCollector* out) {
  TokenCursor cur(body);
  std::string_view tok;
  for (const PlyElement& e : h.elements) {
    const bool is_vertex = &e == vertex;
    // Every ascii value takes at least 2 bytes (digit + separator): bounds the reservation.
    if (is_vertex) out->reserve(std::min<uint64_t>(e.count, body.size() / 2));
    for (uint64_t i = 0; i < e.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (size_t j = 0; j < e.props.size(); ++j) {
        const PlyProperty& p = e.props[j];
        double v;
        if (!cur.next(&tok)) return Outcome::io("truncated in " + instanceName(e, i));
        if (!parseDouble(tok, &v)) {
          return Outcome::io("malformed number " + quoted(tok) + " in " + instanceName(e, i));
        }
        if (p.is_list) {
          uint64_t n;
          if (!parseUint(tok, &n)) {
            return Outcome::io("bad list length " + quoted(tok) + " in " + instanceName(e, i));
          }
          for (uint64_t k = 0; k < n; ++k) {
            if (!cur.next(&tok)) return Outcome::io("truncated in " + instanceName(e, i));
            if (!parseDouble(tok, &v)) {
              return Outcome::io("malformed number " + quoted(tok) + " in " + instanceName(e, i));
            }
          }
        } else if (is_vertex) {
          // A float property holds the float nearest the text, as a binary file would.
          if (p.type == PlyType::kFloat32) v = static_cast<float>(v);
          if (static_cast<int>(j) == vl.x) xyz[0] = v;
          if (static_cast<int>(j) == vl.y) xyz[1] = v;
          if (static_cast<int>(j) == vl.z) xyz[2] = v;
        }
      }
      if (is_vertex) out->add(xyz[0], xyz[1], xyz[2]);
    }
  }
  return Outcome::success();
}

void appendFloatLE(std::string* out, float v) {
  uint32_t u;
  std::memcpy(&u, &v, sizeof(u));
  for (int b = 0; b < 4; ++b) out->push_back(static_cast<char>((u >> (8 * b)) & 0xFFu));
}

}  // namespace

Outcome decodePly(std::string_view bytes, PointCollector* out) {
  PlyHeader h;
  Outcome o = parseHeader(bytes, &h);
  if (!o.ok()) return o;
  const PlyElement* vertex = nullptr;
  for (const PlyElement& e : h.elements) {
    if (e.name == "vertex") {
      if (vertex) return Outcome::io("more than one 'vertex' element");
      vertex = &e;
    }
  }
  if (!vertex) return Outcome::io("no 'vertex' element");
  VertexLayout vl;
  o = vertexLayout(*vertex, &vl);
  if (!o.ok()) return o;
  const std::string_view body = bytes.substr(h.body_offset);
  return h.encoding == PlyEncoding::kAscii ? decodeAscii(h, body, vertex, vl, out)
                                           : decodeBinary(h, body, vertex, vl, out);
}

Outcome encodePly(const std::vector<Vec3>& points, bool ascii, std::string* bytes) {
  std::string& s = *bytes;
  s = "ply\nformat ";
  s += ascii ? "ascii" : "binary_little_endian";
  s += " 1.0\ncomment written by quadplan\nelement vertex " + std::to_string(points.size()) +
       "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  s.reserve(s.size() + points.size() * (ascii ? 3 * 16 : 12));
  for (const Vec3& p : points) {
    for (int k = 0; k < 3; ++k) {
      const float f = static_cast<float>(p(k));
      if (ascii) {
        if (k) s += ' ';
        appendNumber(&s, f);
      } else {
        appendFloatLE(&s, f);
      }
    }
    if (ascii) s += '\n';
  }
  return Outcome::success();
}

}  // namespace cloud_io_internal
}  // namespace quadplan
