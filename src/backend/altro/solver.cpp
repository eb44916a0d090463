#include "quadplan/backend/altro/solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "quadplan/core/log.h"

namespace quadplan {
namespace altro {

namespace {
// Adds the thread CPU time of its scope to *acc (the PhaseTimes profile).
class PhaseClock {
 public:
  explicit PhaseClock(double* acc) : acc_(acc), t0_(clockSeconds(BudgetClock::kThreadCpu)) {}
  ~PhaseClock() { *acc_ += clockSeconds(BudgetClock::kThreadCpu) - t0_; }

 private:
  double* acc_;
  double t0_;
};
using Mat43 = Eigen::Matrix<double, 4, 3>;
// E(x)^T M for M with 13 rows: the quaternion rows mapped by G^T (E is identity elsewhere).
template <int C>
Eigen::Matrix<double, kNe, C> projectRows(const Mat43& G, const Eigen::Matrix<double, kNx, C>& M) {
  Eigen::Matrix<double, kNe, C> T;
  T.template topRows<3>() = M.template topRows<3>();
  T.template middleRows<3>(3) = G.transpose() * M.template middleRows<4>(kQ);
  T.template bottomRows<6>() = M.template bottomRows<6>();
  return T;
}
// M E(x) for M with 13 columns.
template <int R>
Eigen::Matrix<double, R, kNe> projectCols(const Eigen::Matrix<double, R, kNx>& M, const Mat43& G) {
  Eigen::Matrix<double, R, kNe> T;
  T.template leftCols<3>() = M.template leftCols<3>();
  T.template middleCols<3>(3) = M.template middleCols<4>(kQ) * G;
  T.template rightCols<6>() = M.template rightCols<6>();
  return T;
}
// Solves (L L^T) Y = B in place for a 4 x C block B, L the lower Cholesky factor (4 x 4) and
// Linv its inverse diagonal: fixed-size substitution (Eigen's LLT::solve on a matrix
// right-hand side goes through its general blocked triangular solver, slower for these
// sizes), multiplying by 1 / L(i, i) (4 divisions per knot instead of 8 C).
template <int C>
void choleskySolve4(const MatUU& L, const InputVec& Linv, Eigen::Matrix<double, kNu, C>* B) {
  for (int i = 0; i < kNu; ++i) {
    for (int j = 0; j < i; ++j) B->row(i) -= L(i, j) * B->row(j);
    B->row(i) *= Linv(i);
  }
  for (int i = kNu - 1; i >= 0; --i) {
    for (int j = i + 1; j < kNu; ++j) B->row(i) -= L(j, i) * B->row(j);
    B->row(i) *= Linv(i);
  }
}
// Lower Cholesky factor of a 4 x 4 symmetric matrix; false if not positive definite.
bool cholesky4(const MatUU& A, MatUU* L) {
  L->setZero();
  for (int j = 0; j < kNu; ++j) {
    double d = A(j, j);
    for (int k = 0; k < j; ++k) d -= (*L)(j, k) * (*L)(j, k);
    if (!(d > 0.0)) return false;
    (*L)(j, j) = std::sqrt(d);
    for (int i = j + 1; i < kNu; ++i) {
      double s = A(i, j);
      for (int k = 0; k < j; ++k) s -= (*L)(i, k) * (*L)(j, k);
      (*L)(i, j) = s / (*L)(j, j);
    }
  }
  return true;
}
}  // namespace

std::vector<InputVec> trackingInitialGuess(const AltroProblem& problem) {
  // Gains of the cascade, chosen for the 10 Hz zero-order hold of the solver's dt = 0.1 s:
  // body-rate pole 1 - k_rate dt = 0.4, attitude loop about 2.5x slower, position loop
  // (natural frequency 1 rad/s, damping 0.9) slower again, so each loop sees the inner one
  // as fast. The inner loops are rescaled for other dt so k dt stays the same.
  const double dt = problem.dt();
  const double s = std::min(1.0, 0.1 / dt);
  const double k_rate = 6.0 * s, k_att = 2.5 * s;  // [1/s]
  const double k_pos = 1.0, k_vel = 1.8;           // [1/s^2], [1/s]
  const QuadModel& model = problem.model();
  const VehicleModel& veh = model.vehicle();
  const Eigen::Matrix4d alloc_inv = rotorGeometry(veh).allocation_inverse;
  const Eigen::Matrix3d J = veh.inertiaMatrix();
  const double f_min = veh.minRotorThrust(), f_max = veh.maxRotorThrust();
  const double tilt_max = (1.0 - problem.params().limit_margin) * problem.params().max_tilt;
  const int N = problem.N();
  const auto& ref = problem.reference();
  std::vector<InputVec> U(N, model.hoverInput());
  StateVec x = problem.start();
  for (int k = 0; k < N; ++k) {
    const Vec3 p = x.segment<3>(kP), v = x.segment<3>(kV), w = x.segment<3>(kW);
    const Vec3 pr = ref[k].segment<3>(kP), vr = ref[k].segment<3>(kV);
    const Vec3 ar = (ref[std::min(k + 1, N)].segment<3>(kV) - ref[std::max(k - 1, 0)].segment<3>(kV)) /
                    ((std::min(k + 1, N) - std::max(k - 1, 0)) * dt);
    Vec3 f = ar + k_pos * (pr - p) + k_vel * (vr - v) + Vec3(0, 0, veh.gravity);
    // Tilt limit: shrink the horizontal part of the thrust direction.
    f.z() = std::max(f.z(), 0.2 * veh.gravity);
    const double horiz = f.head<2>().norm(), horiz_max = f.z() * std::tan(tilt_max);
    if (horiz > horiz_max) f.head<2>() *= horiz_max / horiz;
    const Eigen::Quaterniond q = quatOf(x).normalized();
    const Vec3 zb = q * Vec3::UnitZ();
    const double F = veh.mass * f.dot(zb);
    const Eigen::Quaterniond qd = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), f);
    Eigen::Quaterniond qe = q.conjugate() * qd;  // body-frame attitude error
    if (qe.w() < 0) qe.coeffs() *= -1.0;
    const Vec3 w_des = k_att * 2.0 * qe.vec();
    const Vec3 M = J * (k_rate * (w_des - w)) + w.cross(J * w);
    Eigen::Vector4d wrench;
    wrench << F, M;
    U[k] = (alloc_inv * wrench).cwiseMax(f_min).cwiseMin(f_max);
    x = model.step(x, U[k], dt);
    if (!x.allFinite()) return std::vector<InputVec>(N, model.hoverInput());
  }
  return U;
}

AlIlqrSolver::AlIlqrSolver(const AltroProblem& problem) : prob_(problem), N_(problem.N()) {
  X_.assign(N_ + 1, StateVec::Zero());
  Xn_ = X_;
  U_.assign(N_, InputVec::Zero());
  Un_ = U_;
  Ae_.assign(N_, MatEE::Zero());
  Be_.assign(N_, MatEU::Zero());
  Aen_ = Ae_;
  Ben_ = Be_;
  Be_t_.assign(N_, MatUE::Zero());
  K_.assign(N_, Eigen::Matrix<double, kNu, kNe>::Zero());
  d_.assign(N_, InputVec::Zero());
  lx_.assign(N_ + 1, ErrVec::Zero());
  lu_.assign(N_ + 1, InputVec::Zero());
  lxx_.assign(N_ + 1, MatEE::Zero());
  luu_.assign(N_ + 1, MatUU::Zero());
  for (int k = 0; k <= N_; ++k) {
    const int m = prob_.numConstraints(k);
    c_.emplace_back(Eigen::VectorXd::Zero(m));
    lambda_.emplace_back(Eigen::VectorXd::Zero(m));
    mu_.emplace_back(Eigen::VectorXd::Zero(m));
    cx_.emplace_back(Eigen::MatrixXd::Zero(m, kNx));
    cu_.emplace_back(Eigen::MatrixXd::Zero(m, kNu));
  }
}

double AlIlqrSolver::knotAl(int k, const Eigen::VectorXd& c) const {
  const int ne = prob_.numEqualities(k);
  const Eigen::VectorXd& lam = lambda_[k];
  const Eigen::VectorXd& mu = mu_[k];
  double s = 0.0;
  for (int i = 0; i < c.size(); ++i) {
    if (i < ne) {
      s += lam(i) * c(i) + 0.5 * mu(i) * c(i) * c(i);
    } else {
      // Most inequality rows are inactive with a zero multiplier: no term (and no division).
      const double y = std::max(0.0, lam(i) + mu(i) * c(i));
      if (y == 0.0 && lam(i) == 0.0) continue;
      s += (y * y - lam(i) * lam(i)) / (2.0 * mu(i));
    }
  }
  return s;
}

double AlIlqrSolver::alCost(const std::vector<StateVec>& X, const std::vector<InputVec>& U) {
  double J = 0.0;
  const InputVec none = InputVec::Zero();
  for (int k = 0; k <= N_; ++k) {
    const InputVec& u = k < N_ ? U[k] : none;
    J += prob_.cost(k, X[k], u);
    prob_.constraints(k, X[k], u, &c_[k]);  // the knot's buffer, values only
    J += knotAl(k, c_[k]);
  }
  return std::isfinite(J) ? J : std::numeric_limits<double>::infinity();
}

double AlIlqrSolver::rollout(double alpha, bool jacobians) {
  const double dt = prob_.dt();
  constraints_current_ = false;  // alCost below writes c_ at the trial Xn_
  Xn_[0] = prob_.start();
  for (int k = 0; k < N_; ++k) {
    const ErrVec dx = difference(Xn_[k], X_[k]);
    Un_[k] = U_[k] + alpha * d_[k] + K_[k] * dx;
    Xn_[k + 1] = jacobians ? prob_.model().stepError(Xn_[k], Un_[k], dt, &Aen_[k], &Ben_[k])
                           : prob_.model().step(Xn_[k], Un_[k], dt);
    if (!Xn_[k + 1].allFinite()) return std::numeric_limits<double>::infinity();
  }
  return alCost(Xn_, Un_);
}

void AlIlqrSolver::acceptRollout(bool with_jacobians) {
  std::swap(X_, Xn_);
  std::swap(U_, Un_);
  if (with_jacobians) {
    std::swap(Ae_, Aen_);
    std::swap(Be_, Ben_);
    for (int k = 0; k < N_; ++k) Be_t_[k] = Be_[k].transpose();
  }
  jacobians_current_ = with_jacobians;
}

void AlIlqrSolver::linearizeDynamics() {
  if (jacobians_current_) return;
  const double dt = prob_.dt();
  for (int k = 0; k < N_; ++k) {
    prob_.model().stepError(X_[k], U_[k], dt, &Ae_[k], &Be_[k]);
    Be_t_[k] = Be_[k].transpose();
  }
  jacobians_current_ = true;
}

void AlIlqrSolver::linearize(PhaseTimes* times) {
  {
    PhaseClock clock(&times->dynamics);
    linearizeDynamics();
  }
  PhaseClock clock(&times->expansion);
  const InputVec none = InputVec::Zero();
  for (int k = 0; k <= N_; ++k) {
    const Mat43 G = attitudeJacobian(X_[k].segment<4>(kQ));
    const InputVec& u = k < N_ ? U_[k] : none;
    StateVec gx;
    InputVec gu;
    prob_.cost(k, X_[k], u, &gx, &gu);
    MatXX Hxx = prob_.stateWeights(k).asDiagonal();
    MatUU Huu = MatUU::Zero();
    if (k < N_) Huu = prob_.inputWeights().asDiagonal();
    prob_.addAlExpansion(k, X_[k], u, lambda_[k], mu_[k], &c_[k], &gx, &gu, &Hxx, &Huu,
                         constraints_current_);
    // Hxx is block diagonal in (p, q, v w) (problem.h): project the quaternion block only.
    lx_[k] = projectRows<1>(G, gx);
    MatEE& L = lxx_[k];
    L.setZero();
    L.block<3, 3>(0, 0) = Hxx.block<3, 3>(kP, kP);
    L.block<3, 3>(3, 3).noalias() = G.transpose() * Hxx.block<4, 4>(kQ, kQ) * G;
    L.block<6, 6>(6, 6) = Hxx.block<6, 6>(kV, kV);
    lu_[k] = gu;
    luu_[k] = Huu;
  }
  constraints_current_ = true;
}

bool AlIlqrSolver::backwardPass(double rho, double* dv1, double* dv2) {
  MatEE P = lxx_[N_];
  ErrVec p = lx_[N_];
  *dv1 = 0.0;
  *dv2 = 0.0;
  Eigen::Matrix<double, kNu, kNe + 1> KD;  // [K d] solved together
  MatUU L;
  InputVec Linv;
  const double h = prob_.dt();
  for (int k = N_ - 1; k >= 0; --k) {
    const MatEE& A = Ae_[k];
    const MatEU& B = Be_[k];
    // A's position and velocity columns are [I 0 0 0]^T and [h I, 0, I, 0]^T (model.cpp):
    // only its attitude and rate columns (3-5, 9-11) take products, which halves P A and
    // A^T (P A). The attitude columns' rate rows are zero (w' does not depend on q), so
    // their products run over the first 9 rows only.
    Eigen::Matrix<double, kNe, 6> Aqw;
    Aqw.leftCols<3>() = A.middleCols<3>(3);
    Aqw.rightCols<3>() = A.middleCols<3>(9);
    ErrVec Qx = lx_[k];
    Qx.segment<3>(0) += p.segment<3>(0);
    Qx.segment<3>(6) += h * p.segment<3>(0) + p.segment<3>(6);
    Qx.segment<3>(3) += Aqw.topLeftCorner<9, 3>().transpose() * p.head<9>();
    Qx.segment<3>(9) += Aqw.rightCols<3>().transpose() * p;
    const InputVec Qu = lu_[k] + Be_t_[k] * p;
    Eigen::Matrix<double, kNe, 6> PAqw;
    PAqw.leftCols<3>() = P.leftCols<9>().lazyProduct(Aqw.topLeftCorner<9, 3>());
    PAqw.rightCols<3>() = P.lazyProduct(Aqw.rightCols<3>());
    // Qxx = lxx + A^T P A (symmetric). Its p and v rows are rows of P A (A's p, v columns);
    // of the q, w rows only the q, w columns take a product, Aqw^T (P Aqw) (symmetric: its
    // lower triangle, mirrored); their p, v columns are the transposes of the p, v rows' q, w
    // columns.
    MatEE Qxx = lxx_[k];
    const Eigen::Matrix3d PApv = h * P.block<3, 3>(0, 0) + P.block<3, 3>(0, 6);  // (P A)_pv
    Qxx.block<3, 3>(0, 0) += P.block<3, 3>(0, 0);
    Qxx.block<3, 3>(0, 6) += PApv;
    Qxx.block<3, 3>(6, 0) += PApv.transpose();
    Qxx.block<3, 3>(6, 6) += h * PApv + h * P.block<3, 3>(6, 0) + P.block<3, 3>(6, 6);
    Qxx.block<3, 3>(0, 3) += PAqw.block<3, 3>(0, 0);
    Qxx.block<3, 3>(0, 9) += PAqw.block<3, 3>(0, 3);
    const Eigen::Matrix<double, 3, 6> PAqw_v = h * PAqw.topRows<3>() + PAqw.middleRows<3>(6);
    Qxx.block<3, 3>(6, 3) += PAqw_v.leftCols<3>();
    Qxx.block<3, 3>(6, 9) += PAqw_v.rightCols<3>();
    Eigen::Matrix<double, 6, 6> AqwtPAqw;
    for (int c = 0; c < 6; ++c)
      for (int r = c; r < 6; ++r) {
        const int n = r < 3 ? 9 : kNe;  // Aqw's attitude columns: first 9 rows nonzero
        AqwtPAqw(r, c) = Aqw.col(r).head(n).dot(PAqw.col(c).head(n));
        AqwtPAqw(c, r) = AqwtPAqw(r, c);
      }
    Qxx.block<3, 3>(3, 3) += AqwtPAqw.block<3, 3>(0, 0);
    Qxx.block<3, 3>(3, 9) += AqwtPAqw.block<3, 3>(0, 3);
    Qxx.block<3, 3>(9, 3) += AqwtPAqw.block<3, 3>(3, 0);
    Qxx.block<3, 3>(9, 9) += AqwtPAqw.block<3, 3>(3, 3);
    for (const int r : {3, 9})
      for (const int c : {0, 6})
        Qxx.block<3, 3>(r, c) = Qxx.block<3, 3>(c, r).transpose();
    // Qux = B^T P A = (P B)^T A, with the same column structure of A.
    const MatEU PB = P.lazyProduct(B);
    MatUU Quu = luu_[k];
    for (int c = 0; c < kNu; ++c)
      for (int r = c; r < kNu; ++r) {
        Quu(r, c) += Be_t_[k].row(r).dot(PB.col(c));
        if (r != c) Quu(c, r) = Quu(r, c);
      }
    MatUE Qux;  // no state-input cross term in the cost
    Qux.middleCols<3>(0) = PB.topRows<3>().transpose();
    Qux.middleCols<3>(6) = h * PB.topRows<3>().transpose() + PB.middleRows<3>(6).transpose();
    const Eigen::Matrix<double, kNu, 6> PBtAqw = PB.transpose().lazyProduct(Aqw);
    Qux.middleCols<3>(3) = PBtAqw.leftCols<3>();
    Qux.middleCols<3>(9) = PBtAqw.rightCols<3>();
    if (!cholesky4(Quu + rho * MatUU::Identity(), &L)) return false;
    Linv = L.diagonal().cwiseInverse();
    KD.leftCols<kNe>() = -Qux;
    KD.col(kNe) = -Qu;
    choleskySolve4<kNe + 1>(L, Linv, &KD);
    if (!KD.allFinite()) return false;
    K_[k] = KD.leftCols<kNe>();
    d_[k] = KD.col(kNe);
    *dv1 += d_[k].dot(Qu);
    *dv2 += 0.5 * d_[k].dot(Quu * d_[k]);
    // P = Qxx + K^T Quu K + K^T Qux + Qux^T K and p = Qx + K^T Quu d + K^T Qu + Qux^T d
    // (the form that stays exact with rho > 0), simplified with (Quu + rho I) [K d] =
    // -[Qux Qu]: Quu K + Qux = -rho K and Quu d + Qu = -rho d, so P = Qxx + K^T (Qux - rho K)
    // and p = Qx + (Qux - rho K)^T d. K^T (Qux - rho K) = -Qux^T (Quu + rho I)^-1 Qux -
    // rho K^T K is symmetric: its lower triangle (12 x 4 x 12 / 2), mirrored, makes P
    // symmetric by construction (Qxx is symmetric up to rounding: its upper triangle is
    // dropped).
    const MatUE Qr = Qux - rho * K_[k];
    for (int c = 0; c < kNe; ++c)
      for (int r = c; r < kNe; ++r) {
        P(r, c) = Qxx(r, c) + K_[k].col(r).dot(Qr.col(c));
        P(c, r) = P(r, c);
      }
    p = Qx + Qr.transpose() * d_[k];
  }
  return true;
}

bool AlIlqrSolver::polish(double tol, SolveReport* rep) {
  const AltroParams& prm = prob_.params();
  const double dt = prob_.dt();
  const InputVec none = InputVec::Zero();
  double viol = prob_.maxViolation(X_, U_);
  constraints_current_ = false;  // c_ is written at each projection step's X_, which moves
  struct Row {
    int k;
    double c;
    int lo;  // earliest input block with a nonzero sensitivity
  };
  std::vector<Row> rows;
  std::vector<MatEE> Acl(N_);
  std::vector<InputVec> dv(N_);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Jm;
  for (int it = 0; it < prm.polish_iterations && viol > tol; ++it) {
    linearizeDynamics();
    for (int k = 0; k < N_; ++k) Acl[k] = Ae_[k] + Be_[k].lazyProduct(K_[k]);
    rows.clear();
    for (int k = 0; k <= N_; ++k) {
      // Values first; the dense row Jacobians only at knots with an active row (the 10-90
      // active rows lie at a few knots: filling m x 13 Jacobians at every knot was most of
      // this loop).
      const InputVec& u = k < N_ ? U_[k] : none;
      prob_.constraints(k, X_[k], u, &c_[k]);
      const int ne = prob_.numEqualities(k);
      const size_t before = rows.size();
      for (int i = 0; i < c_[k].size(); ++i)
        if (i < ne || c_[k](i) > -prm.polish_active_margin) rows.push_back({k, c_[k](i), 0});
      if (rows.size() > before) prob_.constraints(k, X_[k], u, &c_[k], &cx_[k], &cu_[k]);
    }
    const int m = static_cast<int>(rows.size());
    if (m == 0 || m > prm.polish_max_rows) return false;
    // J: sensitivities of the active rows to dv (closed-loop adjoint, row by row).
    // Row-major, and only each row's support [lo, min(k, N - 1)] is written and read (the
    // sensitivities before lo are damped out): no zero fill of the m x 4N matrix.
    Jm.resize(m, kNu * N_);
    {
      int r = 0;
      for (int k = 0; k <= N_; ++k) {
        if (r == m || rows[r].k != k) continue;  // no active row at knot k
        const Mat43 G = attitudeJacobian(X_[k].segment<4>(kQ));
        const int ne = prob_.numEqualities(k);
        for (int i = 0; i < c_[k].size(); ++i) {
          if (!(i < ne || c_[k](i) > -prm.polish_active_margin)) continue;
          const Eigen::Matrix<double, 1, kNx> a = cx_[k].row(i);
          ErrVec g = projectCols<1>(a, G).transpose();
          if (k < N_) {
            const InputVec b = cu_[k].row(i).transpose();
            Jm.block<1, kNu>(r, kNu * k) = b.transpose();
            g += K_[k].transpose() * b;
          }
          const double scale = std::max(1e-300, g.norm() + cu_[k].row(i).norm());
          int j = k - 1;
          for (; j >= 0; --j) {
            if (g.norm() < 1e-9 * scale) break;  // the closed loop has damped it out
            Jm.block<1, kNu>(r, kNu * j) = (Be_t_[j] * g).transpose();
            g = Acl[j].transpose().lazyProduct(g).eval();
          }
          rows[r].lo = std::max(0, j + 1);
          ++r;
        }
      }
    }
    // Normal equations on the overlapping supports.
    Eigen::MatrixXd S(m, m);
    Eigen::VectorXd rhs(m);
    for (int r = 0; r < m; ++r) {
      rhs(r) = -rows[r].c;
      const int hr = std::min(rows[r].k, N_ - 1);
      for (int q = 0; q <= r; ++q) {
        const int lo = std::max(rows[r].lo, rows[q].lo);
        const int hi = std::min(hr, std::min(rows[q].k, N_ - 1));
        double v = 0.0;
        if (hi >= lo)
          v = Jm.row(r).segment(kNu * lo, kNu * (hi - lo + 1))
                  .dot(Jm.row(q).segment(kNu * lo, kNu * (hi - lo + 1)));
        S(r, q) = S(q, r) = v;
      }
    }
    S.diagonal().array() += 1e-12 * (1.0 + S.diagonal().maxCoeff());
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
    if (ldlt.info() != Eigen::Success) return false;
    const Eigen::VectorXd nu = ldlt.solve(rhs);
    if (!nu.allFinite()) return false;
    for (int k = 0; k < N_; ++k) dv[k].setZero();
    for (int r = 0; r < m; ++r) {
      const int hr = std::min(rows[r].k, N_ - 1);
      for (int k = rows[r].lo; k <= hr; ++k)
        dv[k] += nu(r) * Jm.block<1, kNu>(r, kNu * k).transpose();
    }
    // Closed-loop rollout with the step; halve it if the violation does not drop.
    bool accepted = false;
    for (double alpha = 1.0; alpha > 0.1 && !accepted; alpha *= 0.5) {
      // The full step (usually accepted) also linearises for the next projection step.
      const bool jac = alpha == 1.0;
      Xn_[0] = prob_.start();
      bool finite = true;
      for (int k = 0; k < N_ && finite; ++k) {
        Un_[k] = U_[k] + alpha * dv[k] + K_[k] * difference(Xn_[k], X_[k]);
        Xn_[k + 1] = jac ? prob_.model().stepError(Xn_[k], Un_[k], dt, &Aen_[k], &Ben_[k])
                         : prob_.model().step(Xn_[k], Un_[k], dt);
        finite = Xn_[k + 1].allFinite();
      }
      if (!finite) continue;
      const double v = prob_.maxViolation(Xn_, Un_);
      if (v < viol) {
        acceptRollout(jac);
        viol = v;
        accepted = true;
        ++rep->polish_iterations;
      }
    }
    if (!accepted) return false;
  }
  return viol <= tol;
}

SolveReport AlIlqrSolver::solve(const std::vector<InputVec>& U0, const StopCondition& stop) {
  const AltroParams& prm = prob_.params();
  SolveReport rep;
  const double dt = prob_.dt();
  PhaseTimes& times = rep.times;
  U_ = U0;
  double J;
  {
    PhaseClock clock(&times.initial_rollout);
    X_[0] = prob_.start();
    for (int k = 0; k < N_; ++k)
      X_[k + 1] = prob_.model().stepError(X_[k], U_[k], dt, &Ae_[k], &Be_[k]);
    for (int k = 0; k < N_; ++k) Be_t_[k] = Be_[k].transpose();
    jacobians_current_ = true;
    for (int k = 0; k <= N_; ++k) {
      lambda_[k].setZero();
      mu_[k].setConstant(prm.penalty_initial);
    }
    J = alCost(X_, U_);
    constraints_current_ = true;
  }
  if (!std::isfinite(J)) {
    rep.numerical_failure = true;
    rep.message = "initial rollout is not finite";
    return rep;
  }
  double rho = prm.reg_initial;
  int total = 0;
  bool budget = false;
  std::vector<StateVec> X_keep;
  std::vector<InputVec> U_keep;
  // Violation at the start of the next outer iteration. An outer iteration reduces it by
  // about penalty_scaling, so one that starts far above polish_start_tol (above
  // intermediate_violation) will not end where the polish can take over: its inner solve
  // only needs cost_tol_intermediate (the final precision comes from the later inner solves
  // and the polish).
  double violation_start;
  {
    PhaseClock clock(&times.outer);
    violation_start = prob_.maxViolation(X_, U_);
  }
  for (int outer = 0; outer < prm.max_outer_iterations && !budget; ++outer) {
    rep.outer_iterations = outer + 1;
    const double inner_tol =
        violation_start > prm.intermediate_violation && prm.polish
            ? std::max(prm.cost_tol, prm.cost_tol_intermediate)
            : prm.cost_tol;
    double dJ_prev = 0.0;  // the last accepted full step's decrease in this inner solve
    for (int inner = 0; inner < prm.max_inner_iterations; ++inner) {
      if (stop.shouldStop()) {
        rep.stopped = true;
        rep.message = "stopped";
        rep.iterations = total;
        return rep;
      }
      if (++total > prm.max_total_iterations) {
        budget = true;
        break;
      }
      linearize(&times);
      double dv1 = 0.0, dv2 = 0.0;
      bool ok;
      {
        PhaseClock clock(&times.backward);
        ok = backwardPass(rho, &dv1, &dv2);
        while (!ok && rho < prm.reg_max) {
          rho = std::max(rho * prm.reg_factor, 1e-8);
          ok = backwardPass(rho, &dv1, &dv2);
        }
      }
      if (!ok) break;  // regularisation exhausted: next outer iteration (or give up)
      if (-dv1 < prm.gradient_tol) break;
      double alpha = 1.0;
      bool accepted = false;
      double Jn = J;
      PhaseClock forward_clock(&times.forward);
      bool accepted_with_jacobians = false;
      for (int s = 0; s < prm.line_search_steps; ++s, alpha *= 0.5) {
        Jn = rollout(alpha, s == 0);
        ++rep.rollouts;
        const double expected = -(alpha * dv1 + alpha * alpha * dv2);
        if (std::isfinite(Jn) && J - Jn >= prm.line_search_c1 * expected && Jn < J) {
          accepted = true;
          accepted_with_jacobians = s == 0;
          break;
        }
      }
      if (accepted) {
        acceptRollout(accepted_with_jacobians);
        constraints_current_ = true;  // the accepted trial was the last AL cost evaluated
        const double dJ = J - Jn;
        J = Jn;
        rho = std::max(prm.reg_min, rho / prm.reg_factor);
        const double threshold = inner_tol * (1.0 + std::abs(J));
        if (dJ < threshold) break;
        // The iLQR converges at least linearly here (the decreases shrink 10-100x per
        // iteration): dJ^2 / dJ_prev bounds the next one (AltroParams).
        if (prm.extrapolated_stop_first_outer && outer == 0 && alpha == 1.0 && dJ_prev > 0.0 &&
            dJ < dJ_prev && dJ * (dJ / dJ_prev) < threshold)
          break;
        dJ_prev = alpha == 1.0 ? dJ : 0.0;
      } else {
        rho = std::max(rho * prm.reg_factor, 1e-8);
        dJ_prev = 0.0;
        if (rho > prm.reg_max) break;
      }
    }
    PhaseClock outer_clock(&times.outer);
    int worst_k = -1, worst_r = -1;
    rep.violation = prob_.maxViolation(X_, U_, &worst_k, &worst_r);
    logDebug("altro: outer ", outer, " iterations ", total, " violation ", rep.violation,
             " (knot ", worst_k, ", row ", worst_r, ") AL cost ", J, " rho ", rho);
    if (rep.violation <= prm.constraint_tol) {
      rep.converged = true;
      break;
    }
    if (prm.polish && rep.violation <= prm.polish_start_tol) {
      X_keep = X_;
      U_keep = U_;
      const int before = rep.polish_iterations;
      double t_outer = 0.0;  // the polish is not an outer-loop cost
      bool ok;
      {
        PhaseClock polish_clock(&times.polish);
        PhaseClock excluded(&t_outer);
        ok = polish(prm.constraint_tol, &rep);
      }
      times.outer -= t_outer;
      logDebug("altro: polish ", ok ? "converged" : "failed", " after ",
               rep.polish_iterations - before, " steps, violation ", prob_.maxViolation(X_, U_));
      if (ok) {
        rep.converged = rep.polished = true;
        break;
      }
      X_ = X_keep;
      U_ = U_keep;
      jacobians_current_ = false;
    }
    // Multiplier and penalty update.
    const InputVec none = InputVec::Zero();
    for (int k = 0; k <= N_; ++k) {
      prob_.constraints(k, X_[k], k < N_ ? U_[k] : none, &c_[k]);
      const int ne = prob_.numEqualities(k);
      for (int i = 0; i < c_[k].size(); ++i) {
        const double y = lambda_[k](i) + mu_[k](i) * c_[k](i);
        lambda_[k](i) = i < ne ? y : std::max(0.0, y);
        mu_[k](i) = std::min(mu_[k](i) * prm.penalty_scaling, prm.penalty_max);
      }
    }
    J = alCost(X_, U_);
    constraints_current_ = true;
    violation_start = rep.violation;
    rho = std::max(rho, prm.reg_initial);
  }
  rep.iterations = std::min(total, prm.max_total_iterations);
  rep.cost = prob_.totalCost(X_, U_);
  int worst_knot = -1, worst_row = -1;
  rep.violation = prob_.maxViolation(X_, U_, &worst_knot, &worst_row);
  rep.regularization = rho;
  bool finite = true;
  for (const auto& x : X_) finite &= x.allFinite();
  if (!finite || !std::isfinite(rep.cost)) {
    rep.numerical_failure = true;
    rep.converged = false;
    rep.message = "non-finite trajectory";
  } else if (!rep.converged && rep.violation <= prm.acceptable_tol) {
    rep.converged = rep.acceptable = true;
  } else if (!rep.converged) {
    rep.message = "constraint violation " + std::to_string(rep.violation) + " > tolerance after " +
                  std::to_string(rep.outer_iterations) + " outer iterations (knot " +
                  std::to_string(worst_knot) + " of " + std::to_string(N_) + ", row " +
                  std::to_string(worst_row) + " of " +
                  std::to_string(prob_.numConstraints(std::max(worst_knot, 0))) + ")";
  }
  return rep;
}

}  // namespace altro
}  // namespace quadplan
