#pragma once
// The euroc source: a EuRoC MAV sequence in the ASL layout (mav0/{cam0,cam1,imu0,state_groundtruth_estimate0}),
// stereo pairs and IMU samples merged by stamp. data.csv files are read in configure(), images lazily in next().
#include <string>
#include <vector>

#include "lvio/euroc/data_csv.hpp"
#include "lvio/euroc/sensor_yaml.hpp"
#include "lvio/euroc/stereo_pairs.hpp"
#include "lvio/source.hpp"

namespace lvio::euroc {

class EurocSource final : public Source {
 public:
  static PluginSpec spec();
  void configure(SourceContext& ctx, const Params& params) override;
  // In stamp order; an IMU sample and a stereo pair at the same stamp come IMU first.
  MeasurementPtr next() override;
  std::optional<std::size_t> frame_count() const override;
  std::vector<StampedPose> ground_truth() const override { return truth_; }
  Calibration calibration() const override { return calibration_; }

 private:
  void configure_stereo(const std::string& mav0, Timestamp tolerance, const Eigen::Isometry3d& T_imu_B);
  void configure_imu(const std::string& mav0, const ImuSensor& imu);
  void configure_ground_truth(const std::string& mav0, const Eigen::Isometry3d& T_imu_B);
  void limit_frames(std::size_t max_frames);
  void warn_all(const std::string& kind, const std::vector<std::string>& problems);
  MeasurementPtr read_pair(const StereoPairRows& pair);

  SourceContext* ctx_ = nullptr;
  std::string left_dir_, right_dir_;
  std::vector<StereoPairRows> pairs_;
  std::vector<ImuRow> imu_;
  std::size_t next_pair_ = 0, next_imu_ = 0;
  int width_ = 0, height_ = 0;
  std::string stereo_channel_, imu_channel_;
  Calibration calibration_;
  std::vector<StampedPose> truth_;
};

// PATH/mav0 when it exists, else PATH itself if it is a mav0 folder (named so, or holding cam0 or imu0); throws
// lvio::sensors::DatasetError naming PATH otherwise.
std::string locate_mav0(const std::string& path);

}  // namespace lvio::euroc
