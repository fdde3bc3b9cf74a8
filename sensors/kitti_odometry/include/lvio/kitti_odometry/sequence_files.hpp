#pragma once
// Where a KITTI odometry sequence keeps its files: DATASET/sequences/NN/{image_0,image_1,velodyne,calib.txt,
// times.txt} and DATASET/poses/NN.txt, frames named by their six-digit index.
#include <string>
#include <vector>

#include "lvio/source.hpp"

namespace lvio::kitti_odometry {

struct SequenceFiles {
  std::string root;      // the dataset folder holding sequences/ and poses/
  std::string sequence;  // "00"
  std::string dir;       // root/sequences/NN

  std::string calib() const { return dir + "/calib.txt"; }
  std::string times() const { return dir + "/times.txt"; }
  std::string poses() const { return root + "/poses/" + sequence + ".txt"; }
  std::string left_dir() const { return dir + "/image_0"; }
  std::string right_dir() const { return dir + "/image_1"; }
  std::string velodyne_dir() const { return dir + "/velodyne"; }
  std::string left_image(std::size_t frame) const;
  std::string right_image(std::size_t frame) const;
  std::string scan(std::size_t frame) const;
};

// Throws lvio::sensors::DatasetError naming the folder when the dataset root or the sequence folder is missing.
SequenceFiles locate_sequence(const std::string& root, const std::string& sequence);

// "000042" for frame 42.
std::string frame_name(std::size_t frame);

// True when `dir` is a folder with at least one regular file in it.
bool has_files(const std::string& dir);

// times.txt (seconds since the sequence start), checked to increase strictly.
std::vector<Timestamp> read_frame_stamps(const SequenceFiles& files);

// poses/NN.txt (left camera, 3x4 T_world_cam0 per frame) with one stamp per frame; empty when the file is absent
// (sequences 11-21 have no public ground truth). Throws when it is malformed or its count differs from `stamps`.
std::vector<StampedPose> read_ground_truth(const SequenceFiles& files, const std::vector<Timestamp>& stamps);

}  // namespace lvio::kitti_odometry
