#include "quadplan/backend/gcopter/problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "quadplan/backend/gcopter/geometry.h"

namespace quadplan {
namespace gcopter {

MinimizerReport minimize(const std::string& name, const Objective& f, Eigen::VectorXd* x,
                         const MinimizerOptions& options, const StopCondition& stop) {
  if (name == "ceres") return minimizeCeres(f, x, options, stop);
  return minimizeLbfgs(f, x, options, stop);
}

namespace {
// The axis-aligned box given by p's axis-aligned faces (infinite where it has none): a
// superset of p.
Box axisBounds(const Polytope& p) {
  const double inf = std::numeric_limits<double>::infinity();
  Box box{Vec3::Constant(-inf), Vec3::Constant(inf)};
  for (int f = 0; f < p.numFaces(); ++f)
    for (int d = 0; d < 3; ++d) {
      const double n = p.A(f, d);
      if (std::abs(n) < 1.0 - 1e-12) continue;
      if (n > 0.0) box.hi(d) = std::min(box.hi(d), p.b(f) / n);
      else box.lo(d) = std::max(box.lo(d), p.b(f) / n);
    }
  return box;
}

// The faces of p that cut into `box` or touch it (within 1e-7 m): every other face holds on
// all of the box, so it is redundant in p ∩ Q for any Q inside the box.
Polytope keepFacesCutting(const Polytope& p, const Box& box) {
  std::vector<int> keep;
  for (int f = 0; f < p.numFaces(); ++f) {
    double top = -p.b(f);
    for (int d = 0; d < 3; ++d) {
      const double n = p.A(f, d);
      if (n != 0.0) top += n * (n > 0.0 ? box.hi(d) : box.lo(d));
    }
    if (!(top <= -1e-7)) keep.push_back(f);  // an infinite side keeps the face
  }
  Polytope out;
  out.A.resize(static_cast<int>(keep.size()), 3);
  out.b.resize(static_cast<int>(keep.size()));
  for (size_t i = 0; i < keep.size(); ++i) {
    out.A.row(static_cast<int>(i)) = p.A.row(keep[i]);
    out.b(static_cast<int>(i)) = p.b(keep[i]);
  }
  return out;
}

bool finiteState(const State& s) {
  return s.pos.allFinite() && s.vel.allFinite() && s.acc.allFinite();
}
}  // namespace

// Vertices of P_a ∩ P_b (input indices), each pair enumerated once. The overlap takes the
// closing box from P_a only: a second copy doubled the O(m^3) enumeration's work for the same
// vertices, found in the same order.
class GcopterProblem::OverlapCache {
 public:
  OverlapCache(const std::vector<Polytope>& closed, const std::vector<Polytope>& input,
               double vertex_tol)
      : closed_(closed), input_(input), vertex_tol_(vertex_tol) {}
  const Result<Eigen::Matrix3Xd>& get(int a, int b) {
    auto it = cache_.find({a, b});
    if (it != cache_.end()) return it->second;
    // Faces of one polytope that hold on the other's axis-aligned bounds are redundant in the
    // overlap; dropping them first cut the enumeration's faces from 48 to 36 on maze
    // corridors (the same vertices: the faces that bound `both` are kept, so the reduced set
    // lies in it, where the dropped faces hold).
    const Box ba = axisBounds(closed_[a]), bb = axisBounds(closed_[b]);
    const Box both{ba.lo.cwiseMax(bb.lo), ba.hi.cwiseMin(bb.hi)};
    const Polytope reduced =
        intersect(keepFacesCutting(closed_[a], both), keepFacesCutting(input_[b], both));
    return cache_.emplace(std::make_pair(a, b), enumerateVertices(reduced, vertex_tol_))
        .first->second;
  }

 private:
  const std::vector<Polytope>& closed_;
  const std::vector<Polytope>& input_;
  double vertex_tol_;
  std::map<std::pair<int, int>, Result<Eigen::Matrix3Xd>> cache_;
};

Result<bool> GcopterProblem::setup(const BackEndInput& in, const GcopterParams& params,
                                   const StopCondition& stop) {
  params_ = params;
  Result<bool> r = checkInput(in);
  if (!r.ok()) return r;
  start_ = in.start;
  goal_ = in.goal;
  closePolytopes(in);
  r = checkEndpoints();
  if (!r.ok()) return r;
  setupPenalties(in);
  OverlapCache overlaps(polys_, in.corridor.polytopes, params_.vertex_tol);
  for (int i = 0; i + 1 < n_; ++i) {
    const auto& v = overlaps.get(i, i + 1);
    if (v.ok()) continue;
    std::ostringstream os;
    os << "gcopter: polytopes " << i << " and " << i + 1;
    if (v.status == Status::kInfeasible) {
      os << " do not overlap";
    } else {
      os << ": " << v.message;
    }
    return Result<bool>::failure(
        v.status == Status::kInfeasible ? Status::kInfeasible : Status::kInvalidInput, os.str());
  }
  std::vector<Vec3> path;
  Eigen::VectorXd xi;
  r = shortestPathAndPrune(&overlaps, stop, &path, &xi);
  if (!r.ok()) return r;
  r = layoutPieces(path, xi, stop);
  if (!r.ok()) return r;
  Eigen::Matrix3d head, tail;
  head << start_.pos, start_.vel, start_.acc;
  tail << goal_.pos, goal_.vel, goal_.acc;
  minco_.reset(head, tail, m_);
  return Result<bool>::success(true);
}

Result<bool> GcopterProblem::checkInput(const BackEndInput& in) {
  using R = Result<bool>;
  const auto& polys = in.corridor.polytopes;
  n_ = static_cast<int>(polys.size());
  if (n_ == 0) return R::failure(Status::kInvalidInput, "gcopter: empty corridor");
  if (!finiteState(in.start) || !finiteState(in.goal))
    return R::failure(Status::kInvalidInput, "gcopter: start/goal state is not finite");
  if (!(in.limits.v_max > 0.0) || !std::isfinite(in.limits.v_max))
    return R::failure(Status::kInvalidInput, "gcopter: v_max must be positive");
  for (int i = 0; i < n_; ++i) {
    const Polytope& p = polys[i];
    if (p.numFaces() == 0 || p.A.rows() != p.b.size() || !p.A.allFinite() || !p.b.allFinite())
      return R::failure(Status::kInvalidInput,
                        "gcopter: polytope " + std::to_string(i) + " is empty or not finite");
  }
  return R::success(true);
}

void GcopterProblem::closePolytopes(const BackEndInput& in) {
  // Box that closes unbounded cells: everything the problem mentions plus a margin.
  Box box{start_.pos.cwiseMin(goal_.pos), start_.pos.cwiseMax(goal_.pos)};
  for (const Vec3& p : in.reference.positions) {
    if (!p.allFinite()) continue;
    box.lo = box.lo.cwiseMin(p);
    box.hi = box.hi.cwiseMax(p);
  }
  if (in.map) {
    box.lo = box.lo.cwiseMin(in.map->box().lo);
    box.hi = box.hi.cwiseMax(in.map->box().hi);
  }
  box.lo.array() -= params_.bounding_margin;
  box.hi.array() += params_.bounding_margin;
  polys_.clear();
  for (const Polytope& p : in.corridor.polytopes) polys_.push_back(clipToBox(p, box));
}

Result<bool> GcopterProblem::checkEndpoints() const {
  const double vs = polys_.front().violation(start_.pos);
  const double vg = polys_.back().violation(goal_.pos);
  std::ostringstream os;
  if (vs > params_.endpoint_tol) {
    os << "gcopter: start lies " << vs << " m outside the first polytope";
  } else if (vg > params_.endpoint_tol) {
    os << "gcopter: goal lies " << vg << " m outside the last polytope";
  } else {
    return Result<bool>::success(true);
  }
  return Result<bool>::failure(Status::kInfeasible, os.str());
}

void GcopterProblem::setupPenalties(const BackEndInput& in) {
  pen_ = PenaltySetup();
  pen_.samples = params_.samples_per_piece;
  pen_.smoothing = params_.smoothing;
  pen_.w_corridor = params_.weight_corridor;
  pen_.w_speed = params_.weight_speed;
  pen_.w_thrust = params_.weight_thrust;
  pen_.w_body_rate = params_.weight_body_rate;
  pen_.w_tilt = params_.weight_tilt;
  pen_.v_max = in.limits.v_max;
  pen_.thrust_min = std::max(params_.min_thrust, in.vehicle.minTotalThrust());
  pen_.thrust_max = in.vehicle.maxTotalThrust();
  pen_.body_rate_max = params_.max_body_rate;
  pen_.tilt_max = params_.max_tilt;
  pen_.vehicle = in.vehicle;
}

// Shortest path through the overlaps of the kept polytopes; polytopes the path crosses for
// less than prune_length are dropped when their neighbours overlap (or, at the ends, when the
// start/goal lies in the neighbour), and the path is recomputed. Dropping a polytope only
// shrinks the region the trajectory may use, and removes near-zero-length pieces that make
// the problem very stiff. Leaves polys_ and overlap_vertices_ to the kept polytopes.
Result<bool> GcopterProblem::shortestPathAndPrune(OverlapCache* overlaps,
                                                  const StopCondition& stop,
                                                  std::vector<Vec3>* path, Eigen::VectorXd* xi) {
  std::vector<int> kept(n_);
  for (int i = 0; i < n_; ++i) kept[i] = i;
  const std::vector<Polytope> all_polys = polys_;
  std::map<std::pair<int, int>, Eigen::VectorXd> warm;  // overlap coordinates of the last pass
  init_report_ = MinimizerReport();
  init_report_.status = MinimizerStatus::kConverged;
  pruned_ = 0;
  while (true) {
    n_ = static_cast<int>(kept.size());
    overlap_vertices_.clear();
    overlap_offset_.clear();
    int overlap_dim = 0;
    for (int i = 0; i + 1 < n_; ++i) {
      overlap_offset_.push_back(overlap_dim);
      overlap_vertices_.push_back(overlaps->get(kept[i], kept[i + 1]).value);
      overlap_dim += static_cast<int>(overlap_vertices_.back().cols());
    }
    xi->resize(overlap_dim);
    for (int i = 0; i + 1 < n_; ++i) {
      const int k = static_cast<int>(overlap_vertices_[i].cols());
      auto it = warm.find({kept[i], kept[i + 1]});
      xi->segment(overlap_offset_[i], k) =
          it != warm.end() ? it->second : centroidSphereCoords(k);
    }
    if (overlap_dim > 0) {
      MinimizerOptions o;
      o.memory = params_.init_lbfgs_memory;
      o.max_iterations = params_.max_iterations;
      o.rel_cost_tol = params_.init_rel_cost_tol;
      o.past = params_.lbfgs_past;
      const Objective f = [this](const Eigen::VectorXd& z, Eigen::VectorXd* g) {
        return pathLength(z, g);
      };
      const MinimizerReport rep = minimize(params_.optimizer, f, xi, o, stop);
      init_report_.iterations += rep.iterations;
      init_report_.evaluations += rep.evaluations;
      init_report_.status = rep.status;
      if (rep.status == MinimizerStatus::kStopped)
        return Result<bool>::failure(stop.cancelled() ? Status::kCancelled : Status::kTimeout,
                                     "gcopter: stopped during the initial guess");
    }
    path->assign(1, start_.pos);
    for (int i = 0; i + 1 < n_; ++i) {
      const int k = static_cast<int>(overlap_vertices_[i].cols());
      path->push_back(sphereToHull(overlap_vertices_[i], xi->segment(overlap_offset_[i], k)));
      warm[{kept[i], kept[i + 1]}] = xi->segment(overlap_offset_[i], k);
    }
    path->push_back(goal_.pos);
    if (!(params_.prune_length > 0.0) || n_ < 2) break;
    // Candidates, shortest crossing first; non-adjacent ones can go in the same pass because
    // each one's neighbours stay.
    std::vector<std::pair<double, int>> cand;
    for (int i = 0; i < n_; ++i) {
      const double len = ((*path)[i + 1] - (*path)[i]).norm();
      if (len < params_.prune_length) cand.emplace_back(len, i);
    }
    std::sort(cand.begin(), cand.end());
    std::vector<bool> drop(n_, false);
    int dropped = 0;
    for (const auto& c : cand) {
      const int i = c.second;
      if ((i > 0 && drop[i - 1]) || (i + 1 < n_ && drop[i + 1])) continue;
      if (n_ - dropped < 2) break;
      bool ok;
      if (i == 0) {
        ok = all_polys[kept[1]].violation(start_.pos) <= params_.endpoint_tol;
      } else if (i == n_ - 1) {
        ok = all_polys[kept[n_ - 2]].violation(goal_.pos) <= params_.endpoint_tol;
      } else {
        ok = overlaps->get(kept[i - 1], kept[i + 1]).ok();
      }
      if (ok) {
        drop[i] = true;
        ++dropped;
      }
    }
    if (dropped == 0) break;
    std::vector<int> next;
    for (int i = 0; i < n_; ++i)
      if (!drop[i]) next.push_back(kept[i]);
    kept.swap(next);
    pruned_ += dropped;
  }
  polys_.clear();
  for (int i : kept) polys_.push_back(all_polys[i]);
  return Result<bool>::success(true);
}

// Pieces per polytope, the waypoint layout, and the initial guess x0_.
Result<bool> GcopterProblem::layoutPieces(const std::vector<Vec3>& path,
                                          const Eigen::VectorXd& xi, const StopCondition& stop) {
  std::vector<int> split(n_, 1);
  poly_vertices_.assign(n_, Eigen::Matrix3Xd());
  for (int i = 0; i < n_; ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    if (std::isfinite(params_.max_piece_length))
      split[i] = 1 + static_cast<int>(std::floor(len / params_.max_piece_length));
    if (split[i] > 1) {
      auto v = enumerateVertices(polys_[i], params_.vertex_tol);
      if (!v.ok())
        return Result<bool>::failure(
            v.status == Status::kInfeasible ? Status::kInfeasible : Status::kInvalidInput,
            "gcopter: polytope " + std::to_string(i) + ": " + v.message);
      poly_vertices_[i] = std::move(v.value);
    }
  }
  m_ = 0;
  for (int s : split) m_ += s;
  piece_poly_.clear();
  piece_polys_.clear();
  waypoints_.clear();
  std::vector<Eigen::VectorXd> xi_init;
  std::vector<Vec3> points{start_.pos};  // start, interior waypoints, goal
  xi_dim_ = 0;
  auto add_waypoint = [&](const Eigen::Matrix3Xd* V, const Eigen::VectorXd& coords) {
    const int k = static_cast<int>(V->cols());
    waypoints_.push_back({V, m_ + xi_dim_, k});
    xi_dim_ += k;
    xi_init.push_back(coords);
    points.push_back(sphereToHull(*V, coords));
  };
  for (int i = 0; i < n_; ++i) {
    for (int s = 0; s < split[i]; ++s) {
      piece_poly_.push_back(i);
      // Penalised against the input faces: the closing box only makes the vertex
      // enumeration finite, it is no constraint, and its six faces were work at every sample.
      piece_polys_.push_back(polys_[i]);
      if (s + 1 < split[i]) {  // interior waypoint of P_i on the initial path segment
        const double frac = static_cast<double>(s + 1) / split[i];
        const Vec3 target = path[i] + frac * (path[i + 1] - path[i]);
        add_waypoint(&poly_vertices_[i], invertSphereToHull(poly_vertices_[i], target, stop));
      }
    }
    if (i + 1 < n_) {
      const int k = static_cast<int>(overlap_vertices_[i].cols());
      add_waypoint(&overlap_vertices_[i], xi.segment(overlap_offset_[i], k));
    }
  }
  points.push_back(goal_.pos);
  x0_.resize(numVariables());
  for (int j = 0; j < m_; ++j) {
    const double T =
        std::max((points[j + 1] - points[j]).norm() / (params_.init_speed_ratio * pen_.v_max),
                 params_.init_min_duration);
    x0_(j) = tauFromTime(T);
  }
  for (size_t w = 0; w < waypoints_.size(); ++w)
    x0_.segment(waypoints_[w].offset, waypoints_[w].k) = xi_init[w];
  return Result<bool>::success(true);
}

Eigen::VectorXd GcopterProblem::invertSphereToHull(const Eigen::Matrix3Xd& V, const Vec3& target,
                                                   const StopCondition& stop) const {
  const int k = static_cast<int>(V.cols());
  Eigen::VectorXd xi = centroidSphereCoords(k);
  const double w = params_.sphere_norm_weight;
  const Objective f = [&](const Eigen::VectorXd& z, Eigen::VectorXd* g) {
    const Vec3 d = sphereToHull(V, z) - target;
    g->setZero(k);
    sphereToHullGradient(V, z, 2.0 * d, *g);
    const double r = z.squaredNorm() - 1.0;
    *g += w * 4.0 * r * z;
    return d.squaredNorm() + w * r * r;
  };
  MinimizerOptions o;
  o.memory = params_.init_lbfgs_memory;
  o.max_iterations = params_.max_iterations;
  o.rel_cost_tol = params_.init_rel_cost_tol;
  o.past = params_.lbfgs_past;
  minimize(params_.optimizer, f, &xi, o, stop);
  return xi;
}

void GcopterProblem::decode(const Eigen::VectorXd& x, Eigen::Matrix3Xd* q,
                            Eigen::VectorXd* T) const {
  T->resize(m_);
  for (int j = 0; j < m_; ++j) (*T)(j) = timeFromTau(x(j));
  q->resize(3, m_ - 1);
  for (int j = 0; j + 1 < m_; ++j) {
    const Waypoint& w = waypoints_[j];
    q->col(j) = sphereToHull(*w.vertices, x.segment(w.offset, w.k));
  }
}

double GcopterProblem::pathLength(const Eigen::VectorXd& xi, Eigen::VectorXd* grad) const {
  const double eps2 = params_.init_length_smoothing * params_.init_length_smoothing;
  std::vector<Vec3> pts(n_ + 1);
  pts[0] = start_.pos;
  pts[n_] = goal_.pos;
  for (int i = 0; i + 1 < n_; ++i) {
    const int k = static_cast<int>(overlap_vertices_[i].cols());
    pts[i + 1] = sphereToHull(overlap_vertices_[i], xi.segment(overlap_offset_[i], k));
  }
  std::vector<Vec3> gp(n_ + 1, Vec3::Zero());
  double len = 0.0;
  for (int i = 0; i < n_; ++i) {
    const Vec3 d = pts[i + 1] - pts[i];
    const double l = std::sqrt(d.squaredNorm() + eps2);
    len += l;
    gp[i + 1] += d / l;
    gp[i] -= d / l;
  }
  grad->setZero(xi.size());
  for (int i = 0; i + 1 < n_; ++i) {
    const int k = static_cast<int>(overlap_vertices_[i].cols());
    const auto seg = xi.segment(overlap_offset_[i], k);
    sphereToHullGradient(overlap_vertices_[i], seg, gp[i + 1],
                         grad->segment(overlap_offset_[i], k));
    const double r = seg.squaredNorm() - 1.0;
    len += params_.sphere_norm_weight * r * r;
    grad->segment(overlap_offset_[i], k) += params_.sphere_norm_weight * 4.0 * r * seg;
  }
  return len;
}

double GcopterProblem::cost(const Eigen::VectorXd& x, Eigen::VectorXd* grad) {
  decode(x, &q_, &T_);
  grad->setZero(x.size());
  terms_ = CostTerms();
  if (!minco_.generate(q_, T_)) return std::numeric_limits<double>::infinity();
  gc_.setZero(6 * m_, 3);
  pT_.setConstant(m_, params_.time_weight);
  terms_.energy = minco_.energy();
  terms_.time = params_.time_weight * T_.sum();
  minco_.addEnergyGradient(&gc_, &pT_);
  addSampledPenalties(pen_, piece_polys_, minco_.coeffs(), T_, &gc_, &pT_, &terms_.penalty);
  minco_.propagateGradient(gc_, pT_, &gq_, &gT_);
  for (int j = 0; j < m_; ++j) (*grad)(j) = gT_(j) * dTimeDTau(x(j));
  for (int j = 0; j + 1 < m_; ++j) {
    const Waypoint& w = waypoints_[j];
    const auto seg = x.segment(w.offset, w.k);
    sphereToHullGradient(*w.vertices, seg, gq_.col(j), grad->segment(w.offset, w.k));
    const double r = seg.squaredNorm() - 1.0;
    terms_.norm += params_.sphere_norm_weight * r * r;
    grad->segment(w.offset, w.k) += params_.sphere_norm_weight * 4.0 * r * seg;
  }
  return terms_.total();
}

bool GcopterProblem::trajectory(const Eigen::VectorXd& x, Trajectory* out) {
  decode(x, &q_, &T_);
  if (!minco_.generate(q_, T_)) return false;
  *out = minco_.toTrajectory();
  return true;
}

}  // namespace gcopter
}  // namespace quadplan
