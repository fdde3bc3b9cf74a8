#include "lvio/kitti_odometry/kitti_odometry_source.hpp"

#include <algorithm>

#include "lvio/kitti_odometry/calib_file.hpp"
#include "lvio/kitti_odometry/velodyne_scan.hpp"
#include "lvio/sensors/dataset_files.hpp"

namespace lvio::kitti_odometry {
namespace {

ChannelCalibration stereo_calibration(const CalibFile& calib, int width, int height) {
  const Matrix34d& P0 = calib.projections.at(0);
  const Matrix34d& P1 = calib.projections.at(1);
  ChannelCalibration c;
  c.T_body_sensor = cam0_from_camera(P0);  // identity: cam0 is the body frame
  c.T_left_right = c.T_body_sensor.inverse() * cam0_from_camera(P1);
  c.cameras = {intrinsics_from_projection(P0, width, height), intrinsics_from_projection(P1, width, height)};
  c.rectified = true;
  c.values["baseline_m"] = c.T_left_right.translation().norm();
  return c;
}

ChannelCalibration velodyne_calibration(const CalibFile& calib) {
  ChannelCalibration c;
  c.T_body_sensor = *calib.T_cam0_velo;
  c.values["rings"] = kHdl64Rings;
  return c;
}

}  // namespace

PluginSpec KittiOdometrySource::spec() {
  PluginSpec s;
  s.description =
      "KITTI odometry sequence: rectified gray stereo (image_0/image_1) and Velodyne HDL-64E scans at the times.txt "
      "stamps; ground truth from poses/NN.txt in the left camera frame.";
  s.channels = {
      {"stereo", "stereo_images", "rectified gray pair from image_0 (left) and image_1 (right)"},
      {"velodyne", "point_cloud", "HDL-64E scan in the Velodyne frame: x y z reflectance, ring derived, no times"},
  };
  s.params = {
      ParamSpec::text("path", "", "dataset folder holding sequences/ and poses/").make_required(),
      ParamSpec::text("sequence", "00", "sequence number, as its folder under sequences/ is named"),
      ParamSpec::integer("start_frame", 0, "frames", "first frame played", 0),
      ParamSpec::integer("max_frames", 0, "frames", "frames played from start_frame; 0 plays to the end", 0),
  };
  return s;
}

void KittiOdometrySource::configure(SourceContext& ctx, const Params& params) {
  ctx_ = &ctx;
  files_ = locate_sequence(params.get_string("path"), params.get_string("sequence"));
  stamps_ = read_frame_stamps(files_);
  const auto start = static_cast<std::size_t>(params.get_int("start_frame"));
  const auto max = static_cast<std::size_t>(params.get_int("max_frames"));
  if (start >= stamps_.size())
    throw ConfigError(params.where("start_frame") + ": sequence " + files_.sequence + " has only " +
                      std::to_string(stamps_.size()) + " frames");
  begin_ = cursor_ = start;
  end_ = max == 0 ? stamps_.size() : std::min(stamps_.size(), start + max);

  has_stereo_ = has_files(files_.left_dir()) && has_files(files_.right_dir());
  has_velodyne_ = has_files(files_.velodyne_dir());
  if (!has_stereo_)
    ctx.diagnostics().warn("stream",
                           files_.left_dir() + " or " + files_.right_dir() + " has no images: no stereo stream");
  if (!has_velodyne_) ctx.diagnostics().warn("stream", files_.velodyne_dir() + " has no scans: no velodyne stream");
  if (!has_stereo_ && !has_velodyne_)
    throw sensors::DatasetError(files_.dir + ": neither image_0/image_1 images nor velodyne scans");

  const CalibFile calib = read_calib_file(files_.calib());
  if (has_velodyne_ && !calib.T_cam0_velo)
    throw sensors::DatasetError(files_.calib() + ": Tr: missing (the Velodyne-to-cam0 transform)");
  calibration_ = Calibration{};
  calibration_.body_frame = "cam0";
  if (has_stereo_) {
    find_image_size();
    stereo_channel_ = ctx.channel("stereo");
    calibration_.channels["stereo"] = stereo_calibration(calib, width_, height_);
  }
  if (has_velodyne_) {
    velodyne_channel_ = ctx.channel("velodyne");
    calibration_.channels["velodyne"] = velodyne_calibration(calib);
  }

  const std::vector<StampedPose> all = read_ground_truth(files_, stamps_);
  truth_.clear();
  if (!all.empty())
    truth_.assign(all.begin() + static_cast<std::ptrdiff_t>(begin_), all.begin() + static_cast<std::ptrdiff_t>(end_));
}

// The image size the calibration reports: that of the first readable left image of the played frames.
void KittiOdometrySource::find_image_size() {
  for (std::size_t frame = begin_; frame < end_; ++frame) {
    std::string error;
    if (const auto image = sensors::load_gray_image(files_.left_image(frame), error)) {
      width_ = image->width;
      height_ = image->height;
      return;
    }
  }
  throw sensors::DatasetError(files_.left_dir() + ": no readable image among the frames to play");
}

MeasurementPtr KittiOdometrySource::next() {
  while (cursor_ < end_) {
    const std::size_t frame = cursor_;
    if (!scan_next_) {
      scan_next_ = true;
      if (has_stereo_ && ctx_->wanted(stereo_channel_))
        if (auto m = read_stereo(frame)) return m;
    }
    scan_next_ = false;
    ++cursor_;
    if (has_velodyne_ && ctx_->wanted(velodyne_channel_))
      if (auto m = read_scan(frame)) return m;
  }
  return nullptr;
}

MeasurementPtr KittiOdometrySource::read_stereo(std::size_t frame) {
  StereoImages pair;
  for (const auto& [path, image] :
       {std::pair{files_.left_image(frame), &pair.left}, std::pair{files_.right_image(frame), &pair.right}}) {
    std::string error;
    auto loaded = sensors::load_gray_image(path, error);
    if (!loaded) {
      ctx_->diagnostics().warn("image", error + "; frame skipped");
      ctx_->diagnostics().count("stereo_frames_skipped");
      return nullptr;
    }
    if (loaded->width != width_ || loaded->height != height_) {
      ctx_->diagnostics().warn("image", path + ": " + std::to_string(loaded->width) + "x" +
                                            std::to_string(loaded->height) + " pixels, the sequence's are " +
                                            std::to_string(width_) + "x" + std::to_string(height_) + "; frame skipped");
      ctx_->diagnostics().count("stereo_frames_skipped");
      return nullptr;
    }
    *image = std::move(*loaded);
  }
  ctx_->diagnostics().count("stereo_frames");
  return std::make_shared<Measurement>(Measurement{stamps_[frame], stereo_channel_, std::move(pair)});
}

MeasurementPtr KittiOdometrySource::read_scan(std::size_t frame) {
  std::string error;
  auto cloud = read_velodyne_scan(files_.scan(frame), error);
  if (!cloud) {
    ctx_->diagnostics().warn("velodyne", error + "; scan skipped");
    ctx_->diagnostics().count("velodyne_scans_skipped");
    return nullptr;
  }
  if (!cloud->has_ring) {
    ctx_->diagnostics().warn("velodyne_ring", files_.scan(frame) + ": laser rings not found; ring left at -1");
    ctx_->diagnostics().count("velodyne_scans_without_ring");
  }
  ctx_->diagnostics().count("velodyne_scans");
  return std::make_shared<Measurement>(Measurement{stamps_[frame], velodyne_channel_, std::move(*cloud)});
}

}  // namespace lvio::kitti_odometry
