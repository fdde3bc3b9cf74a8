#include "lvio/kitti_raw/drive.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>

#include "lvio/kitti_raw/gnss_receiver.hpp"
#include "lvio/kitti_raw/timestamps.hpp"
#include "lvio/params.hpp"
#include "lvio/sensors/dataset_files.hpp"

namespace lvio::kitti_raw {
namespace fs = std::filesystem;
using sensors::DatasetError;

namespace {

constexpr double kStereoPairTolerance = 0.010;  // s, left/right stamps of one extract-layout pair
constexpr double kExtractMinRate = 30.0;        // Hz: OXTS faster than this is the 100 Hz extract layout

std::size_t files_in(const std::string& folder) {
  std::error_code ec;
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.is_regular_file()) ++n;
  return n;
}

// A stream is its data/ folder and its timestamps.txt; data without stamps (a missing or empty file) is named, since
// the stream is then off and a run that needs it would only say that nothing came.
bool has_stream(const std::string& folder, Diagnostics& diag) {
  if (!fs::is_directory(folder + "/data")) return false;
  const std::string stamps = folder + "/timestamps.txt";
  const char* problem = !fs::is_regular_file(stamps) ? "missing" : fs::file_size(stamps) == 0 ? "empty" : nullptr;
  if (!problem) return true;
  diag.warn("timestamp", stamps + ": " + problem + ", though data/ holds " + std::to_string(files_in(folder + "/data")) +
                             " files; the stream " + fs::path(folder).filename().string() + " is off");
  return false;
}

// Frames whose stamp parsed and is later than the previous kept one; the others are warned about.
Frames read_frames(const std::string& file, Diagnostics& diag) {
  const StampFile f = read_stamp_file(file);
  for (const auto& e : f.errors) diag.warn("timestamp", e + "; frame skipped");
  const std::size_t files = files_in(fs::path(file).parent_path().string() + "/data");
  if (files > f.stamps.size())
    diag.warn("timestamp", file + ": " + std::to_string(f.stamps.size()) + " stamps for " + std::to_string(files) +
                               " files in data/; the last " + std::to_string(files - f.stamps.size()) +
                               " are not read");
  Frames out;
  for (std::size_t i = 0; i < f.stamps.size(); ++i) {
    if (!f.stamps[i]) continue;
    if (!out.stamp.empty() && *f.stamps[i] <= out.stamp.back()) {
      diag.warn("timestamp",
                file + ":" + std::to_string(i + 1) + ": stamp is not after the previous frame's; frame skipped");
      continue;
    }
    out.index.push_back(i);
    out.stamp.push_back(*f.stamps[i]);
  }
  return out;
}

// Keeps the frames (and their entries of `parallel`) for which keep(position) holds.
template <class... Parallel>
void keep_if(Frames& frames, const std::function<bool(std::size_t)>& keep, Parallel&... parallel) {
  std::size_t w = 0;
  for (std::size_t r = 0; r < frames.size(); ++r) {
    if (!keep(r)) continue;
    frames.index[w] = frames.index[r];
    frames.stamp[w] = frames.stamp[r];
    ((parallel[w] = parallel[r]), ...);
    ++w;
  }
  frames.index.resize(w);
  frames.stamp.resize(w);
  (parallel.resize(w), ...);
}

StereoFrames scan_stereo(const std::string& path, Layout layout, Diagnostics& diag) {
  StereoFrames s;
  s.left = read_frames(path + "/image_00/timestamps.txt", diag);
  const Frames right = read_frames(path + "/image_01/timestamps.txt", diag);
  std::map<std::size_t, std::size_t> right_at;  // file index -> position
  for (std::size_t j = 0; j < right.size(); ++j) right_at[right.index[j]] = j;
  s.right.resize(s.left.size());
  std::vector<bool> paired(s.left.size(), false);
  for (std::size_t i = 0; i < s.left.size(); ++i) {
    if (layout == Layout::Sync) {
      paired[i] = right_at.count(s.left.index[i]) > 0;
      s.right[i] = s.left.index[i];
    } else if (right.size() > 0) {
      const auto it = std::lower_bound(right.stamp.begin(), right.stamp.end(), s.left.stamp[i]);
      std::size_t best = static_cast<std::size_t>(std::min<std::ptrdiff_t>(it - right.stamp.begin(), right.size() - 1));
      if (best > 0 &&
          std::llabs(right.stamp[best - 1] - s.left.stamp[i]) < std::llabs(right.stamp[best] - s.left.stamp[i]))
        --best;
      paired[i] = std::llabs(right.stamp[best] - s.left.stamp[i]) <= from_seconds(kStereoPairTolerance);
      s.right[i] = right.index[best];
    }
    if (!paired[i])
      diag.warn("stereo", frame_file(path + "/image_00", s.left.index[i], ".png") +
                              ": no right image (image_01) for this frame; frame skipped");
  }
  keep_if(
      s.left, [&](std::size_t i) { return paired[i]; }, s.right);
  return s;
}

VelodyneFrames scan_velodyne(const std::string& folder, Diagnostics& diag) {
  VelodyneFrames v;
  v.frames = read_frames(folder + "/timestamps.txt", diag);
  v.sweep.assign(v.frames.size(), std::nullopt);
  const std::string start_file = folder + "/timestamps_start.txt", end_file = folder + "/timestamps_end.txt";
  if (!fs::is_regular_file(start_file) || !fs::is_regular_file(end_file)) {
    diag.warn("velodyne_time", folder + ": no timestamps_start.txt/timestamps_end.txt; points carry no time");
    return v;
  }
  const StampFile start = read_stamp_file(start_file), end = read_stamp_file(end_file);
  for (std::size_t i = 0; i < v.frames.size(); ++i) {
    const std::size_t k = v.frames.index[i];
    const Timestamp t = v.frames.stamp[i];
    if (k < start.stamps.size() && k < end.stamps.size() && start.stamps[k] && end.stamps[k] && *start.stamps[k] <= t &&
        t <= *end.stamps[k] && *start.stamps[k] < *end.stamps[k]) {
      v.sweep[i] = SweepTiming{to_seconds(*start.stamps[k] - t), to_seconds(*end.stamps[k] - t)};
    } else {
      diag.warn("velodyne_time", start_file + ":" + std::to_string(k + 1) +
                                     ": sweep start/end missing or not around the scan's stamp; points carry no time");
    }
  }
  return v;
}

OxtsFrames scan_oxts(const std::string& folder, Diagnostics& diag) {
  OxtsFrames o;
  o.frames = read_frames(folder + "/timestamps.txt", diag);
  o.packets.resize(o.frames.size());
  std::vector<bool> ok(o.frames.size(), false);
  for (std::size_t i = 0; i < o.frames.size(); ++i) {
    const std::string file = frame_file(folder, o.frames.index[i], ".txt");
    std::string error;
    try {
      const auto lines = sensors::read_lines(file);
      if (lines.empty()) {
        error = file + ":1: empty OXTS packet";
      } else if (auto p = parse_oxts_line(lines[0], file + ":1", error)) {
        o.packets[i] = *p;
        ok[i] = true;
      }
    } catch (const DatasetError& e) {
      error = e.what();
    }
    if (!ok[i]) diag.warn("oxts", error + "; packet skipped");
  }
  keep_if(
      o.frames, [&](std::size_t i) { return ok[i]; }, o.packets);
  return o;
}

GnssFrames scan_gnss(const std::string& folder, Diagnostics& diag) {
  GnssFrames g;
  g.frames = read_frames(folder + "/timestamps.txt", diag);
  g.fixes.resize(g.frames.size());
  std::vector<bool> ok(g.frames.size(), false);
  for (std::size_t i = 0; i < g.frames.size(); ++i) {
    const std::string file = frame_file(folder, g.frames.index[i], ".txt");
    std::string error;
    try {
      const auto lines = sensors::read_lines(file);
      if (lines.empty()) {
        error = file + ":1: empty GPS fix";
      } else if (auto f = parse_receiver_line(lines[0], file + ":1", error)) {
        g.fixes[i] = *f;
        ok[i] = true;
      }
    } catch (const DatasetError& e) {
      error = e.what();
    }
    if (!ok[i]) diag.warn("gps", error + "; fix skipped");
  }
  keep_if(
      g.frames, [&](std::size_t i) { return ok[i]; }, g.fixes);
  return g;
}

double median_rate(const Frames& f) {
  if (f.size() < 2) return 0;
  std::vector<Timestamp> dt;
  for (std::size_t i = 1; i < f.size(); ++i) dt.push_back(f.stamp[i] - f.stamp[i - 1]);
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  return 1.0 / to_seconds(dt[dt.size() / 2]);
}

std::optional<Layout> layout_from_name(const std::string& path) {
  std::string name = fs::path(path).lexically_normal().filename().string();
  if (name.empty()) name = fs::path(path).lexically_normal().parent_path().filename().string();
  auto ends = [&](const std::string& s) {
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  if (ends("_sync")) return Layout::Sync;
  if (ends("_extract")) return Layout::Extract;
  return std::nullopt;
}

}  // namespace

Drive scan_drive(const std::string& path, const std::string& layout, Diagnostics& diag) {
  sensors::require_directory(path, "KITTI raw drive folder");
  if (fs::exists(path + "/" + kIncompleteMarker))
    throw DatasetError(path + ": incomplete drive (" + kIncompleteMarker +
                       " marker: its writer was interrupted or is still running); write it again");
  Drive d;
  d.path = path;
  const bool stereo = has_stream(path + "/image_00", diag), right = has_stream(path + "/image_01", diag);
  const bool velodyne = has_stream(path + "/velodyne_points", diag), oxts = has_stream(path + "/oxts", diag);
  if (!stereo && !velodyne && !oxts)
    throw DatasetError(path +
                       ": no KITTI raw stream found (image_00 + image_01, velodyne_points or oxts, each with "
                       "data/ and timestamps.txt)");
  if (stereo && !right) diag.warn("stereo", path + "/image_01: missing; the stereo stream is off");
  if (oxts) {
    d.oxts = scan_oxts(path + "/oxts", diag);
    d.oxts_rate_hz = median_rate(d.oxts->frames);
  }
  const std::optional<Layout> by_name = layout_from_name(path);
  std::optional<Layout> by_data;
  if (d.oxts_rate_hz > 0) by_data = d.oxts_rate_hz > kExtractMinRate ? Layout::Extract : Layout::Sync;
  if (layout == "sync" || layout == "extract") {
    d.layout = layout == "sync" ? Layout::Sync : Layout::Extract;
  } else {
    d.layout = by_data ? *by_data : by_name ? *by_name : Layout::Sync;
  }
  auto disagree = [&](const std::optional<Layout>& evidence, const std::string& what) {
    if (evidence && *evidence != d.layout)
      diag.warn("layout",
                path + ": reading as " + layout_name(d.layout) + ", but " + what + " says " + layout_name(*evidence));
  };
  disagree(by_data, "the OXTS rate (" + format_number(std::round(d.oxts_rate_hz)) + " Hz)");
  disagree(by_name, "the folder name");
  if (stereo && right) d.stereo = scan_stereo(path, d.layout, diag);
  if (velodyne) d.velodyne = scan_velodyne(path + "/velodyne_points", diag);
  if (has_stream(path + "/gps", diag)) d.gnss = scan_gnss(path + "/gps", diag);
  return d;
}

void select_frames(Drive& d, std::size_t start, std::size_t max) {
  if (start == 0 && max == 0) return;
  Frames* ref = d.stereo ? &d.stereo->left : d.velodyne ? &d.velodyne->frames : &d.oxts->frames;
  std::size_t taken = 0;
  const std::size_t last = ref->size() ? ref->index.back() : 0;
  auto in_range = [&](std::size_t i) {
    if (ref->index[i] < start || (max > 0 && taken >= max)) return false;
    ++taken;
    return true;
  };
  if (d.stereo && ref == &d.stereo->left)
    keep_if(*ref, in_range, d.stereo->right);
  else if (d.velodyne && ref == &d.velodyne->frames)
    keep_if(*ref, in_range, d.velodyne->sweep);
  else
    keep_if(*ref, in_range, d.oxts->packets);
  if (ref->size() == 0)
    throw DatasetError(d.path + ": start_frame " + std::to_string(start) + " is past the last frame (" +
                       std::to_string(last) + ")");
  const std::size_t lo = ref->index.front(), hi = ref->index.back();
  const Timestamp t0 = ref->stamp.front(), t1 = ref->stamp.back();
  auto window = [&](const Frames& f) {
    return [&f, lo, hi, t0, t1, sync = d.layout == Layout::Sync](std::size_t i) {
      return sync ? f.index[i] >= lo && f.index[i] <= hi : f.stamp[i] >= t0 && f.stamp[i] <= t1;
    };
  };
  if (d.stereo && ref != &d.stereo->left) keep_if(d.stereo->left, window(d.stereo->left), d.stereo->right);
  if (d.velodyne && ref != &d.velodyne->frames)
    keep_if(d.velodyne->frames, window(d.velodyne->frames), d.velodyne->sweep);
  if (d.oxts && ref != &d.oxts->frames) keep_if(d.oxts->frames, window(d.oxts->frames), d.oxts->packets);
  if (d.gnss) {  // a separate receiver has its own indices: keep its fixes in the time span
    auto span = [&f = d.gnss->frames, t0, t1](std::size_t i) { return f.stamp[i] >= t0 && f.stamp[i] <= t1; };
    keep_if(d.gnss->frames, span, d.gnss->fixes);
  }
}

}  // namespace lvio::kitti_raw
