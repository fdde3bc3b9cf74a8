#pragma once
// What a KITTI raw drive folder holds: which streams, which layout, and each stream's frames (stamp and file
// index), read from the timestamps files. Data files are not opened here, except the OXTS packets, which are
// small and needed whole for the ground truth.
#include <optional>
#include <string>
#include <vector>

#include "lvio/diagnostics.hpp"
#include "lvio/kitti_raw/calibration.hpp"
#include "lvio/kitti_raw/oxts.hpp"
#include "lvio/kitti_raw/velodyne.hpp"

namespace lvio::kitti_raw {

// Frames of one stream whose stamp parsed and increased over the previous kept one, in file order.
struct Frames {
  std::vector<std::size_t> index;  // file index (line of timestamps.txt, name of the data file)
  std::vector<Timestamp> stamp;
  std::size_t size() const { return index.size(); }
};

struct StereoFrames {
  Frames left;                     // image_00
  std::vector<std::size_t> right;  // file index in image_01 of each left frame's partner
};

struct VelodyneFrames {
  Frames frames;
  std::vector<std::optional<SweepTiming>> sweep;  // empty where start/end are missing or do not bracket the stamp
};

struct OxtsFrames {
  Frames frames;
  std::vector<OxtsPacket> packets;  // one per kept frame
};

struct GnssFrames {
  Frames frames;
  std::vector<GnssFix> fixes;  // one per kept frame
};

struct Drive {
  std::string path;
  Layout layout = Layout::Sync;
  std::optional<StereoFrames> stereo;
  std::optional<VelodyneFrames> velodyne;
  std::optional<OxtsFrames> oxts;
  std::optional<GnssFrames> gnss;  // the gps/ folder of a separate receiver, when there is one
  double oxts_rate_hz = 0;  // 1 / median packet interval; 0 without OXTS
};

// A drive folder holding this file is still being written, or its writer (fusion_sim) was interrupted: it is
// refused rather than read as a shorter drive.
inline constexpr const char* kIncompleteMarker = "INCOMPLETE";

// Throws sensors::DatasetError when `path` is not a folder, is marked incomplete or holds none of the streams. `layout` is "auto",
// "sync" or "extract"; auto decides by the OXTS rate (100 Hz: extract, 10 Hz: sync), else by the folder's name
// (*_sync, *_extract), else sync. Bad stamps and packets are warned about (naming file and line) and left out.
Drive scan_drive(const std::string& path, const std::string& layout, Diagnostics& diag);

// Keeps the frames to run: the reference stream (stereo, else velodyne, else OXTS) from file index `start` on, at
// most `max` of them (0: all). The other streams keep the same file indices (sync) or the same time span (extract).
void select_frames(Drive& drive, std::size_t start, std::size_t max);

}  // namespace lvio::kitti_raw
