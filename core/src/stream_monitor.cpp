#include "stream_monitor.hpp"

#include <algorithm>

namespace lvio {

StreamMonitor::Verdict StreamMonitor::observe(const std::string& channel, Timestamp stamp) {
  auto [it, fresh] = channels_.try_emplace(channel);
  Channel& c = it->second;
  c.resumed = false;
  if (!fresh) {
    if (stamp < c.last) return Verdict::BackInTime;
    if (stamp == c.last) return Verdict::Duplicate;
    const double dt = static_cast<double>(stamp - c.last);
    // The period estimate ignores gaps, so a blackout does not teach the monitor to expect blackouts.
    if (!c.silent) c.period_ns = c.period_ns == 0 ? dt : 0.9 * c.period_ns + 0.1 * dt;
    if (c.silent) c.resumed = true;
  }
  c.silent = false;
  c.last = stamp;
  return Verdict::Accept;
}

std::vector<std::string> StreamMonitor::newly_silent(Timestamp now) {
  std::vector<std::string> out;
  for (auto& [name, c] : channels_) {
    const auto limit = std::max<double>(static_cast<double>(timeout_), 5.0 * c.period_ns);
    if (!c.silent && static_cast<double>(now - c.last) > limit) {
      c.silent = true;
      out.push_back(name);
    }
  }
  return out;
}

bool StreamMonitor::resumed(const std::string& channel) const {
  auto it = channels_.find(channel);
  return it != channels_.end() && it->second.resumed;
}

Timestamp StreamMonitor::last_stamp(const std::string& channel) const {
  auto it = channels_.find(channel);
  return it == channels_.end() ? 0 : it->second.last;
}

}  // namespace lvio
