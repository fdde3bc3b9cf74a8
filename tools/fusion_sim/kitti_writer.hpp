#pragma once
// The KITTI raw "extract" layout and file syntax:
//   DIR/<date>/calib_cam_to_cam.txt, calib_imu_to_velo.txt, calib_velo_to_cam.txt
//   DIR/<date>/<date>_drive_<NNNN>_extract/
//     image_00/, image_01/        data/%010d.png, timestamps.txt
//     velodyne_points/            data/%010d.bin (float32 x y z reflectance), timestamps.txt (facing forward),
//                                 timestamps_start.txt, timestamps_end.txt
//     oxts/                       data/%010d.txt (30 values), timestamps.txt, dataformat.txt
//     gps/                        data/%010d.txt, timestamps.txt, dataformat.txt   (the simulator's own stream)
// Stamps are "YYYY-MM-DD HH:MM:SS.nnnnnnnnn", UTC.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lidar.hpp"
#include "lvio/measurement.hpp"
#include "rig.hpp"

namespace lvio::sim {

struct DriveLayout {
  std::string root;   // DIR
  std::string date;   // e.g. 2011_09_26
  int drive = 9001;
  std::string date_dir() const { return root + "/" + date; }
  std::string drive_dir() const;
  std::string stream_dir(const std::string& stream) const { return drive_dir() + "/" + stream; }
  static std::string data_file(int index, const std::string& ext);  // "0000000012.png"
};

// Nanoseconds since the Unix epoch of <date> (YYYY_MM_DD) at the given time of day, UTC. Throws on a bad date.
Timestamp date_epoch(const std::string& date, int hour, int minute, int second);
std::string format_kitti_time(Timestamp t);
// Parses "YYYY-MM-DD HH:MM:SS.fffffffff" exactly; false if malformed.
bool parse_kitti_time(const std::string& text, Timestamp& out);

void make_layout_dirs(const DriveLayout& layout, bool camera, bool lidar);
void write_text(const std::string& path, const std::string& text);
void write_timestamps(const std::string& path, const std::vector<Timestamp>& stamps);
void write_calibration(const DriveLayout& layout, const Rig& rig);
void write_velodyne_bin(const std::string& path, const LidarScan& scan);
void write_png(const std::string& path, const cv::Mat& image);
// "%.12e" for every number, as the real files' "%e" but exact to the simulation.
std::string format_values(const std::vector<double>& v);

}  // namespace lvio::sim
