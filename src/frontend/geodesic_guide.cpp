#include "geodesic_guide.h"

#include <cmath>
#include <limits>
#include <queue>

namespace quadplan::detail {

namespace {
// Worst ratio of the 26-connected grid metric to the Euclidean length (a direction such as
// (2, 1, 0) costs sqrt2 + 1 = 2.414 vs sqrt5 = 2.236 cell lengths).
constexpr double kMetricExcess = 1.08;
}  // namespace

bool GeodesicGuide::build(const VoxelGrid& map, const Vec3& goal, int factor,
                          const StopCondition& stop) {
  dist_.clear();
  factor = std::max(1, factor);
  const Vec3i fd = map.dims();
  dims_ = Vec3i((fd.x() + factor - 1) / factor, (fd.y() + factor - 1) / factor,
                (fd.z() + factor - 1) / factor);
  origin_ = map.origin();
  cell_ = map.resolution() * factor;
  const int64_t n = static_cast<int64_t>(dims_.x()) * dims_.y() * dims_.z();
  std::vector<uint8_t> free(n, 0);
  // In the map's memory order (x fastest): one pass over the occupancy bytes.
  const uint8_t* occ = map.data().data();
  for (int k = 0; k < fd.z(); ++k) {
    if (stop.shouldStop()) return false;
    for (int j = 0; j < fd.y(); ++j) {
      const uint8_t* row = occ + (static_cast<int64_t>(k) * fd.y() + j) * fd.x();
      const int64_t base = static_cast<int64_t>(j / factor) * dims_.z() + k / factor;
      for (int i = 0; i < fd.x(); ++i)
        if (!row[i]) free[static_cast<int64_t>(i / factor) * dims_.y() * dims_.z() + base] = 1;
    }
  }
  std::vector<float> dist(n, std::numeric_limits<float>::infinity());
  const int64_t g = cellOf(goal);
  if (g < 0 || !free[g]) {
    dist_ = std::move(dist);
    return true;
  }
  struct Nb {
    int dx, dy, dz;
    float w;
  };
  std::vector<Nb> nbs;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz)
        if (dx || dy || dz)
          nbs.push_back({dx, dy, dz, static_cast<float>(cell_ * std::sqrt(dx * dx + dy * dy + dz * dz))});
  using E = std::pair<float, int64_t>;
  std::priority_queue<E, std::vector<E>, std::greater<E>> open;
  dist[g] = 0.0f;
  open.push({0.0f, g});
  int64_t pops = 0;
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > dist[c]) continue;
    if ((++pops & 4095) == 0 && stop.shouldStop()) return false;
    const int i = static_cast<int>(c / (static_cast<int64_t>(dims_.y()) * dims_.z()));
    const int j = static_cast<int>((c / dims_.z()) % dims_.y());
    const int k = static_cast<int>(c % dims_.z());
    for (const Nb& nb : nbs) {
      const int a = i + nb.dx, b = j + nb.dy, e = k + nb.dz;
      if (a < 0 || b < 0 || e < 0 || a >= dims_.x() || b >= dims_.y() || e >= dims_.z()) continue;
      const int64_t m = (static_cast<int64_t>(a) * dims_.y() + b) * dims_.z() + e;
      if (!free[m] || d + nb.w >= dist[m]) continue;
      dist[m] = d + nb.w;
      open.push({dist[m], m});
    }
  }
  dist_ = std::move(dist);
  return true;
}

int64_t GeodesicGuide::cellOf(const Vec3& p) const {
  const Vec3 q = (p - origin_) / cell_;
  const int i = static_cast<int>(std::floor(q.x())), j = static_cast<int>(std::floor(q.y())),
            k = static_cast<int>(std::floor(q.z()));
  if (i < 0 || j < 0 || k < 0 || i >= dims_.x() || j >= dims_.y() || k >= dims_.z()) return -1;
  return (static_cast<int64_t>(i) * dims_.y() + j) * dims_.z() + k;
}

Vec3 GeodesicGuide::centre(int64_t c) const {
  const int64_t i = c / (static_cast<int64_t>(dims_.y()) * dims_.z());
  const int64_t j = (c / dims_.z()) % dims_.y(), k = c % dims_.z();
  return origin_ + cell_ * Vec3(i + 0.5, j + 0.5, k + 0.5);
}

double GeodesicGuide::lowerBound(const Vec3& p) const {
  const int64_t c = cellOf(p);
  if (c < 0 || dist_.empty()) return std::numeric_limits<double>::infinity();
  const double d = dist_[c];
  if (!std::isfinite(d)) return d;
  // Start and goal may sit anywhere in their cells: one cell diagonal each way.
  return std::max(0.0, d / kMetricExcess - 2.0 * std::sqrt(3.0) * cell_);
}

std::vector<Vec3> GeodesicGuide::pathFrom(const Vec3& p) const {
  std::vector<Vec3> out;
  int64_t c = cellOf(p);
  if (c < 0 || dist_.empty() || !std::isfinite(dist_[c])) return out;
  out.push_back(centre(c));
  while (dist_[c] > 0.0f) {
    const int64_t i = c / (static_cast<int64_t>(dims_.y()) * dims_.z());
    const int64_t j = (c / dims_.z()) % dims_.y(), k = c % dims_.z();
    int64_t best = c;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const int64_t a = i + dx, b = j + dy, e = k + dz;
          if (a < 0 || b < 0 || e < 0 || a >= dims_.x() || b >= dims_.y() || e >= dims_.z())
            continue;
          const int64_t m = (a * dims_.y() + b) * dims_.z() + e;
          if (dist_[m] < dist_[best]) best = m;
        }
    if (best == c) break;  // cannot happen on a Dijkstra field; guards the loop
    c = best;
    out.push_back(centre(c));
  }
  return out;
}

bool VoxelRoute::build(const VoxelGrid& map, const Vec3& goal, double tolerance,
                       const StopCondition& stop, double max_seconds) {
  const StopCondition cap = StopCondition::afterSeconds(max_seconds, stop.clock());
  map_ = &map;
  goal_ = goal;
  const Vec3i n = map.dims();
  // Hop counts on a copy padded by one blocked layer (kBlocked): the fill needs no bounds
  // checks and no index arithmetic beyond the six offsets.
  const int px = n.x() + 2, py = n.y() + 2, pz = n.z() + 2;
  sy_ = px;
  sz_ = static_cast<int64_t>(px) * py;
  hops_.assign(static_cast<size_t>(sz_) * pz, kBlocked);
  const uint8_t* occ = map.data().data();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j) {
      const uint8_t* src = occ + (static_cast<int64_t>(k) * n.y() + j) * n.x();
      int32_t* dst = &hops_[(k + 1) * sz_ + (j + 1) * sy_ + 1];
      for (int i = 0; i < n.x(); ++i) dst[i] = src[i] ? kBlocked : kUnseen;
    }
  std::vector<int64_t> queue;
  queue.reserve(1 << 16);
  {
    const double tol = std::max(0.0, tolerance);
    Vec3i lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo(a) = std::max(0, map.toIndex(goal - Vec3::Constant(tol))(a));
      hi(a) = std::min(n(a) - 1, map.toIndex(goal + Vec3::Constant(tol))(a));
    }
    const Vec3i g = map.inBounds(goal) ? map.toIndex(goal) : Vec3i(-1, -1, -1);
    for (int k = lo.z(); k <= hi.z(); ++k)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int i = lo.x(); i <= hi.x(); ++i) {
          const Vec3i c(i, j, k);
          if (map.occupied(c)) continue;
          if (c == g || (map.center(c) - goal).squaredNorm() <= tol * tol) {
            hops_[padded(c)] = 0;
            queue.push_back(padded(c));
          }
        }
  }
  const int64_t steps[6] = {1, -1, sy_, -sy_, sz_, -sz_};
  for (size_t head = 0; head < queue.size(); ++head) {
    if ((head & 65535) == 0 && (stop.shouldStop() || cap.expired())) {
      hops_.clear();  // not built()
      return false;
    }
    const int64_t v = queue[head];
    const int32_t h = hops_[v] + 1;
    for (int64_t d : steps) {
      const int64_t m = v + d;
      if (hops_[m] != kUnseen) continue;
      hops_[m] = h;
      queue.push_back(m);
    }
  }
  return true;
}

int64_t VoxelRoute::padded(const Vec3i& c) const {
  return (c.z() + 1) * sz_ + (c.y() + 1) * sy_ + c.x() + 1;
}

int32_t VoxelRoute::hops(const Vec3& p) const {
  if (!map_ || hops_.empty() || !map_->inBounds(p)) return -1;
  const int32_t h = hops_[padded(map_->toIndex(p))];
  return h >= 0 ? h : -1;
}

std::vector<int64_t> VoxelRoute::routeFrom(const Vec3& p, size_t max_len) const {
  std::vector<int64_t> out;
  if (hops(p) < 0) return out;
  Vec3i c = map_->toIndex(p);
  int64_t v = padded(c);
  out.push_back(map_->linear(c));
  const int64_t steps[6] = {-1, 1, -sy_, sy_, -sz_, sz_};
  const Vec3i unit[6] = {Vec3i(-1, 0, 0), Vec3i(1, 0, 0), Vec3i(0, -1, 0),
                         Vec3i(0, 1, 0),  Vec3i(0, 0, -1), Vec3i(0, 0, 1)};
  while (hops_[v] > 0 && out.size() < max_len) {
    // Among the steps down the hop count, the one most towards the goal: a staircase around
    // the straight line in open space rather than all of one axis first.
    const Vec3 to_goal = goal_ - map_->center(c);
    int best_step = -1;
    double best = -INFINITY;
    for (int s = 0; s < 6; ++s) {
      if (hops_[v + steps[s]] != hops_[v] - 1) continue;
      const double score = unit[s].cast<double>().dot(to_goal);
      if (score > best) {
        best = score;
        best_step = s;
      }
    }
    if (best_step < 0) break;  // cannot happen on a BFS field; guards the loop
    v += steps[best_step];
    c += unit[best_step];
    out.push_back(map_->linear(c));
  }
  return out;
}

double routeLowerBound(const VoxelRoute& route, const Vec3& p, const VoxelGrid& map) {
  const int32_t h = route.hops(p);
  if (h < 0) return std::numeric_limits<double>::infinity();
  // A path of length L crosses at most sqrt 3 L / res + 3 voxel faces; the end point within
  // the tolerance may lie in a voxel next to the goal region (centres within it): slack of 4.
  constexpr int kSlack = 4;
  return std::max(0, h - kSlack) * map.resolution() / std::sqrt(3.0);
}

}  // namespace quadplan::detail
