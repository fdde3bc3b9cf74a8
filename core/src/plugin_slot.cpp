#include "plugin_slot.hpp"

#include "stream_merger.hpp"

namespace lvio {

PluginSlot::PluginSlot(SlotHost& host, std::string name, std::shared_ptr<Plugin> plugin,
                       std::map<std::string, std::string> channels, TimingTable& timings, WarningLog& warnings)
    : host_(host),
      name_(std::move(name)),
      plugin_(std::move(plugin)),
      channels_(std::move(channels)),
      diag_(name_, timings, warnings) {}

std::string PluginSlot::channel(const std::string& role) const { return channel_for(name_, channels_, role); }

void PluginSlot::subscribe(const std::string& ch, Callback callback) {
  if (host_.running()) throw std::logic_error(name_ + ": subscribe must be called from configure()");
  subscriptions_.emplace_back(ch, std::move(callback));
}

std::function<void()> PluginSlot::spawn_worker(const std::string& wname, std::function<bool()> step) {
  if (host_.running()) throw std::logic_error(name_ + ": spawn_worker must be called from configure()");
  auto w = std::make_unique<Worker>();
  w->name = name_ + "/" + wname;
  w->step = std::move(step);
  Worker& worker = *w;
  workers_.push_back(std::move(w));
  return host_.wake_function(worker);
}

void PluginSlot::register_family(const std::string& family, const FamilyOptions& defaults) {
  if (host_.running()) throw std::logic_error(name_ + ": register_family must be called from configure()");
  host_.graph().register_family(family, defaults);
}

void PluginSlot::publish(MeasurementPtr m) {
  if (!m) throw std::invalid_argument(name_ + ": publish(nullptr)");
  if (!outputs_.count(m->channel))
    throw std::logic_error(name_ + ": publish on channel '" + m->channel + "', which is not one of its outputs");
  host_.publish(*this, std::move(m));
}

const ChannelCalibration& PluginSlot::calibration(const std::string& ch) const {
  const auto& channels = host_.calibration().channels;
  auto it = channels.find(ch);
  if (it == channels.end()) throw std::out_of_range(name_ + ": no source reports a calibration for channel '" + ch + "'");
  return it->second;
}

void PluginSlot::run(Task& task) {
  if (!failed_) {
    task_thread_ = std::this_thread::get_id();
    try {
      task.fn();
    } catch (const std::exception& e) {
      fail(e.what());
    } catch (...) {
      fail("unknown exception");
    }
    task_thread_ = std::thread::id{};
  }
  if (task.after) task.after();
}

void PluginSlot::run_worker(Worker& w) {
  if (failed_) return;
  try {
    while (w.step()) {
    }
  } catch (const std::exception& e) {
    fail(std::string("worker ") + w.name + ": " + e.what());
  }
}

void PluginSlot::fail(const std::string& what) {
  failed_ = true;
  diag_.set_health(Health::Failed, what);
  diag_.warn("failed", "plugin failed and is disabled for the rest of the run: " + what);
  host_.failed(*this);
}

}  // namespace lvio
