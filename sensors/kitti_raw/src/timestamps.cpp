#include "lvio/kitti_raw/timestamps.hpp"

#include <cctype>
#include <cstdio>
#include <ctime>

#include "lvio/sensors/dataset_files.hpp"

namespace lvio::kitti_raw {
namespace {

// Reads exactly `n` digits at text[pos...] into `value`.
bool digits(const std::string& text, std::size_t pos, std::size_t n, int& value) {
  if (pos + n > text.size()) return false;
  value = 0;
  for (std::size_t i = pos; i < pos + n; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return false;
    value = value * 10 + (text[i] - '0');
  }
  return true;
}

}  // namespace

bool parse_kitti_stamp(const std::string& raw, Timestamp& out) {
  // Leading and trailing blanks are tolerated; everything else must be "YYYY-MM-DD HH:MM:SS[.f{1,9}]".
  const auto first = raw.find_first_not_of(" \t");
  if (first == std::string::npos) return false;
  const std::string text = raw.substr(first, raw.find_last_not_of(" \t") - first + 1);
  int year, month, day, hour, minute, second;
  if (!digits(text, 0, 4, year) || text.size() < 19 || text[4] != '-' || !digits(text, 5, 2, month) || text[7] != '-' ||
      !digits(text, 8, 2, day) || text[10] != ' ' || !digits(text, 11, 2, hour) || text[13] != ':' ||
      !digits(text, 14, 2, minute) || text[16] != ':' || !digits(text, 17, 2, second))
    return false;
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || second > 60) return false;
  std::int64_t nanos = 0;
  if (text.size() > 19) {
    const std::size_t n = text.size() - 20;
    if (text[19] != '.' || n < 1 || n > 9) return false;
    int d = 0;
    for (std::size_t i = 20; i < text.size(); ++i) {
      if (!digits(text, i, 1, d)) return false;
      nanos = nanos * 10 + d;
    }
    for (std::size_t i = n; i < 9; ++i) nanos *= 10;
  }
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = second;
  const std::time_t seconds = timegm(&tm);
  if (tm.tm_mday != day) return false;  // timegm normalised an impossible date such as 02-31
  if (seconds > kMaxTimestampSeconds || seconds < -kMaxTimestampSeconds) return false;
  out = static_cast<Timestamp>(seconds) * 1000000000LL + nanos;
  return true;
}

StampFile read_stamp_file(const std::string& path) {
  StampFile f;
  const auto lines = sensors::read_lines(path);
  f.stamps.reserve(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    Timestamp t = 0;
    if (parse_kitti_stamp(lines[i], t)) {
      f.stamps.emplace_back(t);
    } else {
      f.stamps.emplace_back(std::nullopt);
      f.errors.push_back(path + ":" + std::to_string(i + 1) +
                         ": expected a stamp like 2011-09-26 13:10:51.174740992, got '" + lines[i] + "'");
    }
  }
  return f;
}

std::string frame_file(const std::string& folder, std::size_t index, const std::string& ext) {
  char name[32];
  std::snprintf(name, sizeof name, "%010zu", index);
  return folder + "/data/" + name + ext;
}

}  // namespace lvio::kitti_raw
