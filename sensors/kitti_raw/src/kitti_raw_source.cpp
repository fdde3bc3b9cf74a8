#include "lvio/kitti_raw/kitti_raw_source.hpp"

#include <algorithm>
#include <filesystem>

#include "lvio/kitti_raw/ground_truth.hpp"
#include "lvio/kitti_raw/timestamps.hpp"
#include "lvio/sensors/dataset_files.hpp"

namespace lvio::kitti_raw {
namespace fs = std::filesystem;

PluginSpec KittiRawSource::spec() {
  PluginSpec s;
  s.description =
      "KITTI raw drive (synced 10 Hz or unsynced 'extract' layout): gray stereo, Velodyne HDL-64E scans with ring and "
      "per-point time, OXTS IMU and GPS; ground truth from the OXTS poses (KITTI devkit convention), in the IMU frame.";
  s.channels = {
      {"stereo", "stereo_images", "image_00/image_01 gray pairs at the image_00 stamps (rectified in sync)"},
      {"velodyne", "point_cloud", "one sweep per message, stamped when the laser faces forward; ring and time set"},
      {"imu", "imu", "OXTS specific force (gravity included) and angular rate, IMU frame x forward y left z up"},
      {"gps", "gnss_fix",
       "the receiver's fixes from gps/ when the drive has them (fusion_sim writes it), else the OXTS "
       "latitude/longitude/altitude with covariance from pos_accuracy and status from posmode"},
  };
  s.params = {
      ParamSpec::text("path", "", "the drive folder, e.g. .../2011_09_26/2011_09_26_drive_0013_sync").make_required(),
      ParamSpec::text("calib_dir", "",
                      "folder of calib_cam_to_cam.txt, calib_imu_to_velo.txt, calib_velo_to_cam.txt; empty: the "
                      "drive folder's parent"),
      ParamSpec::text("layout", "auto",
                      "sync (rectified, 10 Hz OXTS index-aligned), extract (unrectified, 100 Hz OXTS) or auto "
                      "(by the OXTS rate, else the folder name)",
                      {"auto", "sync", "extract"}),
      ParamSpec::integer("start_frame", 0, "frames",
                         "first frame to run: file index of image_00 (else velodyne_points, else oxts)", 0),
      ParamSpec::integer("max_frames", 0, "frames", "run at most this many frames from start_frame; 0: all", 0),
      ParamSpec::text("gps_from", "auto",
                      "what the gps channel carries: receiver (gps/ folder), oxts (the RTK/INS solution, which is "
                      "also the ground truth) or auto (receiver when the drive has one)",
                      {"auto", "receiver", "oxts"}),
  };
  return s;
}

void KittiRawSource::configure(SourceContext& ctx, const Params& params) {
  ctx_ = &ctx;
  Diagnostics& diag = ctx.diagnostics();
  const std::string path = params.get_string("path");
  drive_ = scan_drive(path, params.get_string("layout"), diag);
  std::string calib_dir = params.get_string("calib_dir");
  if (calib_dir.empty()) {
    fs::path p = fs::path(path).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // "drive/" normalises to "drive/" with an empty name
    calib_dir = p.has_parent_path() ? p.parent_path().string() : std::string(".");
  }
  const RawCalibration raw = read_calibration(CalibFiles::in(calib_dir));
  const OxtsFrames all_oxts = drive_.oxts ? *drive_.oxts : OxtsFrames{};
  select_frames(drive_, static_cast<std::size_t>(params.get_int("start_frame")),
                static_cast<std::size_t>(params.get_int("max_frames")));
  truth_ = compute_ground_truth(drive_, all_oxts, diag);
  const double nominal_rate = drive_.layout == Layout::Sync ? 10.0 : 100.0;
  calibration_ = make_calibration(raw, drive_.layout, drive_.oxts_rate_hz > 0 ? drive_.oxts_rate_hz : nominal_rate);

  ch_stereo_ = ctx.channel("stereo");
  ch_velodyne_ = ctx.channel("velodyne");
  ch_imu_ = ctx.channel("imu");
  ch_gps_ = ctx.channel("gps");
  events_.clear();
  cursor_ = 0;
  auto add = [&](const Frames& f, Kind kind) {
    for (std::size_t i = 0; i < f.size(); ++i) events_.push_back({f.stamp[i], kind, i});
  };
  if (drive_.stereo) add(drive_.stereo->left, Kind::Stereo);
  if (drive_.velodyne) add(drive_.velodyne->frames, Kind::Velodyne);
  const std::string gps_from = params.get_string("gps_from");
  if (gps_from == "receiver" && !drive_.gnss)
    throw sensors::DatasetError(path + "/gps: no GPS receiver stream (gps/timestamps.txt and gps/data/) for gps_from: receiver");
  use_receiver_ = drive_.gnss && gps_from != "oxts";
  if (drive_.oxts) add(drive_.oxts->frames, Kind::Imu);
  if (use_receiver_) {
    add(drive_.gnss->frames, Kind::Gps);
  } else if (drive_.oxts) {
    add(drive_.oxts->frames, Kind::Gps);
  }
  std::stable_sort(events_.begin(), events_.end(), [](const Event& a, const Event& b) { return a.stamp < b.stamp; });
  frames_ = drive_.stereo     ? drive_.stereo->left.size()
            : drive_.velodyne ? drive_.velodyne->frames.size()
            : drive_.oxts     ? drive_.oxts->frames.size()
                              : drive_.gnss->frames.size();
  diag.count("frames", static_cast<std::int64_t>(frames_));
}

MeasurementPtr KittiRawSource::next() {
  while (cursor_ < events_.size()) {
    if (auto m = make(events_[cursor_++])) return m;
  }
  return nullptr;
}

MeasurementPtr KittiRawSource::make(const Event& e) {
  if (!ctx_->wanted(channel_of(e.kind))) return nullptr;  // nobody reads it: skip the file
  switch (e.kind) {
    case Kind::Stereo:
      return make_stereo(e);
    case Kind::Velodyne:
      return make_velodyne(e);
    case Kind::Imu:
      return std::make_shared<Measurement>(Measurement{e.stamp, ch_imu_, to_imu(drive_.oxts->packets[e.item])});
    case Kind::Gps:
      return std::make_shared<Measurement>(Measurement{
          e.stamp, ch_gps_, use_receiver_ ? drive_.gnss->fixes[e.item] : to_gnss(drive_.oxts->packets[e.item])});
  }
  return nullptr;
}

const std::string& KittiRawSource::channel_of(Kind kind) const {
  switch (kind) {
    case Kind::Stereo:
      return ch_stereo_;
    case Kind::Velodyne:
      return ch_velodyne_;
    case Kind::Imu:
      return ch_imu_;
    case Kind::Gps:
      break;
  }
  return ch_gps_;
}

MeasurementPtr KittiRawSource::make_stereo(const Event& e) {
  const std::string left = frame_file(drive_.path + "/image_00", drive_.stereo->left.index[e.item], ".png");
  const std::string right = frame_file(drive_.path + "/image_01", drive_.stereo->right[e.item], ".png");
  std::string error;
  auto l = sensors::load_gray_image(left, error);
  auto r = l ? sensors::load_gray_image(right, error) : std::nullopt;
  if (!l || !r) {
    ctx_->diagnostics().warn("image", error + "; stereo frame skipped");
    return nullptr;
  }
  if (l->width != r->width || l->height != r->height) {
    ctx_->diagnostics().warn("image", right + ": size differs from " + left + "; stereo frame skipped");
    return nullptr;
  }
  return std::make_shared<Measurement>(Measurement{e.stamp, ch_stereo_, StereoImages{std::move(*l), std::move(*r)}});
}

MeasurementPtr KittiRawSource::make_velodyne(const Event& e) {
  const std::string folder = drive_.path + "/velodyne_points";
  const std::size_t index = drive_.velodyne->frames.index[e.item];
  std::string file = frame_file(folder, index, ".bin");
  if (!fs::exists(file) && fs::exists(frame_file(folder, index, ".txt"))) file = frame_file(folder, index, ".txt");
  std::string error;
  std::size_t dropped = 0;
  auto points = read_velodyne_file(file, error, dropped);
  if (!points) {
    ctx_->diagnostics().warn("velodyne", error + "; scan skipped");
    return nullptr;
  }
  if (dropped > 0)
    ctx_->diagnostics().warn("velodyne_points", file + ": " + std::to_string(dropped) + " non-finite points dropped");
  return std::make_shared<Measurement>(
      Measurement{e.stamp, ch_velodyne_, make_cloud(std::move(*points), drive_.velodyne->sweep[e.item])});
}

}  // namespace lvio::kitti_raw
