#pragma once
// What a plugin reports about itself while it runs: counters, timings and health. The host aggregates them into
// timing.json and summary.json, so a user sees which module is slow or unhealthy without a debugger.
#include <chrono>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace lvio {

enum class Health { Ok, Degraded, Failed };
const char* health_name(Health h);

// Per-module timing samples (ms); thread-safe.
class TimingTable {
 public:
  struct Stats {
    std::size_t count = 0;
    double mean = 0, p50 = 0, p95 = 0, max = 0;
  };
  void record(const std::string& module, double ms);
  std::map<std::string, Stats> stats() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<double>> samples_;
};

// Warnings keyed by kind: the first few of each kind are logged, the rest only counted, so a flapping sensor
// cannot flood the terminal.
class WarningLog {
 public:
  struct Entry {
    std::string first_message;
    std::int64_t count = 0;
  };
  void warn(const std::string& key, const std::string& message);
  std::map<std::string, Entry> entries() const;
  std::int64_t total() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, Entry> entries_;
};

// A stretch of degraded operation (a texture-poor street, a lidar corridor), in data time: stamps in ns.
struct Episode {
  std::string kind;
  std::int64_t first = 0, last = 0;  // the first and the last degraded update
  std::int64_t updates = 0;          // degraded updates in it
  std::string detail;                // the opening update's
  bool open = true;                  // still degraded at the last update
};

// One plugin's view: its counters and health, plus shared timing and warning sinks.
class Diagnostics {
 public:
  Diagnostics(std::string owner, TimingTable& timings, WarningLog& warnings)
      : owner_(std::move(owner)), timings_(timings), warnings_(warnings) {}
  void count(const std::string& counter, std::int64_t n = 1);
  void record_time(const std::string& what, double ms);  // stored as "<owner>.<what>"
  void set_health(Health h, const std::string& reason);
  void warn(const std::string& kind, const std::string& message);  // logged as "<owner>: message"
  Health health() const;
  std::string health_reason() const;
  std::map<std::string, std::int64_t> counters() const;
  const std::string& owner() const { return owner_; }
  // A condition that comes and goes, updated as often as the plugin checks it (per frame, per keyframe): the first
  // degraded update opens an episode, with a warning and health Degraded; a healthy update kEpisodeGap or more after
  // its last degraded one closes it, with a warning giving its span, and health Ok unless something else degraded
  // it meanwhile. A detector that flickers inside a corridor makes one episode, not one per flicker, and one
  // warning per episode, never one per update; summary.json lists the episodes.
  void episode(const std::string& kind, std::int64_t stamp, bool degraded, const std::string& detail = "");
  std::vector<Episode> episodes() const;
  static constexpr std::int64_t kEpisodeGap = 5'000'000'000;  // ns of data time

 private:
  std::string owner_;
  TimingTable& timings_;
  WarningLog& warnings_;
  mutable std::mutex mutex_;
  std::map<std::string, std::int64_t> counters_;
  Health health_ = Health::Ok;
  std::string reason_;
  std::vector<Episode> episodes_;
};

// Records the lifetime of a scope into a Diagnostics timing.
class ScopedTimer {
 public:
  ScopedTimer(Diagnostics& d, std::string what) : d_(d), what_(std::move(what)) {}
  ~ScopedTimer() {
    d_.record_time(what_, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Diagnostics& d_;
  std::string what_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace lvio
