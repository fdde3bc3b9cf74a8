#pragma once
// The lidar plugin: parameters, calibration, subscription and the factor families. The work is in LidarOdometry.
#include <memory>

#include "lidar_odometry.hpp"
#include "lvio/plugin.hpp"

namespace lvio::lidar {

class LidarPlugin final : public Plugin {
 public:
  static PluginSpec spec();
  void configure(PluginContext& ctx, const Params& params) override;
  void on_keyframe(const KeyframeEvent& ev) override;
  const LidarOdometry* odometry() const { return odometry_.get(); }

 private:
  std::unique_ptr<LidarOdometry> odometry_;
};

}  // namespace lvio::lidar
