// The unconstrained GCOPTER problem over x = [tau_1..tau_M, xi_1, ..., xi_{M-1}]:
//   T_j = timeFromTau(tau_j),  q_j = sphereToHull(V_j, xi_j)
//   cost = ∫|jerk|^2 + rho ΣT + sampled penalties + w_n Σ(|xi_j|^2 - 1)^2,
// with the gradient chained: penalties -> (c, T) -> MINCO adjoint -> (q, T) -> (xi, tau).
//
// Pruning: polytopes that the initial shortest path crosses for less than prune_length are
// dropped first (see setup()).
// Pieces: polytope i gets n_i = 1 + floor(L_i / max_piece_length) pieces, L_i being the
// length of the initial shortest path inside it (GCOPTER's lengthPerPiece; n_i = 1 for the
// default infinite length). The waypoint between the last piece of P_i and the first of
// P_i+1 lives in the overlap P_i ∩ P_i+1 (V_j = its vertices); waypoints between pieces of
// the same polytope live in P_i itself (V_j = vertices of P_i). Every piece is penalised
// against the polytope it belongs to.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "quadplan/backend/backend.h"
#include "quadplan/backend/gcopter/lbfgs.h"
#include "quadplan/backend/gcopter/minco.h"
#include "quadplan/backend/gcopter/params.h"
#include "quadplan/backend/gcopter/penalty.h"

namespace quadplan {
namespace gcopter {

struct CostTerms {
  double energy = 0.0;  // ∫|jerk|^2 [m^2/s^5]
  double time = 0.0;    // rho ΣT
  double norm = 0.0;    // sphere-norm regulariser
  PenaltyTerms penalty;
  double total() const { return energy + time + norm + penalty.total(); }
};

class GcopterProblem {
 public:
  GcopterProblem() = default;
  GcopterProblem(const GcopterProblem&) = delete;  // waypoints point into own buffers
  GcopterProblem& operator=(const GcopterProblem&) = delete;

  // Checks the input, closes the polytopes with a bounding box, enumerates the overlap
  // vertices, computes the shortest path from start to goal through the overlaps (over the
  // overlap xi, with the chosen minimiser), allocates pieces and builds the initial guess
  // (durations from segment length and v_max). kInvalidInput for malformed input,
  // kInfeasible for empty overlaps or a start/goal outside its polytope, kTimeout /
  // kCancelled if `stop` fires.
  Result<bool> setup(const BackEndInput& input, const GcopterParams& params,
                     const StopCondition& stop = StopCondition());

  int pieces() const { return m_; }
  int polytopes() const { return n_; }  // after pruning
  int pruned() const { return pruned_; }
  int numVariables() const { return m_ + xi_dim_; }
  const std::vector<Eigen::Matrix3Xd>& overlapVertices() const { return overlap_vertices_; }
  // Polytope index of every piece.
  const std::vector<int>& piecePolytope() const { return piece_poly_; }
  PenaltySetup& penalty() { return pen_; }

  const Eigen::VectorXd& initialGuess() const { return x0_; }
  const MinimizerReport& initReport() const { return init_report_; }

  double cost(const Eigen::VectorXd& x, Eigen::VectorXd* grad);
  // Smoothed length of start -> overlap points -> goal, over the overlap coordinates only
  // (the init problem; xi has sum_i |V(P_i ∩ P_i+1)| entries).
  double pathLength(const Eigen::VectorXd& xi, Eigen::VectorXd* grad) const;
  void decode(const Eigen::VectorXd& x, Eigen::Matrix3Xd* q, Eigen::VectorXd* T) const;
  // MINCO trajectory of x; false if the linear system fails.
  bool trajectory(const Eigen::VectorXd& x, Trajectory* out);
  const CostTerms& lastTerms() const { return terms_; }

 private:
  class OverlapCache;
  // The steps of setup(), in order.
  Result<bool> checkInput(const BackEndInput& in);  // sets n_
  void closePolytopes(const BackEndInput& in);      // polys_ = input closed by the box
  Result<bool> checkEndpoints() const;              // start in the first, goal in the last
  void setupPenalties(const BackEndInput& in);
  Result<bool> shortestPathAndPrune(OverlapCache* overlaps, const StopCondition& stop,
                                    std::vector<Vec3>* path, Eigen::VectorXd* xi);
  Result<bool> layoutPieces(const std::vector<Vec3>& path, const Eigen::VectorXd& xi,
                            const StopCondition& stop);
  // xi with sphereToHull(V, xi) ~ target (least squares from the centroid coordinates).
  Eigen::VectorXd invertSphereToHull(const Eigen::Matrix3Xd& V, const Vec3& target,
                                     const StopCondition& stop) const;
  struct Waypoint {
    const Eigen::Matrix3Xd* vertices;  // points into overlap_vertices_ or poly_vertices_
    int offset;                        // of its xi within x
    int k;                             // number of vertices
  };
  GcopterParams params_;
  PenaltySetup pen_;
  int n_ = 0, m_ = 0, xi_dim_ = 0;  // polytopes, pieces, waypoint coordinates
  int pruned_ = 0;
  State start_, goal_;
  std::vector<Polytope> polys_;                     // closed by the bounding box
  std::vector<Eigen::Matrix3Xd> overlap_vertices_;  // P_i ∩ P_i+1: 3 x k_i
  std::vector<int> overlap_offset_;                 // offsets within the pathLength xi
  std::vector<Eigen::Matrix3Xd> poly_vertices_;     // P_i (only when pieces are split)
  std::vector<Waypoint> waypoints_;                 // M - 1 interior waypoints
  std::vector<int> piece_poly_;
  std::vector<Polytope> piece_polys_;  // polytope of each piece
  Eigen::VectorXd x0_;
  MinimizerReport init_report_;
  MincoS3 minco_;
  CostTerms terms_;
  // Scratch buffers reused by cost().
  Eigen::Matrix3Xd q_, gq_;
  Eigen::VectorXd T_, gT_, pT_;
  Eigen::MatrixX3d gc_;
};

// Runs the minimiser named by `name` ("lbfgs" or "ceres").
MinimizerReport minimize(const std::string& name, const Objective& f, Eigen::VectorXd* x,
                         const MinimizerOptions& options, const StopCondition& stop);

}  // namespace gcopter
}  // namespace quadplan
