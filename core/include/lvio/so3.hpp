#pragma once
// SO(3) pieces every factor on keyframe rotations needs: the log map, the skew matrix, and the step from an
// analytic Jacobian in a rotation vector to the 4-wide ambient Jacobian of the keyframe's quaternion block; and
// the constant-velocity scaling of a relative motion.
#include <ceres/manifold.h>

#include <Eigen/Geometry>
#include <cmath>

namespace lvio {

// [v]×, so that skew(a) * b = a × b.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Keyframe rotations live on Ceres' EigenQuaternionManifold, which moves q (x, y, z, w) by Exp(2δ)·q. A factor
// with its Jacobian d_phi in a world-frame (left) rotation vector φ hands Ceres 2·d_phi·Pᵀ, P the manifold's
// PlusJacobian at q: P has orthonormal columns at a unit q, so Ceres' own J·P gives back exactly the tangent
// Jacobian 2·d_phi.
template <int Rows>
Eigen::Matrix<double, Rows, 4, Eigen::RowMajor> rotation_jacobian_to_ambient(const Eigen::Matrix<double, Rows, 3>& d_phi,
                                                                             const double* q_xyzw) {
  Eigen::Matrix<double, 4, 3, Eigen::RowMajor> P;
  ceres::EigenQuaternionManifold().PlusJacobian(q_xyzw, P.data());
  return 2.0 * d_phi * P.transpose();
}

// The rotation vector (SO(3) log map) of a unit quaternion, templated so Ceres' autodiff Jets pass through.
// Factors measure rotation errors with it rather than 2·vec(q): its length grows all the way to π, so a
// half-turn error is not a stationary point a solver could stall on.
template <class T>
Eigen::Matrix<T, 3, 1> rotation_log(Eigen::Quaternion<T> q) {
  using std::atan2;
  if (q.w() < T(0)) q.coeffs() = -q.coeffs();  // q and -q are the same rotation; take the short way round
  const T n = q.vec().norm();
  const T scale = n < T(1e-9) ? T(2) : T(2) * atan2(n, q.w()) / n;
  return scale * q.vec();
}

// A fraction of a relative motion at constant velocity: the rotation's angle about the same axis and the
// translation, both scaled (fraction > 1 extrapolates). Deskewing, constant-velocity prediction and pose
// interpolation all need it.
inline Eigen::Isometry3d scaled_motion(const Eigen::Isometry3d& delta, double fraction) {
  const Eigen::AngleAxisd aa(delta.rotation());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(aa.angle() * fraction, aa.axis()).toRotationMatrix();
  T.translation() = delta.translation() * fraction;
  return T;
}

}  // namespace lvio
