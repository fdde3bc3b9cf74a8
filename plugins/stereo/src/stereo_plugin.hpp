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

// Everything the plugin's parameters set: the odometry's options and the plugin's own.
struct PluginOptions {
  OdometryOptions odometry;
  double huber_px = 1.0;  // Huber threshold of the visual family
  int threads = 2;        // OpenCV threads: the stereo thread is a threaded run's critical path
};
// The options a validated parameter set describes, filled by name (shared with the tests and the benchmark).
PluginOptions plugin_options_from(const Params& p);
OdometryOptions options_from(const Params& p);

}  // namespace lvio::stereo
