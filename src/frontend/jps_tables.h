// Internal: JPS pruning tables derived at start-up from the local dominance rule (see jps.h).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace quadplan::detail {

constexpr int kCentreBit = 13;
constexpr int kNumBlockBits = 27;

// One candidate forced neighbour e of a direction d: forced iff `legal` has no blocked voxel
// and every alternative requirement set contains a blocked voxel.
struct JpsRule {
  int e_bit = 0;
  uint32_t legal = 0;
  std::vector<uint32_t> alts;
};

struct JpsDirTable {
  int rank = 0;          // non-zero components of d (0 for the unused centre slot)
  uint32_t natural = 0;  // natural successor directions
  std::vector<JpsRule> rules;
  std::vector<int> sub_dirs;  // natural sub-directions except d, axis moves first
  // Quick filter. Rank 1: every voxel of `filter_src` (the ring beside the parent) that is
  // blocked stays blocked when shifted by d (`filter_shift` = bit offset of d). Rank 2: the two
  // off-plane layers are each all free or all blocked. Rank 3: no rules at all.
  uint32_t filter_src = 0;
  int filter_shift = 0;
  uint32_t layer_lo = 0, layer_hi = 0;
};

struct JpsTables {
  std::array<uint32_t, kNumBlockBits> move_req{};  // no-squeeze requirement per direction
  std::array<JpsDirTable, kNumBlockBits> dir;

  // The rules of every direction flattened into two contiguous arrays (filled by flatten()):
  // forced() runs at every expansion and jump candidate, and chasing two levels of vectors
  // was most of its cost.
  struct FlatRule {
    uint32_t legal;
    uint16_t first_alt, n_alts;
    uint32_t e_mask;  // 1 << e_bit
  };
  std::vector<FlatRule> flat_rules;
  std::vector<uint32_t> flat_alts;
  std::array<uint16_t, kNumBlockBits + 1> rule_begin{};  // rules of d: [rule_begin[d], [d + 1])
  void flatten();

  uint32_t forced(int d_bit, uint32_t blocked) const {
    uint32_t out = 0;
    const FlatRule* r = flat_rules.data() + rule_begin[d_bit];
    const FlatRule* end = flat_rules.data() + rule_begin[d_bit + 1];
    const uint32_t* alts = flat_alts.data();
    for (; r != end; ++r) {
      if (r->legal & blocked) continue;
      bool pruned = false;
      for (const uint32_t *a = alts + r->first_alt, *ae = a + r->n_alts; a != ae; ++a)
        if ((*a & blocked) == 0) {
          pruned = true;
          break;
        }
      if (!pruned) out |= r->e_mask;
    }
    return out;
  }

  bool quickNoForced(int d_bit, uint32_t blocked) const {
    const JpsDirTable& t = dir[d_bit];
    if (t.rules.empty()) return true;
    if (t.rank == 2) {
      const uint32_t lo = blocked & t.layer_lo, hi = blocked & t.layer_hi;
      return (lo == 0 || lo == t.layer_lo) && (hi == 0 || hi == t.layer_hi);
    }
    const uint32_t src = blocked & t.filter_src;
    const uint32_t moved = t.filter_shift >= 0 ? src << t.filter_shift : src >> -t.filter_shift;
    return (moved & ~blocked) == 0;
  }
};

// Built once (thread-safe static).
const JpsTables& jpsTables();

}  // namespace quadplan::detail
