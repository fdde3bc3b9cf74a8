#pragma once
// The sources' streams as one, in stamp order (ties: the order the sources were added), each measurement checked
// before it goes on: a stamp back in time or repeated on its channel, or an invalid payload (NaN, empty image),
// is dropped with a warning; a channel silent too long is warned about and the run goes on without it. A source
// that throws ends its own channels, not the run. Also merges the sources' calibrations under the channel names
// the config gave their roles. Runs on the dispatching thread only.
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "lvio/diagnostics.hpp"
#include "lvio/plugin.hpp"
#include "stream_monitor.hpp"

namespace lvio {

// The channel each of a spec's roles is mapped to (missing roles keep their own name); a role the spec does not
// declare is a ConfigError naming the instance.
std::map<std::string, std::string> resolve_channels(const std::string& instance, const PluginSpec& spec,
                                                    const std::map<std::string, std::string>& mapping);
// `role`'s channel; a role not in the spec is a logic error of the plugin.
std::string channel_for(const std::string& instance, const std::map<std::string, std::string>& channels,
                        const std::string& role);

class StreamMerger {
 public:
  StreamMerger(TimingTable& timings, WarningLog& warnings, double silence_timeout_s);
  ~StreamMerger();

  // Configures the source (its exception passes through) and merges its calibration.
  void add(const std::string& instance, std::shared_ptr<Source> source, const PluginSpec& spec, const Params& params,
           const std::map<std::string, std::string>& channels);
  std::set<std::string> published() const;  // every channel a source writes
  // Channels some plugin reads; a source may skip decoding the others (SourceContext::wanted).
  void set_subscribed(const std::set<std::string>& channels);

  // The next measurement that passed the checks; nullptr once every source has ended.
  MeasurementPtr next();
  std::size_t rejected() const { return rejected_; }

  const Calibration& calibration() const { return calibration_; }
  std::optional<std::size_t> expected_frames() const;
  std::vector<StampedPose> ground_truth() const;
  std::vector<const Diagnostics*> diagnostics() const;

 private:
  struct Slot;
  Slot* earliest();

  TimingTable& timings_;
  WarningLog& warnings_;
  StreamMonitor monitor_;
  std::vector<std::unique_ptr<Slot>> sources_;
  Calibration calibration_;
  std::size_t rejected_ = 0;
};

}  // namespace lvio
