#pragma once
// Watches the merged measurement stream for the two timing faults a real sensor has: going silent and jumping
// back in time. It decides, the scheduler warns and goes on.
#include <map>
#include <string>
#include <vector>

#include "lvio/measurement.hpp"

namespace lvio {

class StreamMonitor {
 public:
  // A channel is silent once no message came for max(timeout, 5 expected periods).
  explicit StreamMonitor(double silence_timeout_s) : timeout_(from_seconds(silence_timeout_s)) {}

  enum class Verdict { Accept, BackInTime, Duplicate };
  // Call for each message in dispatch order; BackInTime and Duplicate messages should be dropped.
  Verdict observe(const std::string& channel, Timestamp stamp);
  // Channels that became silent as of `now`, each reported once per silence; cleared when they speak again.
  std::vector<std::string> newly_silent(Timestamp now);
  // True when the last accepted message on `channel` ended a silence.
  bool resumed(const std::string& channel) const;
  Timestamp last_stamp(const std::string& channel) const;

 private:
  struct Channel {
    Timestamp last = 0;
    double period_ns = 0;
    bool silent = false;
    bool resumed = false;
  };
  Timestamp timeout_;
  std::map<std::string, Channel> channels_;
};

}  // namespace lvio
