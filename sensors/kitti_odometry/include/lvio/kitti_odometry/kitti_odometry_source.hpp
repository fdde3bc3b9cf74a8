#pragma once
// The kitti_odometry source: one KITTI odometry sequence played frame by frame, read lazily in next().
#include <string>
#include <vector>

#include "lvio/kitti_odometry/sequence_files.hpp"
#include "lvio/source.hpp"

namespace lvio::kitti_odometry {

class KittiOdometrySource final : public Source {
 public:
  static PluginSpec spec();
  void configure(SourceContext& ctx, const Params& params) override;
  // Per frame, in times.txt order: the stereo pair, then the scan, both at the frame's stamp.
  MeasurementPtr next() override;
  std::optional<std::size_t> frame_count() const override { return end_ - begin_; }
  std::vector<StampedPose> ground_truth() const override { return truth_; }
  Calibration calibration() const override { return calibration_; }

 private:
  MeasurementPtr read_stereo(std::size_t frame);
  MeasurementPtr read_scan(std::size_t frame);
  void find_image_size();

  SourceContext* ctx_ = nullptr;
  SequenceFiles files_;
  std::vector<Timestamp> stamps_;
  std::size_t begin_ = 0, end_ = 0, cursor_ = 0;
  bool scan_next_ = false;  // the current frame's stereo pair is done; its scan comes next
  bool has_stereo_ = false, has_velodyne_ = false;
  std::string stereo_channel_, velodyne_channel_;
  int width_ = 0, height_ = 0;
  Calibration calibration_;
  std::vector<StampedPose> truth_;
};

}  // namespace lvio::kitti_odometry
