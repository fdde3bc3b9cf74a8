#pragma once
// IMU preintegration between two keyframes, VINS-Mono style: mid-point integration of the bias-corrected samples,
// the 15×15 error-state covariance (the sensor's noise and the mid-point rule's own error, which coarse samples of
// a moving vehicle make large) and the Jacobian of the deltas with respect to the biases (for the first-order
// correction in the factor), plus re-integration when the bias estimate has moved too far from the point the
// deltas were linearized at. Error-state order: [δp, δθ, δv, δb_a, δb_g].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace lvio::imu {

enum StateIndex : int { kP = 0, kR = 3, kV = 6, kBa = 9, kBg = 12 };
using Matrix15 = Eigen::Matrix<double, 15, 15>;

// Continuous-time densities, the units Kalibr and the sources report.
struct NoiseDensities {
  double acc_n = 0.1;    // m/s²/√Hz
  double gyr_n = 0.01;   // rad/s/√Hz
  double acc_w = 0.001;  // m/s³/√Hz
  double gyr_w = 1e-4;   // rad/s²/√Hz
};

// Position, velocity (world) and attitude (R_world_body) at one instant.
struct NavState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

class Preintegration {
 public:
  // acc0/gyr0: the sample at the start instant (body frame); ba/bg: the bias linearization point.
  Preintegration(const Eigen::Vector3d& acc0, const Eigen::Vector3d& gyr0, const Eigen::Vector3d& ba,
                 const Eigen::Vector3d& bg, const NoiseDensities& noise);

  // The next sample, dt seconds after the previous one (dt > 0).
  void push(double dt, const Eigen::Vector3d& acc, const Eigen::Vector3d& gyr);
  // Integrates the same samples again about a new bias linearization point.
  void repropagate(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg);

  double sum_dt() const { return sum_dt_; }
  std::size_t steps() const { return steps_.size(); }
  const Eigen::Vector3d& delta_p() const { return delta_p_; }
  const Eigen::Vector3d& delta_v() const { return delta_v_; }
  const Eigen::Quaterniond& delta_q() const { return delta_q_; }
  const Matrix15& jacobian() const { return jacobian_; }  // d(error at end)/d(error at start); bias columns used
  const Matrix15& covariance() const { return covariance_; }
  const Eigen::Vector3d& linearized_ba() const { return ba_; }
  const Eigen::Vector3d& linearized_bg() const { return bg_; }

  // The deltas corrected to first order for biases (ba, bg) instead of the linearization point.
  NavState corrected(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) const;
  // The state at the end from the state at the start, with world gravity g (m/s², pointing down).
  NavState predict(const NavState& start, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                   const Eigen::Vector3d& g) const;

 private:
  struct Step {
    double dt;
    Eigen::Vector3d acc, gyr;
  };
  void reset();
  void integrate(const Step& s);

  NoiseDensities noise_;
  Eigen::Vector3d acc0_, gyr0_;  // the first sample, kept for repropagate
  Eigen::Vector3d ba_, bg_;
  std::vector<Step> steps_;
  // Running state
  Eigen::Vector3d acc_prev_, gyr_prev_;
  Eigen::Vector3d acc_before_, gyr_before_;  // the sample before acc_prev_, dt_before_ earlier (0: none yet)
  double dt_before_ = 0;
  double sum_dt_ = 0;
  Eigen::Vector3d delta_p_, delta_v_;
  Eigen::Quaterniond delta_q_;
  Matrix15 jacobian_, covariance_;
};

}  // namespace lvio::imu
