#include "quadplan/backend/gcopter/penalty.h"

#include <algorithm>
#include <cmath>

namespace quadplan {
namespace gcopter {

double smoothedL1(double x, double mu, double* grad) {
  if (x <= 0.0) {
    *grad = 0.0;
    return 0.0;
  }
  if (x < mu) {
    const double r = x / mu, r2 = r * r;
    *grad = r2 * (3.0 - 2.0 * r);
    return (mu - 0.5 * x) * r2 * r;
  }
  *grad = 1.0;
  return x - 0.5 * mu;
}

namespace {

// True if thrust, tilt and body rate (yaw 0, as FlatnessMap::forward in the loop below) are
// provably inside their limits at this sample, from z = m (a + g e3) + D v and dz = m j + D a
// alone: then forward() would add no penalty and can be skipped (most samples of a feasible
// trajectory; forward() was a third of the cost function's time). Bound: with n = z/f,
// dn = (I - n n^T) dz / f, |dn| <= |dz| / f =: d, and for yaw 0 the body rate is
// (-dn_y + n_y r, dn_x - n_x r, (n_y dn_x - n_x dn_y) / o) with r = dn_z / o, o = 1 + n_z
// (floored as forward() does), so |w|^2 <= d^2 (2 (1 + 1/o)^2 + 1/o^2). Margins of 1e-9
// (thrust, tilt) and 1 % (rate) keep the decision on the safe side of rounding.
struct FlatScreen {
  double mass, gravity, drag_h, drag_v;
  double thrust_min, thrust_max, cos_tilt_max, w2max;
  bool thrust, tilt, rate;
  bool satisfied(const Vec3& vel, const Vec3& acc, const Vec3& jer) const {
    const Vec3 drag(drag_h, drag_h, drag_v);
    const Vec3 z = mass * (acc + gravity * Vec3::UnitZ()) + drag.cwiseProduct(vel);
    const double f = z.norm();
    if (!(f > 1e-3)) return false;
    if (thrust && !(f >= thrust_min * (1.0 + 1e-9) && f <= thrust_max * (1.0 - 1e-9)))
      return false;
    const double nz = z.z() / f;
    if (tilt && !(nz >= cos_tilt_max + 1e-9)) return false;
    if (rate) {
      const Vec3 dz = mass * jer + drag.cwiseProduct(acc);
      const double o = std::max(1.0 + nz, FlatnessMap::kMinOnePlusCos);
      const double d2 = dz.squaredNorm() / (f * f);
      const double k = 1.0 + 1.0 / o;
      if (!(d2 * (2.0 * k * k + 1.0 / (o * o)) <= 0.99 * w2max)) return false;
    }
    return true;
  }
};

}  // namespace

double addSampledPenalties(const PenaltySetup& s, const std::vector<Polytope>& polys,
                           const Eigen::MatrixX3d& coeffs, const Eigen::VectorXd& T,
                           Eigen::MatrixX3d* grad_c, Eigen::VectorXd* grad_t, PenaltyTerms* terms) {
  PenaltyTerms acc_terms;
  const int n = static_cast<int>(T.size());
  const int K = s.samples;
  const double mu = s.smoothing;
  const double v2max = s.v_max * s.v_max;
  const double w2max = s.body_rate_max * s.body_rate_max;
  const double cos_tilt_max = std::cos(s.tilt_max);
  const bool need_flat = s.w_thrust > 0.0 || s.w_body_rate > 0.0 || s.w_tilt > 0.0;
  FlatnessMap flat(s.vehicle);
  const FlatScreen screen{s.vehicle.mass,
                          s.vehicle.gravity,
                          0.5 * (s.vehicle.drag_coefficient.x() + s.vehicle.drag_coefficient.y()),
                          s.vehicle.drag_coefficient.z(),
                          s.thrust_min,
                          s.thrust_max,
                          cos_tilt_max,
                          w2max,
                          s.w_thrust > 0.0,
                          s.w_tilt > 0.0,
                          s.w_body_rate > 0.0};
  const Eigen::Vector4d zero4 = Eigen::Vector4d::Zero();
  Eigen::Matrix<double, 6, 1> b0, b1, b2, b3;
  // One buffer for every piece's face violations (resizing it per piece allocated).
  int max_faces = 0;
  for (int i = 0; i < n; ++i) max_faces = std::max(max_faces, polys[i].numFaces());
  Eigen::VectorXd viol_buf(max_faces);
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 6, 3> c = coeffs.middleRows<6>(6 * i);
    const Polytope& poly = polys[i];
    const int faces = poly.numFaces();
    const double h = T(i) / K;
    // Coefficient rows (c_r: coefficient of t^r) scaled for each derivative, so a sample is
    // five Horner evaluations; the basis vectors are built only where a penalty is active.
    const Vec3 c0 = c.row(0).transpose(), c1 = c.row(1).transpose(), c2 = c.row(2).transpose(),
               c3 = c.row(3).transpose(), c4 = c.row(4).transpose(), c5 = c.row(5).transpose();
    const Vec3 v1 = c1, v2 = 2.0 * c2, v3 = 3.0 * c3, v4 = 4.0 * c4, v5 = 5.0 * c5;
    const Vec3 a2 = 2.0 * c2, a3 = 6.0 * c3, a4 = 12.0 * c4, a5 = 20.0 * c5;
    const Vec3 j3 = 6.0 * c3, j4 = 24.0 * c4, j5 = 60.0 * c5;
    const Vec3 s4 = 24.0 * c4, s5 = 120.0 * c5;
    Eigen::Matrix<double, 6, 3> gc = Eigen::Matrix<double, 6, 3>::Zero();
    double gT = 0.0;
    for (int j = 0; j <= K; ++j) {
      const double t1 = j * h;
      const Vec3 pos = ((((c5 * t1 + c4) * t1 + c3) * t1 + c2) * t1 + c1) * t1 + c0;
      const Vec3 vel = (((v5 * t1 + v4) * t1 + v3) * t1 + v2) * t1 + v1;
      const Vec3 acc = ((a5 * t1 + a4) * t1 + a3) * t1 + a2;
      const Vec3 jer = (j5 * t1 + j4) * t1 + j3;
      const Vec3 snp = s5 * t1 + s4;
      Vec3 gp = Vec3::Zero(), gv = Vec3::Zero(), ga = Vec3::Zero(), gj = Vec3::Zero();
      double P = 0.0, d = 0.0;
      if (s.w_corridor > 0.0) {
        // All faces at once (A is column-major: three vectorised column updates).
        auto viol_all = viol_buf.head(faces);
        viol_all.noalias() = poly.A * pos;  // in place: "A * pos - b" evaluated A * pos into a
        viol_all -= poly.b;                 // heap temporary at every sample
        // Most samples are inside every face: one vectorised max skips the per-face loop.
        if (viol_all.maxCoeff() > 0.0) {
          for (int f = 0; f < faces; ++f) {
            const double viol = viol_buf(f);
            if (viol > 0.0) {
              const double pen = s.w_corridor * smoothedL1(viol, mu, &d);
              P += pen;
              acc_terms.corridor += pen * h * (j == 0 || j == K ? 0.5 : 1.0);
              gp += s.w_corridor * d * poly.A.row(f).transpose();
            }
          }
        }
      }
      if (s.w_speed > 0.0) {
        const double viol = vel.squaredNorm() - v2max;
        if (viol > 0.0) {
          const double pen = s.w_speed * smoothedL1(viol, mu, &d);
          P += pen;
          acc_terms.speed += pen * h * (j == 0 || j == K ? 0.5 : 1.0);
          gv += s.w_speed * d * 2.0 * vel;
        }
      }
      if (need_flat && !screen.satisfied(vel, acc, jer)) {
        const FlatState fs = flat.forward(vel, acc, jer);
        double g_thr = 0.0;
        Vec3 g_zb = Vec3::Zero(), g_w = Vec3::Zero();
        const double wq = (j == 0 || j == K ? 0.5 : 1.0) * h;
        if (s.w_thrust > 0.0) {
          const double hi = fs.thrust - s.thrust_max, lo = s.thrust_min - fs.thrust;
          if (hi > 0.0) {
            const double pen = s.w_thrust * smoothedL1(hi, mu, &d);
            P += pen;
            acc_terms.thrust += pen * wq;
            g_thr += s.w_thrust * d;
          }
          if (lo > 0.0) {
            const double pen = s.w_thrust * smoothedL1(lo, mu, &d);
            P += pen;
            acc_terms.thrust += pen * wq;
            g_thr -= s.w_thrust * d;
          }
        }
        if (s.w_body_rate > 0.0) {
          const double viol = fs.body_rate.squaredNorm() - w2max;
          if (viol > 0.0) {
            const double pen = s.w_body_rate * smoothedL1(viol, mu, &d);
            P += pen;
            acc_terms.body_rate += pen * wq;
            g_w = s.w_body_rate * d * 2.0 * fs.body_rate;
          }
        }
        if (s.w_tilt > 0.0) {
          const double viol = cos_tilt_max - fs.cosTilt();
          if (viol > 0.0) {
            const double pen = s.w_tilt * smoothedL1(viol, mu, &d);
            P += pen;
            acc_terms.tilt += pen * wq;
            g_zb.z() = -s.w_tilt * d;
          }
        }
        if (g_thr != 0.0 || !g_zb.isZero(0.0) || !g_w.isZero(0.0)) {
          Vec3 fv, fa, fj;
          flat.backward(g_thr, g_zb, zero4, g_w, &fv, &fa, &fj);
          gv += fv;
          ga += fa;
          gj += fj;
        }
      }
      if (P == 0.0) continue;
      const double t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
      b0 << 1.0, t1, t2, t3, t4, t5;
      b1 << 0.0, 1.0, 2.0 * t1, 3.0 * t2, 4.0 * t3, 5.0 * t4;
      b2 << 0.0, 0.0, 2.0, 6.0 * t1, 12.0 * t2, 20.0 * t3;
      b3 << 0.0, 0.0, 0.0, 6.0, 24.0 * t1, 60.0 * t2;
      const double w = (j == 0 || j == K) ? 0.5 : 1.0;
      gc.noalias() += (w * h) * (b0 * gp.transpose() + b1 * gv.transpose() + b2 * ga.transpose() +
                                 b3 * gj.transpose());
      gT += w * (P / K + h * (static_cast<double>(j) / K) *
                             (gp.dot(vel) + gv.dot(acc) + ga.dot(jer) + gj.dot(snp)));
    }
    grad_c->middleRows<6>(6 * i) += gc;
    (*grad_t)(i) += gT;
  }
  if (terms) *terms = acc_terms;
  return acc_terms.total();
}

}  // namespace gcopter
}  // namespace quadplan
