// Internal: the grid search engine behind "astar" and "jps" (see astar.h / jps.h).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "jps_tables.h"
#include "quadplan/frontend/astar.h"

namespace quadplan::detail {

// Hidden: internal to the front-end library, so its calls bind locally (no PLT) and the small
// hot members (jumps, relax, heuristic) can be inlined; -fPIC alone forbids both.
class __attribute__((visibility("hidden"))) GridSearch {
 public:
  explicit GridSearch(bool use_jps);
  ~GridSearch();
  GridSearch(const GridSearch&) = delete;
  GridSearch& operator=(const GridSearch&) = delete;
  Result<Path> plan(const Problem& problem, const StopCondition& stop,
                    const GridSearchParams& params);

 private:
  enum class Outcome { kFound, kExhausted, kStopped, kLimit };
  enum class HeuristicKind { kEuclidean, kOctile, kBall };

  // --- map copies (rebuilt only when the map's fingerprint changes) ---
  void buildGrid(const VoxelGrid& map);
  void buildBytes(const VoxelGrid& map);  // A*
  uint64_t buildBits(const VoxelGrid& map);  // JPS; returns fingerprint(map)
  static uint64_t fingerprint(const VoxelGrid& map);
  int64_t padIndex(const Vec3i& ijk) const;  // unpadded voxel index -> padded linear index
  Vec3i padCoords(int64_t idx) const;        // padded linear index -> padded coordinates

  // Blocked mask of the 3x3x3 block around a voxel (bit layout of jps::cellBit).
  uint32_t gatherMaskBytes(int64_t idx) const {
    uint32_t m = 0;
    for (int b = 0; b < kNumBlockBits; ++b)
      m |= static_cast<uint32_t>(blocked_[idx + off_[b]]) << b;
    return m & ~(1u << kCentreBit);
  }
  // One unaligned 8-byte load per row from the byte holding voxel x - 1: its 3 bits sit at
  // bit offsets 0..9 of the load, so there is no word-straddling case and no branch (the x-rows'
  // candidate words follow their blocked words, so the load stays inside the buffer). The 9
  // rows are addressed from two strides (row, plane) rather than a table of offsets.
  // `row`: the x-row (in bytes) through c; x: c's x coordinate.
  __attribute__((always_inline)) uint32_t gatherAt(const unsigned char* row, int x) const {
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "bit t of a word is in byte t / 8");
    const unsigned char* p = row + ((x - 1) >> 3);
    const int o = (x - 1) & 7;
    const uint64_t keep = 7ull << o;
    const int64_t R = row_bytes_x_, Z = plane_bytes_x_;
    auto ld = [keep](const unsigned char* q) {
      uint64_t w;
      std::memcpy(&w, q, sizeof w);
      return w & keep;
    };
    const uint64_t m = ld(p - Z - R) | ld(p - Z) << 3 | ld(p - Z + R) << 6 |  //
                       ld(p - R) << 9 | ld(p) << 12 | ld(p + R) << 15 |       //
                       ld(p + Z - R) << 18 | ld(p + Z) << 21 | ld(p + Z + R) << 24;
    return static_cast<uint32_t>(m >> o) & ~(1u << kCentreBit);
  }
  const unsigned char* xRowBytes(const Vec3i& c) const {
    return reinterpret_cast<const unsigned char*>(bits_[0].data()) +
           (static_cast<int64_t>(c.z()) * pdims_.y() + c.y()) * row_bytes_x_;
  }
  __attribute__((always_inline)) uint32_t gatherMaskBits(const Vec3i& c) const {
    return gatherAt(xRowBytes(c), c.x());
  }

  // --- goal and heuristic (identical for A* and JPS) ---
  bool inBall(const Vec3i& c) const {
    return (c.cast<double>() - target_).squaredNorm() <= tol_vox_ * tol_vox_;
  }
  bool isGoal(int64_t idx, const Vec3i& c) const {
    return heuristic_ == HeuristicKind::kBall ? inBall(c) : idx == goal_index_;
  }
  double heuristic(const Vec3i& c) const;

  // --- search ---
  Outcome search(int64_t start, const StopCondition& stop, int64_t max_expansions,
                 int64_t* reached);
  void expandAStar(int64_t v, const Vec3i& c);
  void expandJps(int64_t v, const Vec3i& c, double g, int incoming_dir);
  void relax(int64_t from, int64_t to, double g, int dir_bit, const Vec3i& to_coords);
  // Jumps from voxel x (padded coordinates c) along d; returns the number of steps to the jump
  // point, 0 if there is none.
  // m: the blocked mask at c (the caller has it already).
  int jump(int64_t x, const Vec3i& c, int d_bit, uint32_t m);
  int jumpStraight(const Vec3i& c, int d_bit);
  // Axis A, sign S: the row arithmetic folds (not inlined: the slow path of the planar loops).
  template <int A, int S>
  __attribute__((noinline)) int jumpStraightT(const Vec3i& c);
  int jumpDiagonal(int64_t x, const Vec3i& c, int d_bit, uint32_t m);  // rank 3
  // Rank 2, specialised per pair of axis sub-directions (axis A0 sign S0, then A1 S1, the
  // table's order): the two sub-jump tests per step are the inner loop of JPS on these maps,
  // and fixed axes and signs fold the row arithmetic. planar_fn_ holds the instance per
  // direction.
  template <int A0, int S0, int A1, int S1>
  int jumpPlanar(int64_t x, Vec3i c, int d_bit, uint32_t m);
  using PlanarFn = int (GridSearch::*)(int64_t, Vec3i, int, uint32_t);
  PlanarFn planar_fn_[kNumBlockBits] = {};
  template <int Code>
  static constexpr PlanarFn planarEntry();
  template <size_t... I>
  static std::array<PlanarFn, 36> planarTable(std::index_sequence<I...>);
  template <int A, int S>
  __attribute__((always_inline)) inline int straightQuickT(const Vec3i& c);
  // The same with the row located by the caller: its words `axis` (&bits_[A][row * stride])
  // and `ready` = (2 row + sign index) * words_[A] (the planar loop advances both per step).
  template <int A, int S>
  __attribute__((always_inline)) inline int straightQuickRowT(const Vec3i& c,
                                                              const uint64_t* axis,
                                                              int64_t ready);
  template <int A, int S>
  __attribute__((noinline)) int quickRestT(const Vec3i& c, const uint64_t* axis, int64_t ready,
                                           int w);
  // A diagonal direction's table entries in one place (the jump loops' per-step constants).
  struct DiagMove {
    uint32_t req = 0;                 // move requirement of the direction
    bool has_rules = false;           // any forced-neighbour rule at all
    uint32_t layer_lo = 0, layer_hi = 0;  // rank 2: quick filter layers
    int n_sub = 0;
    int sub[6] = {};                  // natural sub-directions, axis moves first
    uint32_t sub_req[6] = {};
    int sub_rank[6] = {};
  };
  DiagMove diag_move_[kNumBlockBits];

  const bool use_jps_;
  const JpsTables& tables_;

  Vec3i dims_ = Vec3i::Zero();   // map voxels
  Vec3i pdims_ = Vec3i::Zero();  // padded by one blocked voxel on every side: no bounds checks
  int64_t stride_y_ = 0, stride_z_ = 0;
  uint64_t map_fingerprint_ = 0;
  bool built_ = false;
  int64_t off_[kNumBlockBits] = {};  // linear offset of each block bit / direction
  Vec3i offset_[kNumBlockBits];
  double step_len_[kNumBlockBits] = {};

  // A*: one byte per padded voxel (1 = blocked).
  std::vector<uint8_t> blocked_;
  // JPS: per axis a, rows along a indexed by the two other padded coordinates (lower axis
  // fastest); each row holds 3 x words_[a] words (one cache line or two): the blocked bits (bit
  // t = voxel at coordinate t), then per direction (+, -) the candidate bits: bit t set where
  // one of the 8 rows around is blocked one step back (t - s) and free at t, i.e. where the ring
  // filter of jps.h fails. known_ holds per row and direction the candidates verified forced
  // (apart: touched only at candidates, the hot rows stay compact). Axis jumps test 64 voxels
  // at once.
  // Candidates are computed lazily per word (cand_ready_: one bit per row, direction and
  // word): most rows are never jumped along, and a diagonal's sub-jump test reads one word of
  // a row. The forced test depends on the voxel and the direction only and the map does not
  // change while the rows live, so each candidate is tested once: cleared when not forced,
  // marked when forced.
  std::vector<uint64_t> bits_[3];
  std::vector<uint64_t> known_[3];
  std::vector<uint64_t> cand_ready_[3];
  uint64_t* knownRow(int a, int sgn, int64_t row) {
    return &known_[a][(2 * row + sgn) * words_[a]];
  }
  // The candidate words of a row (valid where ensureCand() has run).
  uint64_t* candRow(int a, int sgn, int64_t row) {
    return &bits_[a][row * row_stride_[a] + words_[a] * (1 + sgn)];
  }
  void ensureCand(int a, int sgn, int64_t row, int w) {
    const int64_t i = (2 * row + sgn) * words_[a] + w;
    if (!((cand_ready_[a][i >> 6] >> (i & 63)) & 1u)) computeCandWord(a, sgn, row, w, i);
  }
  void computeCandWord(int a, int sgn, int64_t row, int w, int64_t ready_index);
  // y- and z-rows (a = 1, 2) are transposed from the x-rows per block of 64 rows sharing p2
  // (the coordinate other than x) and x / 64 = ib, when first read.
  std::vector<uint8_t> block_ready_[3];
  void ensureBlock(int a, int p2, int ib) {
    if (!block_ready_[a][static_cast<size_t>(p2) * words_[0] + ib]) fillBlock(a, p2, ib);
  }
  void fillBlock(int a, int p2, int ib);
  // Whether the axis jump from c along d_bit succeeds, decided from the current word when the
  // row holds no goal voxel: 0 if its first stop is blocked, 1 if it is a candidate verified
  // forced, -1 (undecided: run jumpStraight) otherwise. Lets diagonal jumps skip most
  // sub-jumps.
  __attribute__((always_inline)) inline int straightQuick(const Vec3i& c, int d_bit);
  int words_[3] = {0, 0, 0};
  int row_stride_[3] = {0, 0, 0};
  int64_t row_bytes_x_ = 0;    // bytes per x-row (row_stride_[0] words)
  int64_t plane_bytes_x_ = 0;  // bytes per plane of x-rows (pdims_.y() rows)
  struct AxisMove {
    int axis = 0, sign = 0, p1 = 0, p2 = 0;
  };
  AxisMove axis_move_[kNumBlockBits];

  // Per-voxel search state in one 16-byte record. `tag` holds (stamp << 8) | incoming
  // direction; stamp == run_ open, run_ + 1 closed, anything else unseen.
  struct Node {
    double g;
    uint32_t parent;
    uint32_t tag;
  };
  // JPS touches only jump points (thousands, not millions): an open-addressing table keyed by
  // the voxel index stays in cache where a 16-byte-per-voxel array (17 MB for the paper box)
  // misses on nearly every access. Entries of older searches are invalidated by generation.
  class NodeTable {
   public:
    void clear() {
      if (++gen_ == 0) {  // wrapped: forget everything
        for (Slot& e : slots_) e.gen = 0;
        gen_ = 1;
      }
      size_ = 0;
      if (slots_.empty()) rehash(1u << 12);
    }
    Node& get(uint32_t key) {
      for (size_t i = slot(key);; i = (i + 1) & mask_) {
        Slot& e = slots_[i];
        if (e.gen != gen_) {
          if (2 * (size_ + 1) > slots_.size()) {
            rehash(2 * slots_.size());
            return get(key);
          }
          e.gen = gen_;
          e.key = key;
          e.node = Node{0.0, 0, 0};
          ++size_;
          return e.node;
        }
        if (e.key == key) return e.node;
      }
    }

    // The table is larger than the L2 cache share it gets, and a probe of a voxel relaxed
    // much earlier misses: the search announces the keys it will probe next.
    void prefetch(uint32_t key) const {
      if (!slots_.empty()) __builtin_prefetch(&slots_[slot(key)]);
    }

   private:
    // Generation, key and value in one 24-byte slot: a probe touches one cache line.
    struct Slot {
      uint32_t gen = 0, key = 0;
      Node node{0.0, 0, 0};
    };
    // Fibonacci hashing (the product's top bits): a 32-bit product masked to its low bits
    // depends only on the key's low bits, so keys equal modulo the capacity collided.
    static size_t slotOf(uint32_t key, int shift) {
      return static_cast<size_t>((static_cast<uint64_t>(key) * 0x9E3779B97F4A7C15ull) >> shift);
    }
    size_t slot(uint32_t key) const { return slotOf(key, shift_); }
    void rehash(size_t capacity) {
      std::vector<Slot> slots(capacity);
      const size_t mask = capacity - 1;
      const int shift = 64 - __builtin_ctzll(capacity);
      for (const Slot& e : slots_) {
        if (e.gen != gen_) continue;
        size_t j = slotOf(e.key, shift);
        while (slots[j].gen == gen_) j = (j + 1) & mask;
        slots[j] = e;
      }
      slots_.swap(slots);
      mask_ = mask;
      shift_ = shift;
    }
    std::vector<Slot> slots_;
    uint32_t gen_ = 0;
    size_t size_ = 0, mask_ = 0;
    int shift_ = 64;
  };
  std::vector<Node> nodes_;  // A*: flat, indexed by padded voxel index
  NodeTable table_;          // JPS
  // Like the bit rows, a destroyed instance's table goes to the next one on its thread: the
  // pipeline makes one per episode, and growing a fresh table (4 096 to ~32 000 slots) cost
  // rehashes and page faults in every episode.
  static std::vector<NodeTable>& tablePool();
  uint32_t run_ = 0;
  Node& node(int64_t v) { return use_jps_ ? table_.get(static_cast<uint32_t>(v)) : nodes_[v]; }

  // The coordinates travel with the entry: recomputing them from the index took three 64-bit
  // divisions per expansion.
  struct HeapEntry {
    double f;
    double g;
    uint32_t idx;
    int32_t x, y, z;
  };
  std::vector<HeapEntry> heap_;

  HeuristicKind heuristic_ = HeuristicKind::kEuclidean;
  Vec3 target_ = Vec3::Zero();  // padded voxel coordinates (voxel centres are integers)
  double tol_vox_ = 0.0;
  Vec3i goal_pad_ = Vec3i::Zero();
  int64_t goal_index_ = -1;

  int64_t expansions_ = 0, pushes_ = 0, jump_steps_ = 0;
};

}  // namespace quadplan::detail
