#pragma once
// The state the estimator solves for at each keyframe: X = [R, p, v, b_a, b_g] in the world frame.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "lvio/measurement.hpp"

namespace lvio {

using KeyframeId = std::uint64_t;

// Parameter blocks of one keyframe, in the layout the solver sees. Rotation is a unit quaternion (x, y, z, w)
// on Ceres' EigenQuaternionManifold, so updates stay on SO(3).
enum class StateBlock { Rotation, Position, Velocity, AccelBias, GyroBias };
inline constexpr int state_block_size(StateBlock b) { return b == StateBlock::Rotation ? 4 : 3; }

// Body (IMU) frame pose and motion state at one instant.
struct KeyframeState {
  KeyframeId id = 0;
  Timestamp stamp = 0;
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // R_world_body
  Eigen::Vector3d position = Eigen::Vector3d::Zero();            // p_world_body, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();            // m/s in world
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();          // m/s²
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();           // rad/s

  Eigen::Isometry3d pose() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rotation.normalized().toRotationMatrix();
    T.translation() = position;
    return T;
  }
  void set_pose(const Eigen::Isometry3d& T) {
    rotation = Eigen::Quaterniond(T.rotation()).normalized();
    position = T.translation();
  }
};

// The solver's layout of one keyframe's state, [q_x q_y q_z q_w | p | v | b_a | b_g]: written once, here, and used
// by the graph and by anything that hands a keyframe's blocks to a cost function.
inline constexpr int kStateSize = 16;
using PackedState = std::array<double, kStateSize>;
inline constexpr int state_block_offset(StateBlock b) {
  switch (b) {
    case StateBlock::Rotation:
      return 0;
    case StateBlock::Position:
      return 4;
    case StateBlock::Velocity:
      return 7;
    case StateBlock::AccelBias:
      return 10;
    case StateBlock::GyroBias:
      return 13;
  }
  return 0;
}

inline PackedState pack_state(const KeyframeState& s) {
  PackedState v{};
  const Eigen::Quaterniond q = s.rotation.normalized();
  v[0] = q.x();
  v[1] = q.y();
  v[2] = q.z();
  v[3] = q.w();
  for (int i = 0; i < 3; ++i) {
    v[4 + i] = s.position[i];
    v[7 + i] = s.velocity[i];
    v[10 + i] = s.accel_bias[i];
    v[13 + i] = s.gyro_bias[i];
  }
  return v;
}

// Keeps s.id and s.stamp.
inline void unpack_state(const PackedState& v, KeyframeState& s) {
  s.rotation = Eigen::Quaterniond(v[3], v[0], v[1], v[2]).normalized();
  for (int i = 0; i < 3; ++i) {
    s.position[i] = v[4 + i];
    s.velocity[i] = v[7 + i];
    s.accel_bias[i] = v[10 + i];
    s.gyro_bias[i] = v[13 + i];
  }
}

}  // namespace lvio
