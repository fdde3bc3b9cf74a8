#include "stream_merger.hpp"

#include <spdlog/spdlog.h>

#include "lvio/host/config.hpp"

namespace lvio {

std::map<std::string, std::string> resolve_channels(const std::string& instance, const PluginSpec& spec,
                                                    const std::map<std::string, std::string>& mapping) {
  std::map<std::string, std::string> out;
  for (const auto& c : spec.channels) out[c.role] = c.role;
  for (const auto& [role, channel] : mapping) {
    if (!out.count(role)) throw ConfigError(instance + ": channels." + role + ": not a channel role of this plugin");
    out[role] = channel;
  }
  return out;
}

std::string channel_for(const std::string& instance, const std::map<std::string, std::string>& channels,
                        const std::string& role) {
  auto it = channels.find(role);
  if (it == channels.end()) throw std::logic_error(instance + ": channel role '" + role + "' is not in its spec");
  return it->second;
}

struct StreamMerger::Slot final : SourceContext {
  std::string name;
  std::shared_ptr<Source> source;
  std::map<std::string, std::string> channels;
  Diagnostics diag;
  MeasurementPtr head;
  bool exhausted = false;
  std::set<std::string> subscribed;

  Slot(TimingTable& timings, WarningLog& warnings, std::string n, std::shared_ptr<Source> s,
       std::map<std::string, std::string> ch)
      : name(std::move(n)), source(std::move(s)), channels(std::move(ch)), diag(name, timings, warnings) {}
  const std::string& instance_name() const override { return name; }
  std::string channel(const std::string& role) const override { return channel_for(name, channels, role); }
  Diagnostics& diagnostics() override { return diag; }
  bool wanted(const std::string& ch) const override { return subscribed.count(ch) > 0; }
};

StreamMerger::StreamMerger(TimingTable& timings, WarningLog& warnings, double silence_timeout_s)
    : timings_(timings), warnings_(warnings), monitor_(silence_timeout_s) {}

StreamMerger::~StreamMerger() = default;

void StreamMerger::add(const std::string& instance, std::shared_ptr<Source> source, const PluginSpec& spec,
                       const Params& params, const std::map<std::string, std::string>& channels) {
  auto slot = std::make_unique<Slot>(timings_, warnings_, instance, std::move(source),
                                     resolve_channels(instance, spec, channels));
  slot->source->configure(*slot, params);
  const Calibration c = slot->source->calibration();
  if (!c.body_frame.empty()) calibration_.body_frame = c.body_frame;
  for (const auto& [role, cal] : c.channels) calibration_.channels[channel_for(instance, slot->channels, role)] = cal;
  sources_.push_back(std::move(slot));
}

std::set<std::string> StreamMerger::published() const {
  std::set<std::string> out;
  for (const auto& s : sources_)
    for (const auto& [role, ch] : s->channels) out.insert(ch);
  return out;
}

void StreamMerger::set_subscribed(const std::set<std::string>& channels) {
  for (auto& s : sources_) s->subscribed = channels;
}

StreamMerger::Slot* StreamMerger::earliest() {
  Slot* best = nullptr;
  for (auto& s : sources_) {
    if (!s->head && !s->exhausted) {
      try {
        s->head = s->source->next();
      } catch (const std::exception& e) {
        s->diag.set_health(Health::Failed, e.what());
        warnings_.warn(s->name + ".failed", s->name + ": source failed, its channels end here: " + e.what());
      }
      if (!s->head) s->exhausted = true;
    }
    if (s->head && (!best || s->head->stamp < best->head->stamp)) best = s.get();
  }
  return best;
}

MeasurementPtr StreamMerger::next() {
  while (Slot* src = earliest()) {
    MeasurementPtr m = std::move(src->head);
    src->head = nullptr;
    const std::string& ch = m->channel;
    const auto verdict = monitor_.observe(ch, m->stamp);
    if (verdict != StreamMonitor::Verdict::Accept) {
      ++rejected_;
      const bool back = verdict == StreamMonitor::Verdict::BackInTime;
      warnings_.warn("stream." + ch + (back ? ".back_in_time" : ".duplicate"),
                     fmt::format("channel '{}': {} at t={:.6f} s (last {:.6f} s); dropped", ch,
                                 back ? "stamp jumps back in time" : "duplicate stamp", to_seconds(m->stamp),
                                 to_seconds(monitor_.last_stamp(ch))));
      continue;
    }
    if (const std::string bad = validate_measurement(*m); !bad.empty()) {
      ++rejected_;
      warnings_.warn("stream." + ch + ".invalid",
                     fmt::format("channel '{}': {} at t={:.6f} s; dropped", ch, bad, to_seconds(m->stamp)));
      continue;
    }
    if (monitor_.resumed(ch)) spdlog::info("channel '{}' resumed at t={:.6f} s", ch, to_seconds(m->stamp));
    for (const auto& silent : monitor_.newly_silent(m->stamp))
      warnings_.warn("stream." + silent + ".silent",
                     fmt::format("channel '{}' silent since t={:.6f} s (now t={:.6f} s); going on without it", silent,
                                 to_seconds(monitor_.last_stamp(silent)), to_seconds(m->stamp)));
    return m;
  }
  return nullptr;
}

std::optional<std::size_t> StreamMerger::expected_frames() const {
  for (const auto& s : sources_)
    if (auto n = s->source->frame_count()) return n;
  return std::nullopt;
}

std::vector<StampedPose> StreamMerger::ground_truth() const {
  for (const auto& s : sources_) {
    auto gt = s->source->ground_truth();
    if (!gt.empty()) return gt;
  }
  return {};
}

std::vector<const Diagnostics*> StreamMerger::diagnostics() const {
  std::vector<const Diagnostics*> out;
  for (const auto& s : sources_) out.push_back(&s->diag);
  return out;
}

}  // namespace lvio
