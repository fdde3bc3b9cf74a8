#include "lvio/diagnostics.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lvio {

namespace {
constexpr std::int64_t kLoggedPerKind = 5;

double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  // Linear interpolation between closest ranks, as numpy's default.
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}
}  // namespace

const char* health_name(Health h) {
  switch (h) {
    case Health::Ok:
      return "ok";
    case Health::Degraded:
      return "degraded";
    case Health::Failed:
      return "failed";
  }
  return "?";
}

void TimingTable::record(const std::string& module, double ms) {
  std::lock_guard lock(mutex_);
  samples_[module].push_back(ms);
}

std::map<std::string, TimingTable::Stats> TimingTable::stats() const {
  std::lock_guard lock(mutex_);
  std::map<std::string, Stats> out;
  for (const auto& [module, samples] : samples_) {
    std::vector<double> s = samples;
    std::sort(s.begin(), s.end());
    Stats st;
    st.count = s.size();
    st.mean = s.empty() ? 0 : std::accumulate(s.begin(), s.end(), 0.0) / static_cast<double>(s.size());
    st.p50 = percentile(s, 0.5);
    st.p95 = percentile(s, 0.95);
    st.max = s.empty() ? 0 : s.back();
    out[module] = st;
  }
  return out;
}

void WarningLog::warn(const std::string& key, const std::string& message) {
  std::int64_t n;
  {
    std::lock_guard lock(mutex_);
    Entry& e = entries_[key];
    if (e.count == 0) e.first_message = message;
    n = ++e.count;
  }
  if (n <= kLoggedPerKind) spdlog::warn("{}", message);
  if (n == kLoggedPerKind) spdlog::warn("(further '{}' warnings are counted in summary.json, not shown)", key);
}

std::map<std::string, WarningLog::Entry> WarningLog::entries() const {
  std::lock_guard lock(mutex_);
  return entries_;
}

std::int64_t WarningLog::total() const {
  std::lock_guard lock(mutex_);
  std::int64_t n = 0;
  for (const auto& [k, e] : entries_) n += e.count;
  return n;
}

void Diagnostics::count(const std::string& counter, std::int64_t n) {
  std::lock_guard lock(mutex_);
  counters_[counter] += n;
}

void Diagnostics::record_time(const std::string& what, double ms) { timings_.record(owner_ + "." + what, ms); }

void Diagnostics::set_health(Health h, const std::string& reason) {
  std::lock_guard lock(mutex_);
  health_ = h;
  reason_ = reason;
}

void Diagnostics::warn(const std::string& kind, const std::string& message) {
  warnings_.warn(owner_ + "." + kind, owner_ + ": " + message);
}

void Diagnostics::episode(const std::string& kind, std::int64_t stamp, bool degraded, const std::string& detail) {
  std::string message;
  {
    std::lock_guard lock(mutex_);
    Episode* current = nullptr;
    for (auto it = episodes_.rbegin(); it != episodes_.rend(); ++it)
      if (it->kind == kind) {
        if (it->open) current = &*it;
        break;
      }
    const auto seconds = [](std::int64_t t) { return std::to_string(static_cast<double>(t) * 1e-9); };
    if (degraded) {
      if (current) {
        current->last = stamp;
        ++current->updates;
        return;
      }
      episodes_.push_back({kind, stamp, stamp, 1, detail, true});
      health_ = Health::Degraded;
      reason_ = kind + " since t=" + seconds(stamp) + " s" + (detail.empty() ? "" : ": " + detail);
      message = reason_;
    } else {
      if (!current || stamp - current->last < kEpisodeGap) return;
      current->open = false;
      message = kind + " from t=" + seconds(current->first) + " to " + seconds(current->last) + " s (" +
                std::to_string(current->updates) + " updates" +
                (current->detail.empty() ? "" : "; " + current->detail) + ")";
      if (reason_.rfind(kind + " since", 0) == 0) {
        health_ = Health::Ok;
        reason_.clear();
      }
    }
  }
  warn(kind, message);
}

std::vector<Episode> Diagnostics::episodes() const {
  std::lock_guard lock(mutex_);
  return episodes_;
}

Health Diagnostics::health() const {
  std::lock_guard lock(mutex_);
  return health_;
}

std::string Diagnostics::health_reason() const {
  std::lock_guard lock(mutex_);
  return reason_;
}

std::map<std::string, std::int64_t> Diagnostics::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace lvio
