#pragma once
// Visual-inertial initialization over a window of keyframes whose poses come from vision, in the paper's steps:
//  1. gravity from the mean accelerometer (rotated to world with the keyframe rotations), velocities from finite
//     differences of the keyframe positions;
//  2. an inertial-only optimization of velocities, biases and the gravity direction with the poses held fixed;
// and the checks that decide whether the result can be handed to the full VIO (step 3, done by the plugin).
#include <memory>
#include <string>
#include <vector>

#include "preintegration.hpp"
#include "lvio/measurement.hpp"

namespace lvio::imu {

struct InitKeyframe {
  Timestamp stamp = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // R_world_body from vision
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

struct InitSettings {
  double gravity_magnitude = 9.81007;    // m/s²
  double accel_bias_sigma = 0.2;         // m/s², prior around zero
  double gyro_bias_sigma = 0.1;          // rad/s, prior around zero
  double max_accel_residual = 0.5;       // m/s², RMS mismatch of IMU and vision accelerations
  double min_excitation = 0.1;           // m/s², spread of the world-frame specific force while moving
  double standstill_translation = 0.02;  // m
  double standstill_rotation = 0.02;     // rad
  int max_iterations = 30;
};

struct InitResult {
  bool ok = false;
  std::string reason;                          // why not, when !ok
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // world, m/s², pointing down
  std::vector<Eigen::Vector3d> velocities, accel_biases, gyro_biases;  // per keyframe
  std::vector<Preintegration> preintegrations;  // re-integrated at the estimated biases
  double accel_residual = 0;                    // m/s², RMS
  double excitation = 0;                        // m/s²
  bool standstill = false;
};

// kfs.size() == pre.size() + 1; pre[k] spans kfs[k] to kfs[k+1].
InitResult initialize(const std::vector<InitKeyframe>& kfs, std::vector<Preintegration> pre,
                      const InitSettings& settings);

}  // namespace lvio::imu
