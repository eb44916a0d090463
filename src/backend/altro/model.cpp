#include "quadplan/backend/altro/model.h"

namespace quadplan {
namespace altro {

namespace {
using Mat43 = Eigen::Matrix<double, 4, 3>;

// q (x) p = L(q) p, quaternions as (w, x, y, z).
Eigen::Matrix4d leftMul(const Eigen::Vector4d& q) {
  Eigen::Matrix4d L;
  L << q(0), -q(1), -q(2), -q(3),  //
      q(1), q(0), -q(3), q(2),     //
      q(2), q(3), q(0), -q(1),     //
      q(3), -q(2), q(1), q(0);
  return L;
}
// q (x) p = R(p) q.
Eigen::Matrix4d rightMul(const Eigen::Vector4d& p) {
  Eigen::Matrix4d R;
  R << p(0), -p(1), -p(2), -p(3),  //
      p(1), p(0), p(3), -p(2),     //
      p(2), -p(3), p(0), p(1),     //
      p(3), p(2), -p(1), p(0);
  return R;
}
Eigen::Matrix3d skew(const Vec3& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}
// R(q) e3 as the homogeneous quadratic (valid for the non-unit quaternions of RK4 stages).
Vec3 bodyZ(const Eigen::Vector4d& q) {
  const double w = q(0), x = q(1), y = q(2), z = q(3);
  return Vec3(2 * (x * z + w * y), 2 * (y * z - w * x), w * w - x * x - y * y + z * z);
}
Eigen::Matrix<double, 3, 4> bodyZJacobian(const Eigen::Vector4d& q) {
  const double w = q(0), x = q(1), y = q(2), z = q(3);
  Eigen::Matrix<double, 3, 4> J;
  J << 2 * y, 2 * z, 2 * w, 2 * x,  //
      -2 * x, -2 * w, 2 * z, 2 * y,  //
      2 * w, -2 * x, -2 * y, 2 * z;
  return J;
}
}  // namespace

Eigen::Quaterniond quatOf(const StateVec& x) {
  return Eigen::Quaterniond(x(kQ), x(kQ + 1), x(kQ + 2), x(kQ + 3));
}

Mat43 attitudeJacobian(const Eigen::Vector4d& q) { return leftMul(q).rightCols<3>(); }

MatXE errorJacobian(const StateVec& x) {
  MatXE E = MatXE::Zero();
  E.block<3, 3>(kP, 0).setIdentity();
  E.block<4, 3>(kQ, 3) = attitudeJacobian(x.segment<4>(kQ));
  E.block<3, 3>(kV, 6).setIdentity();
  E.block<3, 3>(kW, 9).setIdentity();
  return E;
}

StateVec retract(const StateVec& xbar, const ErrVec& dx) {
  StateVec x = xbar;
  x.segment<3>(kP) += dx.segment<3>(0);
  Eigen::Vector4d c;
  c << 1.0, dx.segment<3>(3);
  c /= std::sqrt(1.0 + dx.segment<3>(3).squaredNorm());
  x.segment<4>(kQ) = leftMul(xbar.segment<4>(kQ)) * c;
  x.segment<3>(kV) += dx.segment<3>(6);
  x.segment<3>(kW) += dx.segment<3>(9);
  return x;
}

ErrVec difference(const StateVec& x, const StateVec& xbar) {
  ErrVec d;
  d.segment<3>(0) = x.segment<3>(kP) - xbar.segment<3>(kP);
  Eigen::Vector4d conj = xbar.segment<4>(kQ);
  conj.tail<3>() *= -1.0;
  const Eigen::Vector4d dq = leftMul(conj) * x.segment<4>(kQ);
  d.segment<3>(3) = dq.tail<3>() / dq(0);
  d.segment<3>(6) = x.segment<3>(kV) - xbar.segment<3>(kV);
  d.segment<3>(9) = x.segment<3>(kW) - xbar.segment<3>(kW);
  return d;
}

QuadModel::QuadModel(const VehicleModel& vehicle) : vehicle_(vehicle) {
  alloc_ = rotorGeometry(vehicle).allocation;
  inertia_ = vehicle.inertiaMatrix();
  inertia_inv_ = inertia_.inverse();
  torque_accel_ = inertia_inv_ * alloc_.bottomRows<3>();
}

StateVec QuadModel::f(const StateVec& x, const InputVec& u, MatXX* A, MatXU* B) const {
  const Eigen::Vector4d q = x.segment<4>(kQ);
  const Vec3 v = x.segment<3>(kV), w = x.segment<3>(kW);
  const Eigen::Vector4d wrench = alloc_ * u;
  const double F = wrench(0);
  const Vec3 M = wrench.tail<3>();
  const Vec3 Jw = inertia_ * w;
  const double m = vehicle_.mass;
  Eigen::Vector4d w4;
  w4 << 0.0, w;
  StateVec xd;
  xd.segment<3>(kP) = v;
  xd.segment<4>(kQ) = 0.5 * rightMul(w4) * q;
  xd.segment<3>(kV) = bodyZ(q) * (F / m) - Vec3(0, 0, vehicle_.gravity);
  xd.segment<3>(kW) = inertia_inv_ * (M - w.cross(Jw));
  if (A) {
    A->setZero();
    A->block<3, 3>(kP, kV).setIdentity();
    A->block<4, 4>(kQ, kQ) = 0.5 * rightMul(w4);
    A->block<4, 3>(kQ, kW) = 0.5 * leftMul(q).rightCols<3>();
    A->block<3, 4>(kV, kQ) = bodyZJacobian(q) * (F / m);
    // d(w x Jw)/dw = [w]x J - [Jw]x
    A->block<3, 3>(kW, kW) = -inertia_inv_ * (skew(w) * inertia_ - skew(Jw));
  }
  if (B) {
    B->setZero();
    B->block<3, 4>(kV, 0) = bodyZ(q) * alloc_.row(0) / m;
    B->block<3, 4>(kW, 0) = inertia_inv_ * alloc_.bottomRows<3>();
  }
  return xd;
}

namespace {
// The nonzero blocks of df/dx and df/du: p' depends on v only, q' on q and w, v' on q (and
// u), w' on w (and u). Products with them cost 49 instead of 169 multiplications per column,
// which makes the RK4 Jacobian chain several times cheaper than dense 13 x 13 products.
struct SparseJacobian {
  Eigen::Matrix4d qq;
  Eigen::Matrix<double, 4, 3> qw;
  Eigen::Matrix<double, 3, 4> vq, vu;
  Eigen::Matrix3d ww;
  Eigen::Matrix<double, 3, 4> wu;
  // A M for M with 13 rows.
  template <int C>
  Eigen::Matrix<double, kNx, C> apply(const Eigen::Matrix<double, kNx, C>& M) const {
    Eigen::Matrix<double, kNx, C> R;
    R.template middleRows<3>(kP) = M.template middleRows<3>(kV);
    R.template middleRows<4>(kQ).noalias() =
        qq * M.template middleRows<4>(kQ) + qw * M.template middleRows<3>(kW);
    R.template middleRows<3>(kV).noalias() = vq * M.template middleRows<4>(kQ);
    R.template middleRows<3>(kW).noalias() = ww * M.template middleRows<3>(kW);
    return R;
  }
  // A M for the 10 error-state columns of stepError (attitude error 3, rate 3, input 4): the
  // attitude columns have zero rate rows at every stage (w' does not depend on q), so their
  // q rows skip the qw product and their rate rows stay zero.
  Eigen::Matrix<double, kNx, 10> applyError(const Eigen::Matrix<double, kNx, 10>& M) const {
    Eigen::Matrix<double, kNx, 10> R;
    R.template middleRows<3>(kP) = M.template middleRows<3>(kV);
    R.template block<4, 3>(kQ, 0).noalias() = qq * M.template block<4, 3>(kQ, 0);
    R.template block<4, 7>(kQ, 3).noalias() =
        qq * M.template block<4, 7>(kQ, 3) + qw * M.template block<3, 7>(kW, 3);
    R.template middleRows<3>(kV).noalias() = vq * M.template middleRows<4>(kQ);
    R.template block<3, 3>(kW, 0).setZero();
    R.template block<3, 7>(kW, 3).noalias() = ww * M.template block<3, 7>(kW, 3);
    return R;
  }
  // B as a dense 13 x 4 matrix.
  MatXU inputMatrix() const {
    MatXU B = MatXU::Zero();
    B.middleRows<3>(kV) = vu;
    B.middleRows<3>(kW) = wu;
    return B;
  }
};

}  // namespace

// f() and its Jacobian blocks (the same formulas as f(x, u, A, B), stored sparse).
StateVec QuadModel::fSparse(const StateVec& x, const InputVec& u, void* jac) const {
  SparseJacobian* J = static_cast<SparseJacobian*>(jac);
  const Eigen::Vector4d q = x.segment<4>(kQ);
  const Vec3 v = x.segment<3>(kV), w = x.segment<3>(kW);
  const Eigen::Vector4d wrench = alloc_ * u;
  const double m = vehicle_.mass;
  const Vec3 Jw = inertia_.diagonal().cwiseProduct(w);
  Eigen::Vector4d w4;
  w4 << 0.0, w;
  const Vec3 zb = bodyZ(q);
  J->qq = 0.5 * rightMul(w4);
  J->qw = 0.5 * leftMul(q).rightCols<3>();
  J->vq = bodyZJacobian(q) * (wrench(0) / m);
  // d(J^-1 (M - w x Jw))/dw = -J^-1 ([w]x J - [Jw]x), J diagonal (VehicleModel's principal
  // moments): row i scaled by 1/J_i, column k of [w]x by J_k.
  const Vec3 jd = inertia_.diagonal(), jinv = inertia_inv_.diagonal();
  J->ww = -(jinv.asDiagonal() * (skew(w) * jd.asDiagonal() - skew(Jw)));
  J->vu = zb * alloc_.row(0) / m;
  J->wu = torque_accel_;
  StateVec xd;
  xd.segment<3>(kP) = v;
  xd.segment<4>(kQ) = J->qq * q;
  xd.segment<3>(kV) = zb * (wrench(0) / m) - Vec3(0, 0, vehicle_.gravity);
  xd.segment<3>(kW) = jinv.cwiseProduct(wrench.tail<3>() - w.cross(Jw));
  return xd;
}

StateVec QuadModel::step(const StateVec& x, const InputVec& u, double h, MatXX* A,
                         MatXU* B) const {
  const bool jac = A || B;
  SparseJacobian J1, J2, J3, J4;
  auto stage = [&](const StateVec& xs, SparseJacobian* J) {
    return jac ? fSparse(xs, u, J) : f(xs, u);
  };
  const StateVec k1 = stage(x, &J1);
  const StateVec k2 = stage(x + 0.5 * h * k1, &J2);
  const StateVec k3 = stage(x + 0.5 * h * k2, &J3);
  const StateVec k4 = stage(x + h * k3, &J4);
  StateVec y = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  const double qn = y.segment<4>(kQ).norm();
  const Eigen::Vector4d qhat = y.segment<4>(kQ) / qn;
  if (jac) {
    // Chain rule through the stages: dk_i = A_i (dx + c_i h dk_{i-1}) + B_i du. Only the q and
    // w columns of dx need it: q' and w' (and so every stage's q, w) do not depend on p or v,
    // so those columns are exact without products: d(x+)/dp = [I 0 0 0]^T, d(x+)/dv =
    // [h I, 0, I, 0]^T (RK4 of p' = v with v' independent of p and v).
    using Cols = Eigen::Matrix<double, kNx, 7>;  // the q (4) and w (3) columns
    Cols E = Cols::Zero();
    E.block<4, 4>(kQ, 0).setIdentity();
    E.block<3, 3>(kW, 4).setIdentity();
    const Cols K1x = J1.apply<7>(E);
    const Cols K2x = J2.apply<7>(E + (0.5 * h) * K1x);
    const Cols K3x = J3.apply<7>(E + (0.5 * h) * K2x);
    const Cols K4x = J4.apply<7>(E + h * K3x);
    const MatXU K1u = J1.inputMatrix();
    const MatXU K2u = J2.apply<kNu>((0.5 * h) * K1u) + J2.inputMatrix();
    const MatXU K3u = J3.apply<kNu>((0.5 * h) * K2u) + J3.inputMatrix();
    const MatXU K4u = J4.apply<kNu>(h * K3u) + J4.inputMatrix();
    const Cols Yqw = E + (h / 6.0) * (K1x + 2.0 * K2x + 2.0 * K3x + K4x);
    MatXU Yu = (h / 6.0) * (K1u + 2.0 * K2u + 2.0 * K3u + K4u);
    const Eigen::Matrix4d P = (Eigen::Matrix4d::Identity() - qhat * qhat.transpose()) / qn;
    if (A) {
      A->setZero();
      A->block<3, 3>(kP, kP).setIdentity();
      A->block<3, 3>(kP, kV).setIdentity() *= h;
      A->block<3, 3>(kV, kV).setIdentity();
      A->middleCols<4>(kQ) = Yqw.leftCols<4>();
      A->middleCols<3>(kW) = Yqw.rightCols<3>();
      A->middleRows<4>(kQ) = (P * A->middleRows<4>(kQ)).eval();
    }
    if (B) {
      *B = Yu;
      B->middleRows<4>(kQ) = P * Yu.middleRows<4>(kQ);
    }
  }
  y.segment<4>(kQ) = qhat;
  return y;
}

StateVec QuadModel::stepError(const StateVec& x, const InputVec& u, double h, MatEE* Ae,
                             MatEU* Be) const {
  SparseJacobian J1, J2, J3, J4;
  const StateVec k1 = fSparse(x, u, &J1);
  const StateVec k2 = fSparse(x + 0.5 * h * k1, u, &J2);
  const StateVec k3 = fSparse(x + 0.5 * h * k2, u, &J3);
  const StateVec k4 = fSparse(x + h * k3, u, &J4);
  StateVec y = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  const double qn = y.segment<4>(kQ).norm();
  y.segment<4>(kQ) /= qn;
  // Columns: the attitude error (3), the rate (3), the inputs (4). As in step(), the p and v
  // columns are exact without the chain.
  using Cols = Eigen::Matrix<double, kNx, 10>;
  Cols E = Cols::Zero();
  E.block<4, 3>(kQ, 0) = attitudeJacobian(x.segment<4>(kQ));
  E.block<3, 3>(kW, 3).setIdentity();
  auto addInput = [](const SparseJacobian& J, Cols* K) {
    K->block<3, 4>(kV, 6) += J.vu;
    K->block<3, 4>(kW, 6) += J.wu;
  };
  Cols K1 = J1.applyError(E);
  addInput(J1, &K1);
  Cols K2 = J2.applyError(E + (0.5 * h) * K1);
  addInput(J2, &K2);
  Cols K3 = J3.applyError(E + (0.5 * h) * K2);
  addInput(J3, &K3);
  Cols K4 = J4.applyError(E + h * K3);
  addInput(J4, &K4);
  const Cols Y = E + (h / 6.0) * (K1 + 2.0 * K2 + 2.0 * K3 + K4);
  // Rows in the error state of x+: the quaternion rows by G(q+)^T / |y_q|.
  const Eigen::Matrix<double, 3, 4> Gt = attitudeJacobian(y.segment<4>(kQ)).transpose() / qn;
  Eigen::Matrix<double, kNe, 10> R;
  R.topRows<3>() = Y.middleRows<3>(kP);
  R.middleRows<3>(3).noalias() = Gt * Y.middleRows<4>(kQ);
  R.bottomRows<6>() = Y.bottomRows<6>();
  Ae->setZero();
  Ae->block<3, 3>(0, 0).setIdentity();
  Ae->block<3, 3>(0, 6).setIdentity() *= h;
  Ae->block<3, 3>(6, 6).setIdentity();
  Ae->middleCols<3>(3) = R.leftCols<3>();
  Ae->middleCols<3>(9) = R.middleCols<3>(3);
  *Be = R.rightCols<4>();
  return y;
}

StateVec QuadModel::hoverState(const Vec3& p) const {
  StateVec x = StateVec::Zero();
  x.segment<3>(kP) = p;
  x(kQ) = 1.0;
  return x;
}

Vec3 QuadModel::acceleration(const StateVec& x, const InputVec& u) const {
  return bodyZ(x.segment<4>(kQ)) * (alloc_.row(0).dot(u) / vehicle_.mass) -
         Vec3(0, 0, vehicle_.gravity);
}

}  // namespace altro
}  // namespace quadplan
