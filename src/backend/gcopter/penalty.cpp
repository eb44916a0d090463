#include "quadplan/backend/gcopter/penalty.h"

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
  const Eigen::Vector4d zero4 = Eigen::Vector4d::Zero();
  Eigen::Matrix<double, 6, 1> b0, b1, b2, b3, b4;
  for (int i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 6, 3> c = coeffs.middleRows<6>(6 * i);
    const Polytope& poly = polys[i];
    const int faces = poly.numFaces();
    const double h = T(i) / K;
    Eigen::Matrix<double, 6, 3> gc = Eigen::Matrix<double, 6, 3>::Zero();
    double gT = 0.0;
    for (int j = 0; j <= K; ++j) {
      const double t1 = j * h, t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
      b0 << 1.0, t1, t2, t3, t4, t5;
      b1 << 0.0, 1.0, 2.0 * t1, 3.0 * t2, 4.0 * t3, 5.0 * t4;
      b2 << 0.0, 0.0, 2.0, 6.0 * t1, 12.0 * t2, 20.0 * t3;
      b3 << 0.0, 0.0, 0.0, 6.0, 24.0 * t1, 60.0 * t2;
      b4 << 0.0, 0.0, 0.0, 0.0, 24.0, 120.0 * t1;
      const Vec3 pos = c.transpose() * b0, vel = c.transpose() * b1, acc = c.transpose() * b2,
                 jer = c.transpose() * b3, snp = c.transpose() * b4;
      Vec3 gp = Vec3::Zero(), gv = Vec3::Zero(), ga = Vec3::Zero(), gj = Vec3::Zero();
      double P = 0.0, d = 0.0;
      if (s.w_corridor > 0.0) {
        for (int f = 0; f < faces; ++f) {
          const double viol = poly.A.row(f).dot(pos) - poly.b(f);
          if (viol > 0.0) {
            const double pen = s.w_corridor * smoothedL1(viol, mu, &d);
            P += pen;
            acc_terms.corridor += pen * h * (j == 0 || j == K ? 0.5 : 1.0);
            gp += s.w_corridor * d * poly.A.row(f).transpose();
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
      if (need_flat) {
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
