// 3-D jump point search ("jps"): the graph, goal rule, post-processing and statistics of
// astar.h, searched with jump points.
//
// Pruning rule (Harabor & Grastien's local dominance rule, generalised to 3-D and to the
// no-squeeze move rule of astar.h, with canonical tie-breaking): a node x was reached from its
// parent p = x - d. Natural successors are the moves e whose non-zero components are a subset
// of d's, with the same signs (d itself; for a 2-D diagonal also its 2 axis moves; for a 3-D
// diagonal also its 3 planar diagonals and 3 axis moves). Any other neighbour n = x + e is
// *forced* iff the move x -> n is legal and no path from p to n inside the 3x3x3 block around
// x that avoids x is better than p -> x -> n, where "better" means shorter, or equally long
// with a lexicographically larger sequence of move ranks (rank = number of non-zero
// components: 3-D diagonals before planar diagonals before axis moves, the canonical order
// under which every obstacle-free optimal path is unique). The alternative paths and the
// blocked voxels that defeat each of them are enumerated once per direction when the tables
// are built, so the rule is derived, not hand-written, for all 26 directions; the unit tests
// check hand-derived cases direction by direction, symmetry, and equality with A* on random
// maps.
//
// Consequences of the derivation (asserted by the tests): 3-D diagonal moves never have forced
// neighbours (as planar diagonals in 2-D without corner cutting), planar diagonals only
// off-plane ones, axis moves up to 16.
//
// Jumping: from x in direction d, step until the move is illegal (no successor), the voxel is a
// goal voxel, it has a forced neighbour, or (for diagonals) a jump along one of its natural
// sub-directions succeeds. Forced-neighbour evaluation is skipped when a cheap, sound filter
// proves there is none (tested): for axis moves, every voxel blocked beside p is also blocked
// beside x (the ring test of the inner loop); for planar diagonals, the two off-plane layers
// of the block are each all free or all blocked.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "quadplan/frontend/astar.h"

namespace quadplan {

namespace jps {
// Bit of offset (dx, dy, dz) in {-1,0,1}^3 inside a 27-bit 3x3x3 block mask; the centre is
// bit 13. Block masks have a bit set for every *blocked* voxel. Direction sets use the same
// bits (bit of the offset e).
constexpr int cellBit(int dx, int dy, int dz) { return (dz + 1) * 9 + (dy + 1) * 3 + (dx + 1); }
inline int cellBit(const Vec3i& e) { return cellBit(e.x(), e.y(), e.z()); }
Vec3i bitOffset(int bit);

// Voxels (block bits) that must be free to move from the centre by e (no-squeeze rule).
uint32_t moveRequirement(const Vec3i& e);
// Natural successor directions after a move by d (set of direction bits).
uint32_t naturalSuccessors(const Vec3i& d);
// Forced successor directions at the centre voxel, reached by a move by d, given the blocked
// mask of its 3x3x3 block (the parent voxel and the voxels its move needed must be free).
uint32_t forcedSuccessors(const Vec3i& d, uint32_t blocked);
// Sound shortcut: true only if forcedSuccessors(d, blocked) is empty.
bool quickNoForced(const Vec3i& d, uint32_t blocked);
// The JPS grid build's row packing: bit i of out[i / 64] = (src[i] != 0) for n occupancy
// bytes of 0 / 1 (VoxelGrid's invariant); out holds (n + 63) / 64 words. kAuto is the build's
// choice (AVX2 where the CPU has it, then SSE2); the others force one path so the tests can
// compare them. Returns false if the forced path is not available here.
enum class PackPath { kAuto, kAvx2, kSse2, kScalar };
bool packOccupancyRow(const uint8_t* src, int n, uint64_t* out, PackPath path);
}  // namespace jps

class JpsFrontEnd : public FrontEnd {
 public:
  JpsFrontEnd();
  ~JpsFrontEnd() override;
  std::string name() const override { return "jps"; }
  std::string configure(const std::string& yaml) override;
  std::string paramsYaml() const override;
  std::vector<ParamInfo> paramInfo() const override;
  Result<Path> plan(const Problem& problem, const StopCondition& stop) override;

  const GridSearchParams& params() const { return params_; }
  void setParams(const GridSearchParams& p) { params_ = p; }

 private:
  GridSearchParams params_;
  std::unique_ptr<detail::GridSearch> search_;  // buffers reused between calls
};

}  // namespace quadplan
