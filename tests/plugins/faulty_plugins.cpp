// Plugins that are wrong on purpose, one per loader error. FAULT selects which one this build is.
#include "lvio/plugin.hpp"

namespace {
class Throwing final : public lvio::Plugin {
 public:
  static lvio::PluginSpec spec() { return {}; }
  void configure(lvio::PluginContext&, const lvio::Params&) override {
    throw std::runtime_error("calibration file missing");
  }
};
}  // namespace

#if FAULT == 1  // ABI from the future
extern "C" __attribute__((visibility("default"))) const lvio::PluginEntry* lvio_plugin_entry() {
  static const lvio::PluginEntry e{lvio::kAbiVersion + 1,
                                   "wrong_abi",
                                   lvio::PluginKind::Plugin,
                                   &Throwing::spec,
                                   []() -> lvio::Plugin* { return new Throwing(); },
                                   nullptr};
  return &e;
}
#elif FAULT == 2  // configure throws
LVIO_EXPORT_PLUGIN(Throwing, "throws_on_configure")
#elif FAULT == 3  // file name and plugin name disagree
LVIO_EXPORT_PLUGIN(Throwing, "someone_else")
#elif FAULT == 4  // no entry point at all
extern "C" __attribute__((visibility("default"))) int lvio_not_the_entry() { return 0; }
#elif FAULT == 5  // the factory returns no plugin
extern "C" __attribute__((visibility("default"))) const lvio::PluginEntry* lvio_plugin_entry() {
  static const lvio::PluginEntry e{lvio::kAbiVersion,
                                   "null_factory",
                                   lvio::PluginKind::Plugin,
                                   &Throwing::spec,
                                   []() -> lvio::Plugin* { return nullptr; },
                                   nullptr};
  return &e;
}
#elif FAULT == 6  // describe() throws
extern "C" __attribute__((visibility("default"))) const lvio::PluginEntry* lvio_plugin_entry() {
  static const lvio::PluginEntry e{lvio::kAbiVersion,
                                   "throws_on_describe",
                                   lvio::PluginKind::Plugin,
                                   []() -> lvio::PluginSpec { throw std::runtime_error("spec table is broken"); },
                                   []() -> lvio::Plugin* { return new Throwing(); },
                                   nullptr};
  return &e;
}
#elif FAULT == 7  // reports a frame pose per odometry message and never makes a keyframe (a tracker that never
                  // initializes)
namespace {
class FramesOnly final : public lvio::Plugin {
 public:
  static lvio::PluginSpec spec() {
    lvio::PluginSpec s;
    s.channels = {{"odom", "custom:lvio.odometry_increment", "any stream with a frame rate"}};
    return s;
  }
  void configure(lvio::PluginContext& ctx, const lvio::Params&) override {
    ctx.subscribe(ctx.channel("odom"),
                  [&ctx](const lvio::Measurement& m) { ctx.report_frame_pose(m.stamp, Eigen::Isometry3d::Identity()); });
  }
};
}  // namespace
LVIO_EXPORT_PLUGIN(FramesOnly, "frames_only")
#endif
