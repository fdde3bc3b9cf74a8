#include "initializer.hpp"

#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>

#include "bias_prior_factor.hpp"
#include "imu_preintegration_factor.hpp"
#include "lvio/so3.hpp"

namespace lvio::imu {
namespace {

struct Unknowns {
  std::vector<Eigen::Vector3d> v, ba, bg;
  Eigen::Vector3d dir;
};

// Step 1: finite-difference velocities, and gravity from Σ R_k Δv_k = v_last − v_0 − g·T.
Unknowns first_guess(const std::vector<InitKeyframe>& kfs, const std::vector<Preintegration>& pre) {
  const std::size_t n = kfs.size();
  Unknowns u;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = k + 1 == n ? n - 1 : k + 1;
    u.v.push_back((kfs[b].p - kfs[a].p) / to_seconds(kfs[b].stamp - kfs[a].stamp));
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k + 1 < n; ++k) sum += kfs[k].q * pre[k].delta_v();
  u.dir = -(sum - (u.v.back() - u.v.front())).normalized();
  u.ba.assign(n, pre.front().linearized_ba());
  u.bg.assign(n, pre.front().linearized_bg());
  return u;
}

// Step 2: poses fixed, everything else free.
bool solve(std::vector<InitKeyframe> kfs, const std::vector<Preintegration>& pre, Unknowns& u,
           const InitSettings& s) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::EigenQuaternionManifold quat;
  ceres::SphereManifold<3> sphere;
  std::vector<Eigen::Vector4d> q(kfs.size());
  for (std::size_t k = 0; k < kfs.size(); ++k) {
    q[k] = kfs[k].q.normalized().coeffs();
    problem.AddParameterBlock(q[k].data(), 4, &quat);
    problem.SetParameterBlockConstant(q[k].data());
    problem.AddParameterBlock(kfs[k].p.data(), 3);
    problem.SetParameterBlockConstant(kfs[k].p.data());
  }
  problem.AddParameterBlock(u.dir.data(), 3, &sphere);
  for (std::size_t k = 0; k + 1 < kfs.size(); ++k) {
    auto* f = new ImuPreintegrationFactor(std::make_shared<Preintegration>(pre[k]), s.gravity_magnitude);
    problem.AddResidualBlock(f, nullptr,
                             {q[k].data(), kfs[k].p.data(), u.v[k].data(), u.ba[k].data(), u.bg[k].data(),
                              q[k + 1].data(), kfs[k + 1].p.data(), u.v[k + 1].data(), u.ba[k + 1].data(),
                              u.bg[k + 1].data(), u.dir.data()});
  }
  problem.AddResidualBlock(new BiasPriorFactor(Eigen::Vector3d::Zero(), s.accel_bias_sigma), nullptr, u.ba[0].data());
  problem.AddResidualBlock(new BiasPriorFactor(Eigen::Vector3d::Zero(), s.gyro_bias_sigma), nullptr, u.bg[0].data());
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = s.max_iterations;
  opt.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  return summary.termination_type != ceres::FAILURE && u.dir.allFinite();
}

}  // namespace

InitResult initialize(const std::vector<InitKeyframe>& kfs, std::vector<Preintegration> pre,
                      const InitSettings& s) {
  InitResult res;
  if (kfs.size() < 3 || pre.size() + 1 != kfs.size()) {
    res.reason = "need at least 3 keyframes joined by preintegrations";
    return res;
  }
  Unknowns u = first_guess(kfs, pre);
  // Ceres aborts on a non-finite value on a manifold; a bad pose or sample must cost one attempt, not the run.
  bool finite = u.dir.allFinite();
  for (const auto& v : u.v) finite = finite && v.allFinite();
  for (const auto& p : pre) finite = finite && p.delta_p().allFinite() && p.covariance().allFinite();
  if (!finite) {
    res.reason = "non-finite first guess (poses or preintegrations)";
    return res;
  }
  // Two passes: the second re-integrates each interval about the biases the first found, so the result does not
  // lean on the first-order bias correction when the biases start far from zero.
  for (int pass = 0; pass < 2; ++pass) {
    if (!solve(kfs, pre, u, s)) {
      res.reason = "inertial-only solve failed";
      return res;
    }
    for (std::size_t k = 0; k < pre.size(); ++k) pre[k].repropagate(u.ba[k], u.bg[k]);
  }

  // Checks: the IMU must agree with the vision poses, and unless the vehicle stands still the motion must excite
  // the accelerometer, because otherwise its bias is indistinguishable from a tilt of gravity and the split rests
  // on the prior alone, with finite-difference velocities of a moving camera folded into it.
  const Eigen::Vector3d g = s.gravity_magnitude * u.dir;
  double sq = 0;
  std::vector<Eigen::Vector3d> force;
  for (std::size_t k = 0; k < pre.size(); ++k) {
    const double T = pre[k].sum_dt();
    const NavState d = pre[k].corrected(u.ba[k], u.bg[k]);
    const Eigen::Matrix3d RiT = kfs[k].q.toRotationMatrix().transpose();
    const Eigen::Vector3d ev = (RiT * (u.v[k + 1] - u.v[k] - g * T) - d.v) / T;
    const Eigen::Vector3d ep =
        2 * (RiT * (kfs[k + 1].p - kfs[k].p - u.v[k] * T - 0.5 * g * T * T) - d.p) / (T * T);
    sq += ev.squaredNorm() + ep.squaredNorm();
    force.push_back(kfs[k].q * d.v / T);
  }
  res.accel_residual = std::sqrt(sq / static_cast<double>(2 * pre.size()));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& f : force) mean += f / static_cast<double>(force.size());
  double spread = 0;
  for (const auto& f : force) spread += (f - mean).squaredNorm() / static_cast<double>(force.size());
  res.excitation = std::sqrt(spread);
  double max_t = 0, max_r = 0;
  for (const auto& k : kfs) {
    max_t = std::max(max_t, (k.p - kfs.front().p).norm());
    max_r = std::max(max_r, rotation_log(Eigen::Quaterniond(kfs.front().q.conjugate() * k.q)).norm());
  }
  res.standstill = max_t <= s.standstill_translation && max_r <= s.standstill_rotation;
  res.gravity = g;
  res.velocities = u.v;
  res.accel_biases = u.ba;
  res.gyro_biases = u.bg;
  res.preintegrations = std::move(pre);
  char buf[160];
  if (res.accel_residual > s.max_accel_residual) {
    std::snprintf(buf, sizeof buf, "IMU and vision disagree: acceleration residual %.3f m/s² > %.3f",
                  res.accel_residual, s.max_accel_residual);
    res.reason = buf;
  } else if (!res.standstill && res.excitation < s.min_excitation) {
    std::snprintf(buf, sizeof buf, "motion not exciting enough: specific-force spread %.3f m/s² < %.3f",
                  res.excitation, s.min_excitation);
    res.reason = buf;
  } else {
    res.ok = true;
  }
  return res;
}

}  // namespace lvio::imu
