#include "jps_tables.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "quadplan/frontend/jps.h"

namespace quadplan {

namespace {
using detail::JpsDirTable;
using detail::JpsRule;
using detail::JpsTables;

constexpr double kTieEps = 1e-9;  // length comparisons between sums of 1, sqrt2, sqrt3

bool inBlock(const Vec3i& c) { return c.cwiseAbs().maxCoeff() <= 1; }
int rankOf(const Vec3i& e) { return (e.array() != 0).count(); }

// Voxels c + e' for every non-zero e' obtained by zeroing components of e (e included).
uint32_t requirementFrom(const Vec3i& c, const Vec3i& e) {
  uint32_t m = 0;
  for (int sub = 1; sub < 8; ++sub) {
    Vec3i s = Vec3i::Zero();
    bool valid = true;
    for (int ax = 0; ax < 3; ++ax)
      if (sub & (1 << ax)) {
        if (e(ax) == 0) valid = false;
        s(ax) = e(ax);
      }
    if (valid) m |= 1u << jps::cellBit(c + s);
  }
  return m;
}

bool isNatural(const Vec3i& d, const Vec3i& e) {
  if (e == Vec3i::Zero()) return false;
  for (int ax = 0; ax < 3; ++ax)
    if (e(ax) != 0 && e(ax) != d(ax)) return false;
  return true;
}

// Enumerates, in one depth-first pass from the parent p, every simple path inside the block
// that avoids the centre, and records for each end cell n the requirement set of the paths
// that beat the reference p -> x -> n (length C[n], rank sequence ref[n]).
struct AltSearch {
  double C[detail::kNumBlockBits] = {};
  std::vector<int> ref[detail::kNumBlockBits];
  std::vector<uint32_t> found[detail::kNumBlockBits];
  double max_len = 0.0;

  void run(const Vec3i& cur, double len, uint32_t req, uint32_t visited, std::vector<int>& seq) {
    for (int b = 0; b < detail::kNumBlockBits; ++b) {
      if (b == detail::kCentreBit) continue;
      const Vec3i s = jps::bitOffset(b);
      const Vec3i next = cur + s;
      if (!inBlock(next)) continue;
      const int nb = jps::cellBit(next);
      if (nb == detail::kCentreBit || (visited & (1u << nb))) continue;
      const double l = len + s.cast<double>().norm();
      if (l > max_len + kTieEps) continue;
      const uint32_t r = req | requirementFrom(cur, s);
      seq.push_back(rankOf(s));
      if (l <= C[nb] + kTieEps && (l < C[nb] - kTieEps || seq > ref[nb])) found[nb].push_back(r);
      run(next, l, r, visited | (1u << nb), seq);
      seq.pop_back();
    }
  }
};

// Drops requirement sets that contain another one (they never decide anything).
std::vector<uint32_t> minimalSets(std::vector<uint32_t> sets) {
  std::sort(sets.begin(), sets.end(), [](uint32_t a, uint32_t b) {
    const int pa = __builtin_popcount(a), pb = __builtin_popcount(b);
    return pa != pb ? pa < pb : a < b;
  });
  std::vector<uint32_t> out;
  for (uint32_t s : sets) {
    bool dominated = false;
    for (uint32_t m : out)
      if ((m & s) == m) dominated = true;
    if (!dominated) out.push_back(s);
  }
  return out;
}

JpsTables buildTables() {
  JpsTables t;
  const uint32_t centre = 1u << detail::kCentreBit;
  for (int b = 0; b < detail::kNumBlockBits; ++b) {
    if (b == detail::kCentreBit) continue;
    t.move_req[b] = requirementFrom(Vec3i::Zero(), jps::bitOffset(b));
  }
  for (int db = 0; db < detail::kNumBlockBits; ++db) {
    if (db == detail::kCentreBit) continue;
    const Vec3i d = jps::bitOffset(db);
    JpsDirTable& dt = t.dir[db];
    dt.rank = rankOf(d);
    // Free by construction: the parent and every voxel its move into the centre needed.
    const uint32_t known_free = requirementFrom(-d, d) | (1u << jps::cellBit(-d));
    AltSearch search;
    for (int eb = 0; eb < detail::kNumBlockBits; ++eb) {
      const Vec3i e = jps::bitOffset(eb);
      search.C[eb] = d.cast<double>().norm() + e.cast<double>().norm();
      search.ref[eb] = {rankOf(d), rankOf(e)};
      search.max_len = std::max(search.max_len, search.C[eb]);
    }
    std::vector<int> seq;
    search.run(-d, 0.0, 0, 1u << jps::cellBit(-d), seq);
    for (int eb = 0; eb < detail::kNumBlockBits; ++eb) {
      if (eb == detail::kCentreBit) continue;
      const Vec3i e = jps::bitOffset(eb);
      if (isNatural(d, e)) {
        dt.natural |= 1u << eb;
        if (e != d) dt.sub_dirs.push_back(eb);
        continue;
      }
      if (e == -d) continue;  // back to the parent: never useful
      JpsRule rule;
      rule.e_bit = eb;
      rule.legal = t.move_req[eb] & ~centre;
      for (uint32_t a : search.found[eb]) rule.alts.push_back(a & ~centre);
      rule.alts = minimalSets(rule.alts);
      bool never = false;  // an alternative that is always available when e is legal
      for (uint32_t a : rule.alts)
        if ((a & ~(rule.legal | known_free)) == 0) never = true;
      if (!never) dt.rules.push_back(rule);
    }
    std::stable_sort(dt.sub_dirs.begin(), dt.sub_dirs.end(), [](int a, int b) {
      return rankOf(jps::bitOffset(a)) < rankOf(jps::bitOffset(b));
    });
    dt.filter_shift = d.x() + 3 * d.y() + 9 * d.z();
    if (dt.rank == 1)
      for (int qb = 0; qb < detail::kNumBlockBits; ++qb)
        if (jps::bitOffset(qb).dot(d) == -1) dt.filter_src |= 1u << qb;
    if (dt.rank == 2) {
      int w = 0;
      while (d(w) != 0) ++w;
      for (int qb = 0; qb < detail::kNumBlockBits; ++qb) {
        const Vec3i q = jps::bitOffset(qb);
        if (q(w) == -1) dt.layer_lo |= 1u << qb;
        if (q(w) == 1) dt.layer_hi |= 1u << qb;
      }
    }
  }
  t.flatten();
  return t;
}
}  // namespace

namespace detail {
void JpsTables::flatten() {
  flat_rules.clear();
  flat_alts.clear();
  for (int d = 0; d < kNumBlockBits; ++d) {
    rule_begin[d] = static_cast<uint16_t>(flat_rules.size());
    for (const JpsRule& r : dir[d].rules) {
      flat_rules.push_back({r.legal, static_cast<uint16_t>(flat_alts.size()),
                            static_cast<uint16_t>(r.alts.size()), 1u << r.e_bit});
      flat_alts.insert(flat_alts.end(), r.alts.begin(), r.alts.end());
    }
  }
  rule_begin[kNumBlockBits] = static_cast<uint16_t>(flat_rules.size());
  if (flat_alts.size() > 0xFFFF) throw std::logic_error("JPS tables: too many alternatives");
}

const JpsTables& jpsTables() {
  static const JpsTables tables = buildTables();
  return tables;
}
}  // namespace detail

namespace jps {
Vec3i bitOffset(int bit) { return Vec3i(bit % 3 - 1, (bit / 3) % 3 - 1, bit / 9 - 1); }

uint32_t moveRequirement(const Vec3i& e) {
  if (!inBlock(e) || e == Vec3i::Zero()) return 0;
  return detail::jpsTables().move_req[cellBit(e)];
}

uint32_t naturalSuccessors(const Vec3i& d) {
  if (!inBlock(d) || d == Vec3i::Zero()) return 0;
  return detail::jpsTables().dir[cellBit(d)].natural;
}

uint32_t forcedSuccessors(const Vec3i& d, uint32_t blocked) {
  if (!inBlock(d) || d == Vec3i::Zero()) return 0;
  return detail::jpsTables().forced(cellBit(d), blocked);
}

bool quickNoForced(const Vec3i& d, uint32_t blocked) {
  if (!inBlock(d) || d == Vec3i::Zero()) return false;
  return detail::jpsTables().quickNoForced(cellBit(d), blocked);
}
}  // namespace jps

}  // namespace quadplan
