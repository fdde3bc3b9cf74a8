#include "simulator.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <ostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "camera.hpp"
#include "gps.hpp"
#include "imu.hpp"
#include "kitti_writer.hpp"
#include "lidar.hpp"
#include "lvio/kitti_raw/drive.hpp"
#include "lvio/trajectory_io.hpp"
#include "oxts.hpp"
#include "renderer.hpp"
#include "rng.hpp"

#ifndef LVIO_SIM_DATA_DIR
#define LVIO_SIM_DATA_DIR "../shared/data"
#endif

namespace lvio::sim {
namespace fs = std::filesystem;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string data_dir(const SimOptions& o) {
  if (!o.data_dir.empty()) return o.data_dir;
  if (const char* e = std::getenv("LVIO_DATA_DIR")) return e;
  return LVIO_SIM_DATA_DIR;
}

std::vector<double> times_seconds(const std::string& path) {
  std::vector<double> out;
  for (Timestamp t : read_times(path)) out.push_back(to_seconds(t));
  return out;
}

}  // namespace

Trajectory load_trajectory(const SimOptions& o, const Rig& rig) {
  if (o.trajectory == "loop") {
    const double duration = o.frames * 0.1 + 20.0;
    return Trajectory::builtin_loop(duration, o.smoothing);
  }
  std::string poses, times = o.times;
  const bool named = o.trajectory.size() == 7 && o.trajectory.rfind("kitti", 0) == 0 &&
                     std::isdigit(static_cast<unsigned char>(o.trajectory[5])) &&
                     std::isdigit(static_cast<unsigned char>(o.trajectory[6]));
  if (named) {
    const std::string seq = o.trajectory.substr(5);
    const std::string root = data_dir(o) + "/kitti_odometry";
    poses = root + "/poses/" + seq + ".txt";
    if (!fs::exists(poses))
      throw std::runtime_error("KITTI odometry poses not found at " + poses +
                               " (set --data-dir or LVIO_DATA_DIR to the folder holding kitti_odometry/, pass a "
                               "poses file with --trajectory FILE, or use --trajectory loop for the built-in "
                               "urban loop, which needs no data)");
    if (times.empty() && fs::exists(root + "/sequences/" + seq + "/times.txt"))
      times = root + "/sequences/" + seq + "/times.txt";
  } else {
    poses = o.trajectory;
    if (!fs::exists(poses))
      throw std::runtime_error("trajectory file not found: " + poses +
                               " (use --trajectory loop for the built-in urban loop, which needs no data)");
    if (times.empty()) {
      const fs::path p(poses);
      const fs::path guess = p.parent_path() / ".." / "sequences" / p.stem() / "times.txt";
      if (fs::exists(guess)) times = guess.string();
    }
  }
  std::vector<double> t;
  if (!times.empty()) t = times_seconds(times);
  return Trajectory::from_kitti_poses(poses, t, rig, o.smoothing);
}

double sequence_start(const Trajectory& traj) { return traj.t_begin() + 0.5; }

SimResult run_simulation(const SimOptions& o, std::ostream& log) {
  const double t_begin = now();
  SimResult res;
  const Rig rig = kitti_rig();
  const Trajectory traj = load_trajectory(o, rig);
  const double frame_dt = 0.1;
  const double t0 = sequence_start(traj);
  const double t_last = t0 + (o.frames - 1) * frame_dt;
  if (t_last + 0.1 > traj.t_end()) {
    const int max_frames = static_cast<int>(std::floor((traj.t_end() - 0.1 - t0) / frame_dt)) + 1;
    throw std::runtime_error("the trajectory is too short for " + std::to_string(o.frames) + " frames (at most " +
                             std::to_string(std::max(0, max_frames)) + ")");
  }
  const Timestamp epoch = date_epoch(o.date, 12, 0, 0);
  auto stamp = [&](double t) { return epoch + static_cast<Timestamp>(std::llround((t - t0) * 1e9)); };
  if (!o.quiet) {
    const FitReport& f = traj.fit_report();
    log << "fusion_sim: " << traj.description() << ", smoothing cutoff " << o.smoothing.cutoff_hz
        << " Hz: fit to " << f.samples << " poses, position rms " << f.position_rms << " m (max "
        << f.position_max << "), angle rms " << f.angle_rms << " rad (max " << f.angle_max << ")\n";
  }

  // A drive written over another one would mix the two runs' frames.
  const DriveLayout layout{o.out, o.date, o.drive};
  {
    std::error_code ec;
    if (fs::exists(layout.drive_dir()) && !fs::is_empty(layout.drive_dir(), ec)) {
      if (!o.force)
        throw std::runtime_error(layout.drive_dir() +
                                 ": not empty (an earlier drive?); give --force to replace it, or another --out");
      fs::remove_all(layout.drive_dir());
    }
    // Until the last file is written the drive is marked, so that an interrupted run is not read as a shorter one.
    fs::create_directories(layout.drive_dir());
    write_text(layout.drive_dir() + "/" + kitti_raw::kIncompleteMarker,
               "fusion_sim is writing this drive, or was interrupted; write it again\n");
  }

  // The town.
  TownOptions town;
  town.seed = o.seed;
  town.sequence_start = t0;
  town.texture_poor = o.texture_poor;
  town.lidar_degenerate = o.lidar_degenerate;
  if (!o.quiet) {
    // A long drive takes a while to furnish; say what is being built meanwhile.
    town.progress = [&log, span = t_last - t0, t_start = now()](const char* stage) {
      log << "fusion_sim: town for a " << span << " s drive: " << stage << " (" << now() - t_start << " s)\n";
    };
  }
  const std::unique_ptr<World> world = build_town(traj, rig, t0 - 5.0, t_last + 15.0, town);
  res.town = world->stats;
  res.seconds_scene = now() - t_begin;
  if (!o.quiet)
    log << "fusion_sim: town of " << world->stats.buildings << " buildings, " << world->stats.trees << " trees, "
        << world->stats.lamps << " lamps, " << world->stats.signs << " signs, " << world->stats.hedges
        << " hedges, " << world->stats.corridor_walls << " corridor wall pieces, " << world->stats.ground_tiles
        << " ground tiles in " << res.seconds_scene << " s\n";

  make_layout_dirs(layout, o.with_camera, o.with_lidar);
  write_calibration(layout, rig);
  res.drive_dir = layout.drive_dir();

  // The streams sampled in time (OXTS at 100 Hz, GPS, ground truth), written on a thread of their own beside the
  // frames: an hour's drive has 360 000 OXTS packets, a file each, and writing them first held up the first frame.
  std::exception_ptr streams_failure;
  const GeoFrame geo(o.origin, o.heading_deg * M_PI / 180.0, traj.at(t0).pose.translation());
  auto write_streams = [&]() {
    // OXTS: 100 Hz from the first frame to the end of the last sweep.
    const int n_imu = static_cast<int>(std::floor((t_last + 0.05 - t0) * o.imu.rate + 1e-9)) + 1;
    const std::vector<ImuRecord> imu = simulate_imu(traj, t0, n_imu, o.imu, stream_seed(o.seed, Stream::Imu));
    {
      const std::vector<Span> drops = o.drops_of("imu");
      std::vector<Timestamp> stamps;
      std::ofstream truth(o.out + "/imu_truth.csv");
      truth << "# t [s from the first frame], acc_bias_x,y,z [m/s^2], gyr_bias_x,y,z [rad/s], acc_true_x,y,z, "
               "gyr_true_x,y,z (IMU frame, before bias and noise)\n";
      char buf[512];
      for (const ImuRecord& r : imu) {
        std::snprintf(buf, sizeof buf, "%.2f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n",
                      r.t - t0, r.acc_bias.x(), r.acc_bias.y(), r.acc_bias.z(), r.gyr_bias.x(), r.gyr_bias.y(),
                      r.gyr_bias.z(), r.acc_true.x(), r.acc_true.y(), r.acc_true.z(), r.gyr_true.x(), r.gyr_true.y(),
                      r.gyr_true.z());
        truth << buf;
        if (in_spans(drops, r.t - t0 + 1e-9)) continue;
        write_text(layout.stream_dir("oxts/data") + "/" + DriveLayout::data_file(static_cast<int>(stamps.size()), "txt"),
                   format_oxts(make_oxts(r, geo)) + "\n");
        stamps.push_back(stamp(r.t));
      }
      write_timestamps(layout.stream_dir("oxts") + "/timestamps.txt", stamps);
      write_text(layout.stream_dir("oxts") + "/dataformat.txt", oxts_dataformat());
      res.oxts_packets = static_cast<int>(stamps.size());
    }

    // GPS.
    {
      const std::vector<GpsFix> fixes = simulate_gps(traj, geo, t0, t_last + 0.05, o.gps, o.drops_of("gps"),
                                                     stream_seed(o.seed, Stream::Gps));
      std::vector<Timestamp> stamps;
      nlohmann::json outliers = nlohmann::json::array();
      for (const GpsFix& f : fixes) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "%.14g %.14g %.14g %.6g %.6g %.6g %d %d\n", f.position.lat, f.position.lon,
                      f.position.alt, f.std_h, f.std_h, f.std_v, f.status, f.satellites);
        if (f.outlier) outliers.push_back(static_cast<int>(stamps.size()));
        write_text(layout.stream_dir("gps/data") + "/" + DriveLayout::data_file(static_cast<int>(stamps.size()), "txt"), buf);
        stamps.push_back(stamp(f.t));
      }
      write_timestamps(layout.stream_dir("gps") + "/timestamps.txt", stamps);
      write_text(layout.stream_dir("gps") + "/dataformat.txt",
                 "lat:      latitude of the GNSS antenna (deg, WGS84 through the KITTI devkit's Mercator convention)\n"
                 "lon:      longitude of the GNSS antenna (deg)\n"
                 "alt:      altitude of the GNSS antenna (m)\n"
                 "std_east: reported 1-sigma error towards east (m)\n"
                 "std_north: reported 1-sigma error towards north (m)\n"
                 "std_up:   reported 1-sigma error upwards (m)\n"
                 "status:   fix quality as NMEA GGA: 0 no fix, 1 single point, 2 DGPS, 4 RTK fixed, 5 RTK float\n"
                 "numsats:  number of satellites used\n");
      res.gps_fixes = static_cast<int>(stamps.size());
      res.gps_outliers = static_cast<int>(outliers.size());
      std::ofstream(o.out + "/gps_outliers.json") << nlohmann::json{{"outlier_fix_indices", outliers}}.dump() << "\n";
    }

    // Ground truth at every frame time, the body (IMU) frame relative to the first frame (= the first OXTS packet).
    {
      const Eigen::Isometry3d first_inv = traj.at(t0).pose.inverse();
      std::vector<StampedPose> gt;
      for (int i = 0; i < o.frames; ++i) {
        const double t = t0 + i * frame_dt;
        gt.push_back({stamp(t), first_inv * traj.at(t).pose});
      }
      write_tum(o.out + "/ground_truth.tum", gt);
    }

  };
  // Frames: stereo and lidar, in parallel.
  const std::vector<Span> cam_drops = o.drops_of("camera"), lidar_drops = o.drops_of("lidar");
  std::vector<int> cam_index(o.frames, -1), lidar_index(o.frames, -1);
  std::vector<Timestamp> cam_stamps, lidar_stamps, lidar_start, lidar_end;
  for (int i = 0; i < o.frames; ++i) {
    const double t = t0 + i * frame_dt;
    if (o.with_camera && !in_spans(cam_drops, i * frame_dt + 1e-9)) {
      cam_index[i] = static_cast<int>(cam_stamps.size());
      cam_stamps.push_back(stamp(t));
    }
    if (o.with_lidar && !in_spans(lidar_drops, i * frame_dt + 1e-9)) {
      lidar_index[i] = static_cast<int>(lidar_stamps.size());
      lidar_stamps.push_back(stamp(t));
      lidar_start.push_back(stamp(t - 0.5 * o.lidar.period));
      lidar_end.push_back(stamp(t + 0.5 * o.lidar.period));
    }
  }
  const ExposureSchedule exposure(stream_seed(o.seed, Stream::Exposure), o.camera.exposure_change,
                                  o.camera.right_gain, o.frames * frame_dt);
  const double t_frames = now();
  std::atomic<int> next{0}, done{0};
  std::atomic<long long> points{0};
  std::mutex log_mutex;
  std::exception_ptr failure;
  const Eigen::Isometry3d body_cam0 = rig.body_from_cam0(), body_cam1 = rig.body_from_cam1();
  auto worker = [&]() {
    try {
      Renderer renderer(*world, o.supersample);
      std::vector<float> radiance;
      for (int i = next++; i < o.frames; i = next++) {
        const double t = t0 + i * frame_dt;
        if (cam_index[i] >= 0) {
          const Eigen::Isometry3d body = traj.at(t).pose;
          for (int c = 0; c < 2; ++c) {
            renderer.render(body * (c == 0 ? body_cam0 : body_cam1), rig.camera, radiance);
            const cv::Mat img = expose(radiance, rig.camera.width, rig.camera.height, exposure.gain(t - t0, c),
                                       o.camera, stream_seed(o.seed, Stream::Camera, 2ull * i + c));
            write_png(layout.stream_dir(c == 0 ? "image_00/data" : "image_01/data") + "/" +
                          DriveLayout::data_file(cam_index[i], "png"),
                      img);
          }
        }
        if (lidar_index[i] >= 0) {
          const LidarScan scan = simulate_scan(*world, traj, rig, t - 0.5 * o.lidar.period, o.lidar,
                                               stream_seed(o.seed, Stream::Lidar, static_cast<std::uint64_t>(i)));
          points += static_cast<long long>(scan.points.size());
          write_velodyne_bin(layout.stream_dir("velodyne_points/data") + "/" +
                                 DriveLayout::data_file(lidar_index[i], "bin"),
                             scan);
        }
        const int d = ++done;
        if (!o.quiet && (d % std::max(1, o.frames / 10) == 0 || d == o.frames)) {
          std::lock_guard<std::mutex> lock(log_mutex);
          log << "fusion_sim: " << d << "/" << o.frames << " frames, " << (now() - t_frames) << " s\n";
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(log_mutex);
      if (!failure) failure = std::current_exception();
      next = o.frames;
    }
  };
  const int n_threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  std::thread streams([&]() {
    try {
      write_streams();
    } catch (...) {
      streams_failure = std::current_exception();
      next = o.frames;
    }
  });
  std::vector<std::thread> threads;
  for (int k = 0; k < n_threads; ++k) threads.emplace_back(worker);
  for (auto& th : threads) th.join();
  streams.join();
  if (failure) std::rethrow_exception(failure);
  if (streams_failure) std::rethrow_exception(streams_failure);
  res.seconds_frames = now() - t_frames;

  if (o.with_camera) {
    write_timestamps(layout.stream_dir("image_00") + "/timestamps.txt", cam_stamps);
    write_timestamps(layout.stream_dir("image_01") + "/timestamps.txt", cam_stamps);
  }
  if (o.with_lidar) {
    write_timestamps(layout.stream_dir("velodyne_points") + "/timestamps.txt", lidar_stamps);
    write_timestamps(layout.stream_dir("velodyne_points") + "/timestamps_start.txt", lidar_start);
    write_timestamps(layout.stream_dir("velodyne_points") + "/timestamps_end.txt", lidar_end);
  }
  fs::remove(layout.drive_dir() + "/" + kitti_raw::kIncompleteMarker);

  res.frames = o.frames;
  res.images = static_cast<int>(cam_stamps.size());
  res.scans = static_cast<int>(lidar_stamps.size());
  res.mean_points_per_scan = res.scans ? static_cast<double>(points) / res.scans : 0.0;
  res.seconds_total = now() - t_begin;

  // What was simulated, for people and for the evaluator. Nothing here is needed to read the drive.
  nlohmann::json info;
  info["trajectory"] = traj.description();
  info["trajectory_time_of_first_frame_s"] = t0;
  info["seed"] = o.seed;
  info["frames"] = o.frames;
  info["drive_dir"] = fs::relative(layout.drive_dir(), o.out).string();
  info["smoothing"] = {{"cutoff_hz", o.smoothing.cutoff_hz}, {"knot_spacing_s", o.smoothing.knot_spacing},
                       {"position_rms_m", traj.fit_report().position_rms},
                       {"angle_rms_rad", traj.fit_report().angle_rms}};
  nlohmann::json drops = nlohmann::json::array();
  for (const Drop& d : o.drops) drops.push_back({{"sensor", d.sensor}, {"from_s", d.span.first}, {"to_s", d.span.second}});
  info["drops"] = drops;
  auto spans = [](const std::vector<Span>& v) {
    nlohmann::json j = nlohmann::json::array();
    for (const Span& s : v) j.push_back({s.first, s.second});
    return j;
  };
  info["texture_poor"] = spans(o.texture_poor);
  info["lidar_degenerate"] = spans(o.lidar_degenerate);
  info["geodetic_origin"] = {o.origin.lat, o.origin.lon, o.origin.alt};
  info["heading_deg"] = o.heading_deg;
  info["imu"] = {{"rate_hz", o.imu.rate}, {"acc_noise", o.imu.acc_noise}, {"gyr_noise", o.imu.gyr_noise},
                 {"acc_walk", o.imu.acc_walk}, {"gyr_walk", o.imu.gyr_walk}, {"gravity", o.imu.gravity}};
  info["counts"] = {{"images", res.images}, {"scans", res.scans}, {"oxts", res.oxts_packets},
                    {"gps", res.gps_fixes}, {"gps_outliers", res.gps_outliers},
                    {"mean_points_per_scan", res.mean_points_per_scan}};
  info["town"] = {{"buildings", res.town.buildings}, {"trees", res.town.trees}, {"lamps", res.town.lamps},
                  {"signs", res.town.signs}, {"hedges", res.town.hedges},
                  {"corridor_walls", res.town.corridor_walls}, {"ground_tiles", res.town.ground_tiles}};
  std::ofstream(o.out + "/simulation.json") << info.dump(2) << "\n";
  if (!o.quiet)
    log << "fusion_sim: wrote " << res.images << " stereo pairs, " << res.scans << " scans (mean "
        << static_cast<long long>(res.mean_points_per_scan) << " points), " << res.oxts_packets << " OXTS packets, "
        << res.gps_fixes << " GPS fixes to " << layout.drive_dir() << " in " << res.seconds_total << " s\n";
  return res;
}

}  // namespace lvio::sim
