#pragma once
// The plugin glue: parameters, calibration, subscription and the factor family. The work is in StereoOdometry.
#include <memory>

#include "lvio/plugin.hpp"
#include "stereo_odometry.hpp"

namespace lvio::stereo {

class StereoPlugin final : public Plugin {
 public:
  static PluginSpec spec();
  void configure(PluginContext& ctx, const Params& params) override;
  void on_optimized(const OptimizationEvent& ev) override;
  const StereoOdometry* odometry() const { return odometry_.get(); }

 private:
  void on_images(const Measurement& m);
  PluginContext* ctx_ = nullptr;
  StereoRig rig_;
  std::unique_ptr<StereoOdometry> odometry_;
};

// The options a validated parameter set describes (shared with the tests and the benchmark).
OdometryOptions options_from(const Params& p);

}  // namespace lvio::stereo
