#pragma once
// The KITTI raw source: stereo, Velodyne, IMU and GPS of one drive, in stamp order, read lazily.
#include <memory>

#include "lvio/kitti_raw/drive.hpp"
#include "lvio/source.hpp"

namespace lvio::kitti_raw {

class KittiRawSource final : public Source {
 public:
  static PluginSpec spec();
  void configure(SourceContext& ctx, const Params& params) override;
  MeasurementPtr next() override;
  std::optional<std::size_t> frame_count() const override { return frames_; }
  std::vector<StampedPose> ground_truth() const override { return truth_; }
  Calibration calibration() const override { return calibration_; }
  const Drive& drive() const { return drive_; }

 private:
  enum class Kind { Stereo, Velodyne, Imu, Gps };
  struct Event {
    Timestamp stamp;
    Kind kind;
    std::size_t item;  // position in the stream's kept frames
  };
  MeasurementPtr make(const Event& e);
  const std::string& channel_of(Kind kind) const;
  MeasurementPtr make_stereo(const Event& e);
  MeasurementPtr make_velodyne(const Event& e);

  SourceContext* ctx_ = nullptr;
  Drive drive_;
  std::vector<Event> events_;
  std::size_t cursor_ = 0;
  std::size_t frames_ = 0;
  std::vector<StampedPose> truth_;
  Calibration calibration_;
  std::string ch_stereo_, ch_velodyne_, ch_imu_, ch_gps_;
  bool use_receiver_ = false;
};

}  // namespace lvio::kitti_raw
