#include "lvio/euroc/euroc_source.hpp"

#include <algorithm>
#include <filesystem>

#include "lvio/euroc/sensor_yaml.hpp"
#include "lvio/sensors/dataset_files.hpp"
#include "lvio/trajectory_io.hpp"

namespace lvio::euroc {
namespace fs = std::filesystem;
using sensors::DatasetError;

std::string locate_mav0(const std::string& path) {
  sensors::require_directory(path, "EuRoC dataset folder");
  std::string dir = path;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  if (fs::is_directory(dir + "/mav0")) return dir + "/mav0";
  if (fs::path(dir).filename() == "mav0" || fs::is_directory(dir + "/cam0") || fs::is_directory(dir + "/imu0"))
    return dir;
  throw DatasetError(path + ": no mav0 folder (expected PATH/mav0/{cam0,cam1,imu0} or PATH = the mav0 folder)");
}

PluginSpec EurocSource::spec() {
  PluginSpec s;
  s.description =
      "EuRoC MAV sequence (ASL layout): cam0/cam1 stereo pairs and imu0 samples in stamp order; ground truth from "
      "state_groundtruth_estimate0 in the IMU frame.";
  s.channels = {
      {"stereo", "stereo_images", "cam0 (left) and cam1 (right) paired by stamp; distorted, not rectified"},
      {"imu", "imu", "imu0: a_RS_S [m/s²] and w_RS_S [rad/s]"},
  };
  s.params = {
      ParamSpec::text("path", "", "folder holding mav0/, or the mav0 folder itself").make_required(),
      ParamSpec::integer("max_frames", 0, "stereo pairs",
                         "stereo pairs played (IMU up to the last one's stamp); IMU samples when there is no "
                         "stereo; 0 plays everything",
                         0),
      ParamSpec::real("stereo_tolerance", 0.003, "s", "largest cam0-cam1 stamp difference within a stereo pair", 0,
                      0.025),
  };
  return s;
}

void EurocSource::configure(SourceContext& ctx, const Params& params) {
  ctx_ = &ctx;
  const std::string mav0 = locate_mav0(params.get_string("path"));
  calibration_ = Calibration{};
  calibration_.body_frame = "imu";
  pairs_.clear();
  imu_.clear();
  next_pair_ = next_imu_ = 0;

  // Kalibr's body frame B is the IMU on EuRoC (imu0's T_BS is identity); everything is re-expressed in imu0.
  Eigen::Isometry3d T_imu_B = Eigen::Isometry3d::Identity();
  if (fs::is_directory(mav0 + "/imu0")) {
    const ImuSensor imu = read_imu_yaml(mav0 + "/imu0/sensor.yaml");
    T_imu_B = imu.T_BS.inverse();
    configure_imu(mav0, imu);
  } else {
    ctx.diagnostics().warn("stream", mav0 + "/imu0 not found: no imu stream");
  }
  const bool cam0 = fs::is_directory(mav0 + "/cam0"), cam1 = fs::is_directory(mav0 + "/cam1");
  if (cam0 && cam1) {
    configure_stereo(mav0, from_seconds(params.get_double("stereo_tolerance")), T_imu_B);
  } else {
    ctx.diagnostics().warn("stream", mav0 + (cam0 ? "/cam1" : "/cam0") + " not found: no stereo stream");
  }
  if (!cam0 && !cam1 && !fs::is_directory(mav0 + "/imu0")) throw DatasetError(mav0 + ": neither cam0/cam1 nor imu0");
  if (pairs_.empty() && imu_.empty()) throw DatasetError(mav0 + ": no stereo pairs and no IMU samples to play");
  configure_ground_truth(mav0, T_imu_B);
  limit_frames(static_cast<std::size_t>(params.get_int("max_frames")));
}

void EurocSource::configure_imu(const std::string& mav0, const ImuSensor& imu) {
  auto csv = read_imu_csv(mav0 + "/imu0/data.csv");
  warn_all("csv", csv.problems);
  imu_ = std::move(csv.rows);
  if (imu_.empty()) {
    ctx_->diagnostics().warn("stream", mav0 + "/imu0/data.csv has no usable rows: no imu stream");
    return;
  }
  imu_channel_ = ctx_->channel("imu");
  ChannelCalibration& c = calibration_.channels["imu"];
  c.T_body_sensor = Eigen::Isometry3d::Identity();  // T_imu_B T_BS: the IMU is the body
  c.imu = imu.noise;
  c.values["rate_hz"] = imu.noise.rate_hz;
}

void EurocSource::configure_stereo(const std::string& mav0, Timestamp tolerance, const Eigen::Isometry3d& T_imu_B) {
  const CameraSensor left = read_camera_yaml(mav0 + "/cam0/sensor.yaml");
  const CameraSensor right = read_camera_yaml(mav0 + "/cam1/sensor.yaml");
  if (left.intrinsics.width != right.intrinsics.width || left.intrinsics.height != right.intrinsics.height)
    throw DatasetError(mav0 + "/cam1/sensor.yaml: resolution: differs from cam0's");
  auto left_rows = read_camera_csv(mav0 + "/cam0/data.csv");
  auto right_rows = read_camera_csv(mav0 + "/cam1/data.csv");
  warn_all("csv", left_rows.problems);
  warn_all("csv", right_rows.problems);
  StereoPairing pairing = pair_by_stamp(left_rows.rows, right_rows.rows, tolerance);
  if (pairing.unpaired_left + pairing.unpaired_right > 0) {
    ctx_->diagnostics().warn("stereo_pairing", mav0 + "/cam0, cam1: " + std::to_string(pairing.unpaired_left) +
                                                   " cam0 and " + std::to_string(pairing.unpaired_right) +
                                                   " cam1 images have no partner within " +
                                                   format_number(to_seconds(tolerance)) + " s; they are not played");
    ctx_->diagnostics().count("images_unpaired",
                              static_cast<std::int64_t>(pairing.unpaired_left + pairing.unpaired_right));
  }
  pairs_ = std::move(pairing.pairs);
  if (pairs_.empty()) {
    ctx_->diagnostics().warn("stream", mav0 + "/cam0, cam1: no stereo pairs: no stereo stream");
    return;
  }
  left_dir_ = mav0 + "/cam0/data/";
  right_dir_ = mav0 + "/cam1/data/";
  width_ = left.intrinsics.width;
  height_ = left.intrinsics.height;
  stereo_channel_ = ctx_->channel("stereo");
  ChannelCalibration& c = calibration_.channels["stereo"];
  c.T_body_sensor = T_imu_B * left.T_BS;
  c.T_left_right = left.T_BS.inverse() * right.T_BS;
  c.cameras = {left.intrinsics, right.intrinsics};
  c.rectified = false;
  c.values["baseline_m"] = c.T_left_right.translation().norm();
  c.values["rate_hz"] = left.rate_hz;
}

void EurocSource::configure_ground_truth(const std::string& mav0, const Eigen::Isometry3d& T_imu_B) {
  truth_.clear();
  const std::string dir = mav0 + "/state_groundtruth_estimate0";
  if (!fs::is_regular_file(dir + "/data.csv")) return;
  // The file holds the pose of its sensor S (T_BS in its sensor.yaml); the body pose is T_world_S (T_imu_B T_BS)^-1.
  const Eigen::Isometry3d T_B_S = fs::is_regular_file(dir + "/sensor.yaml") ? read_sensor_pose(dir + "/sensor.yaml")
                                                                            : Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d T_S_body = (T_imu_B * T_B_S).inverse();
  try {
    truth_ = read_euroc(dir + "/data.csv");
  } catch (const std::runtime_error& e) {
    throw DatasetError(e.what());
  }
  for (auto& p : truth_) p.pose = p.pose * T_S_body;
}

void EurocSource::limit_frames(std::size_t max_frames) {
  if (max_frames == 0) return;
  if (pairs_.empty()) {
    imu_.resize(std::min(imu_.size(), max_frames));
  } else {
    pairs_.resize(std::min(pairs_.size(), max_frames));
    const Timestamp end = pairs_.back().left.stamp;
    imu_.erase(
        std::upper_bound(imu_.begin(), imu_.end(), end, [](Timestamp t, const ImuRow& r) { return t < r.stamp; }),
        imu_.end());
  }
  if (!imu_.empty() || !pairs_.empty()) {
    const Timestamp end = std::max(imu_.empty() ? 0 : imu_.back().stamp, pairs_.empty() ? 0 : pairs_.back().left.stamp);
    truth_.erase(std::upper_bound(truth_.begin(), truth_.end(), end,
                                  [](Timestamp t, const StampedPose& p) { return t < p.stamp; }),
                 truth_.end());
  }
}

void EurocSource::warn_all(const std::string& kind, const std::vector<std::string>& problems) {
  for (const auto& p : problems) ctx_->diagnostics().warn(kind, p);
  if (!problems.empty()) ctx_->diagnostics().count("csv_rows_skipped", static_cast<std::int64_t>(problems.size()));
}

std::optional<std::size_t> EurocSource::frame_count() const { return pairs_.empty() ? imu_.size() : pairs_.size(); }

MeasurementPtr EurocSource::next() {
  while (next_imu_ < imu_.size() || next_pair_ < pairs_.size()) {
    const bool imu_first = next_pair_ == pairs_.size() ||
                           (next_imu_ < imu_.size() && imu_[next_imu_].stamp <= pairs_[next_pair_].left.stamp);
    if (imu_first) {
      const ImuRow& r = imu_[next_imu_++];
      return std::make_shared<Measurement>(Measurement{r.stamp, imu_channel_, r.sample});
    }
    const StereoPairRows& pair = pairs_[next_pair_++];
    if (!ctx_->wanted(stereo_channel_)) continue;  // nobody reads images: skip decoding them
    if (auto m = read_pair(pair)) return m;
  }
  return nullptr;
}

MeasurementPtr EurocSource::read_pair(const StereoPairRows& pair) {
  auto skip = [this](const std::string& why) {
    ctx_->diagnostics().warn("image", why + "; stereo pair skipped");
    ctx_->diagnostics().count("stereo_pairs_skipped");
    return nullptr;
  };
  StereoImages images;
  for (const auto& [path, image] : {std::pair{left_dir_ + pair.left.filename, &images.left},
                                    std::pair{right_dir_ + pair.right.filename, &images.right}}) {
    std::string error;
    auto loaded = sensors::load_gray_image(path, error);
    if (!loaded) return skip(error);
    if (loaded->width != width_ || loaded->height != height_)
      return skip(path + ": " + std::to_string(loaded->width) + "x" + std::to_string(loaded->height) +
                  " pixels, sensor.yaml says " + std::to_string(width_) + "x" + std::to_string(height_));
    *image = std::move(*loaded);
  }
  ctx_->diagnostics().count("stereo_pairs");
  return std::make_shared<Measurement>(Measurement{pair.left.stamp, stereo_channel_, std::move(images)});
}

}  // namespace lvio::euroc
