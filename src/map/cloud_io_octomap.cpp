// OctoMap .bt and .ot files, decoded by OctoMap behind our own header parser and body scan.
//
// Why not OcTree::readBinary / AbstractOcTree::read end to end: OctoMap 1.9 reads tree nodes
// recursively with istream::read and never checks the stream, so on a truncated body it keeps
// building children from uninitialised bytes, and it does not bound the depth of "has children"
// codes; Debian's build also prints debug lines to stderr on every read. So we parse the text
// header as AbstractOcTree::readHeader does, walk the body's node encoding on the buffer
// (every byte present, no node below the finest level, node count equal to the header's
// "size"), and only then let OctoMap decode the body with the node readers those two functions
// use: OccupancyOcTreeBase::readBinaryData (.bt) and OcTreeBaseImpl::readData (.ot).
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <octomap/OcTreeStamped.h>

#include <cctype>
#include <cstring>
#include <sstream>

#include "cloud_io_internal.h"

namespace quadplan {
namespace cloud_io_internal {

namespace {

// First-line magics, as written by AbstractOccupancyOcTree::writeBinary / AbstractOcTree::write.
constexpr std::string_view kBtMagic = "# Octomap OcTree binary file";
constexpr std::string_view kOtMagic = "# Octomap OcTree file";
// OcTree key depth (16-bit keys): nodes exist at depths 0 (root) .. kTreeDepth (finest voxels).
constexpr int kTreeDepth = 16;

struct OctoHeader {
  std::string id;
  uint64_t size = 0;  // number of nodes in the body
  double res = 0.0;   // [m]
  size_t data_idx = 0;
};

bool isSpace(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

// Mirrors AbstractOcTree::readHeader's token loop (stricter: unknown keywords are errors).
Outcome parseHeader(std::string_view bytes, std::string_view magic, const char* kind,
                    OctoHeader* h) {
  size_t pos = 0;
  std::string_view line;
  if (!nextLine(bytes, &pos, &line) || line.substr(0, magic.size()) != magic) {
    return Outcome::io(std::string("wrong magic: not an OctoMap ") + kind +
                       " file (first line must start with '" + std::string(magic) + "')");
  }
  auto nextToken = [&](std::string_view* tok) {
    while (pos < bytes.size() && isSpace(bytes[pos])) ++pos;
    const size_t start = pos;
    while (pos < bytes.size() && !isSpace(bytes[pos])) ++pos;
    *tok = bytes.substr(start, pos - start);
    return !tok->empty();
  };
  auto skipLine = [&] {
    while (pos < bytes.size() && bytes[pos] != '\n') ++pos;
    if (pos < bytes.size()) ++pos;
  };
  bool have_size = false, have_res = false;
  std::string_view tok, val;
  while (true) {
    if (!nextToken(&tok)) return Outcome::io("truncated or malformed header: no 'data' line");
    if (tok == "data") {
      skipLine();
      h->data_idx = pos;
      break;
    }
    if (tok.front() == '#') {
      skipLine();
      continue;
    }
    const bool known = tok == "id" || tok == "size" || tok == "res";
    if (!known) return Outcome::io("malformed header: unknown keyword " + quoted(tok));
    if (!nextToken(&val)) return Outcome::io("truncated header after " + quoted(tok));
    if (tok == "id") {
      h->id = std::string(val == "1" ? "OcTree" : val);  // "1": deprecated id of OcTree
    } else if (tok == "size") {
      if (!parseUint(val, &h->size) || h->size > UINT32_MAX) {
        return Outcome::io("malformed header: bad size " + quoted(val));
      }
      have_size = true;
    } else {
      if (!parseDouble(val, &h->res) || !std::isfinite(h->res) || h->res <= 0.0) {
        return Outcome::io("malformed header: resolution must be positive, got " + quoted(val));
      }
      have_res = true;
    }
  }
  if (h->id.empty() || !have_size || !have_res) {
    return Outcome::io("malformed header: 'id', 'size' and 'res' are required");
  }
  return Outcome::success();
}

struct Scan {
  explicit Scan(std::string_view body)
      : p(reinterpret_cast<const unsigned char*>(body.data())), end(p + body.size()) {}
  const unsigned char* p;
  const unsigned char* end;
  uint64_t nodes = 0;
  std::string error;
  size_t remaining() const { return static_cast<size_t>(end - p); }
};

// .bt node: 16 bits, 2 per child (10 free leaf, 01 occupied leaf, 11 has children, 00 none);
// children with children follow depth-first in child order.
bool scanBtNode(Scan* s, int depth) {
  if (s->remaining() < 2) {
    s->error = "truncated: tree data ends inside a node";
    return false;
  }
  const unsigned bits = s->p[0] | (static_cast<unsigned>(s->p[1]) << 8);
  s->p += 2;
  bool inner[8];
  for (int i = 0; i < 8; ++i) {
    const unsigned code = (bits >> (2 * i)) & 3u;
    inner[i] = code == 3u;
    if (code != 0u) ++s->nodes;
    if (inner[i] && depth + 1 >= kTreeDepth) {
      s->error = "malformed body: node below the finest tree level";
      return false;
    }
  }
  for (int i = 0; i < 8; ++i) {
    if (inner[i] && !scanBtNode(s, depth + 1)) return false;
  }
  return true;
}

// .ot node: payload (log-odds float first, then type-specific bytes), one child-mask byte, then
// each existing child depth-first.
bool scanOtNode(Scan* s, int depth, size_t payload) {
  if (s->remaining() < payload + 1) {
    s->error = "truncated: tree data ends inside a node";
    return false;
  }
  float log_odds;
  std::memcpy(&log_odds, s->p, sizeof(log_odds));
  if (!std::isfinite(log_odds)) {
    s->error = "malformed body: non-finite node value";
    return false;
  }
  const unsigned mask = s->p[payload];
  s->p += payload + 1;
  ++s->nodes;
  if (mask != 0u && depth >= kTreeDepth) {
    s->error = "malformed body: node below the finest tree level";
    return false;
  }
  for (int i = 0; i < 8; ++i) {
    if (((mask >> i) & 1u) && !scanOtNode(s, depth + 1, payload)) return false;
  }
  return true;
}

Outcome checkNodeCount(const Scan& s, const OctoHeader& h) {
  if (s.nodes != h.size) {
    return Outcome::io("malformed body: " + std::to_string(s.nodes) +
                       " nodes present but the header says size " + std::to_string(h.size));
  }
  return Outcome::success();
}

// Centres of all occupied finest-level voxels; pruned leaves are expanded.
template <class Tree>
Outcome emitOccupied(const Tree& tree, PointCollector* out) {
  const unsigned max_depth = tree.getTreeDepth();
  uint64_t total = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    total += uint64_t{1} << (3 * (max_depth - it.getDepth()));
    if (total > static_cast<uint64_t>(kMaxOctomapPoints)) {
      return Outcome::invalid("occupied volume expands to more than " +
                              std::to_string(kMaxOctomapPoints) + " voxels at resolution " +
                              std::to_string(tree.getResolution()) + " m");
    }
  }
  out->reserve(total);
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const unsigned side = 1u << (max_depth - it.getDepth());  // finest voxels per axis
    const octomap::OcTreeKey base = it.getIndexKey();
    for (unsigned i = 0; i < side; ++i) {
      const double x = tree.keyToCoord(static_cast<octomap::key_type>(base[0] + i));
      for (unsigned j = 0; j < side; ++j) {
        const double y = tree.keyToCoord(static_cast<octomap::key_type>(base[1] + j));
        for (unsigned k = 0; k < side; ++k) {
          out->add(x, y, tree.keyToCoord(static_cast<octomap::key_type>(base[2] + k)));
        }
      }
    }
  }
  return Outcome::success();
}

// Decodes a validated .ot body with the tree type named in the header.
template <class Tree>
Outcome readOt(std::string_view bytes, const OctoHeader& h, PointCollector* out) {
  MemoryStreamBuf buf(bytes.substr(h.data_idx));
  std::istream is(&buf);
  Tree tree(h.res);
  tree.readData(is);
  if (!is || tree.size() != h.size) return Outcome::io("OctoMap could not decode the tree");
  return emitOccupied(tree, out);
}

size_t otPayloadBytes(const std::string& id) {
  if (id == "OcTree") return sizeof(float);
  if (id == "ColorOcTree") return sizeof(float) + 3;                       // log-odds + r, g, b
  if (id == "OcTreeStamped") return sizeof(float) + sizeof(unsigned int);  // + time stamp
  return 0;
}

}  // namespace

Outcome decodeOctomapBt(std::string_view bytes, PointCollector* out) {
  OctoHeader h;
  Outcome o = parseHeader(bytes, kBtMagic, ".bt", &h);
  if (!o.ok()) return o;
  if (h.size == 0) return Outcome::success();  // empty tree: no body
  Scan s(bytes.substr(h.data_idx));
  s.nodes = 1;  // the root
  if (!scanBtNode(&s, 0)) return Outcome::io(s.error);
  if (!(o = checkNodeCount(s, h)).ok()) return o;

  MemoryStreamBuf buf(bytes.substr(h.data_idx));
  std::istream is(&buf);
  octomap::OcTree tree(h.res);  // any occupancy tree type's .bt decodes as an OcTree
  tree.readBinaryData(is);
  if (!is || tree.size() != h.size) return Outcome::io("OctoMap could not decode the tree");
  return emitOccupied(tree, out);
}

Outcome decodeOctomapOt(std::string_view bytes, PointCollector* out) {
  OctoHeader h;
  Outcome o = parseHeader(bytes, kOtMagic, ".ot", &h);
  if (!o.ok()) return o;
  const size_t payload = otPayloadBytes(h.id);
  if (payload == 0) {
    return Outcome::io("unsupported octree type " + quoted(h.id) +
                       " (supported: OcTree, ColorOcTree, OcTreeStamped)");
  }
  if (h.size == 0) return Outcome::success();
  Scan s(bytes.substr(h.data_idx));
  if (!scanOtNode(&s, 0, payload)) return Outcome::io(s.error);
  if (!(o = checkNodeCount(s, h)).ok()) return o;

  if (h.id == "ColorOcTree") return readOt<octomap::ColorOcTree>(bytes, h, out);
  if (h.id == "OcTreeStamped") return readOt<octomap::OcTreeStamped>(bytes, h, out);
  return readOt<octomap::OcTree>(bytes, h, out);
}

Outcome encodeOctomap(const std::vector<Vec3>& points, double resolution, bool binary_bt,
                      std::string* bytes) {
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    return Outcome::invalid("octomap_resolution must be positive and finite (got " +
                            std::to_string(resolution) + ")");
  }
  octomap::OcTree tree(resolution);
  const float occupied = tree.getClampingThresMaxLog();
  for (size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = points[i];
    octomap::OcTreeKey key;
    if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), key)) {
      std::ostringstream os;
      os << "point " << i << " (" << p.transpose() << ") is outside OctoMap's addressable range"
         << " at resolution " << resolution << " m";
      return Outcome::invalid(os.str());
    }
    tree.setNodeValue(key, occupied, /*lazy_eval=*/true);
  }
  tree.updateInnerOccupancy();
  tree.toMaxLikelihood();
  tree.prune();
  // Our own header (same layout as OctoMap's) so "res" keeps every digit: OctoMap streams it
  // with the default 6 significant digits, which moves voxel centres for e.g. 0.123456789.
  std::ostringstream os(std::ios::binary);
  std::string header(binary_bt ? kBtMagic : kOtMagic);
  header += "\n# written by quadplan\nid OcTree\nsize " + std::to_string(tree.size()) + "\nres ";
  appendNumber(&header, resolution);
  header += "\ndata\n";
  os << header;
  if (binary_bt) {
    tree.writeBinaryData(os);
  } else {
    tree.writeData(os);
  }
  if (!os) return Outcome::io("OctoMap serialisation failed");
  *bytes = os.str();
  return Outcome::success();
}

}  // namespace cloud_io_internal
}  // namespace quadplan
