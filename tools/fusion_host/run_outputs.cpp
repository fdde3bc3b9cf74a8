#include "run_outputs.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "lvio/atomic_file.hpp"
#include "lvio/trajectory_io.hpp"

namespace lvio::host {

std::optional<TruthComparison> compare_to_truth(const std::vector<StampedPose>& estimate,
                                                const std::vector<StampedPose>& truth) {
  if (truth.empty() || estimate.empty()) return std::nullopt;
  std::map<Timestamp, const StampedPose*> by_stamp;
  for (const auto& t : truth) by_stamp[t.stamp] = &t;
  constexpr Timestamp kMaxOffset = 1'000'000;  // 1 ms
  TruthComparison c;
  double sum_sq = 0;
  for (const auto& e : estimate) {
    auto it = by_stamp.lower_bound(e.stamp - kMaxOffset);
    if (it == by_stamp.end() || it->first > e.stamp + kMaxOffset) continue;
    const double err = (e.pose.translation() - it->second->pose.translation()).norm();
    sum_sq += err * err;
    c.max_m = std::max(c.max_m, err);
    ++c.matched;
  }
  if (c.matched == 0) return std::nullopt;
  c.rmse_m = std::sqrt(sum_sq / static_cast<double>(c.matched));
  return c;
}

std::string escape_invalid_utf8(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = byte(i);
    // The length of the sequence c starts, and the range its second byte must fall in (no overlong forms, no
    // surrogates, nothing above U+10FFFF).
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c < 0x80) {
      n = 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    }
    bool valid = n > 0 && i + n <= s.size();
    for (std::size_t k = 1; valid && k < n; ++k) {
      const unsigned char b = byte(i + k);
      valid = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
    }
    if (valid) {
      out.append(s, i, n);
      i += n;
    } else {
      static const char* const kHex = "0123456789ABCDEF";
      out += {'\\', 'x', kHex[c >> 4], kHex[c & 0xF]};
      ++i;
    }
  }
  return out;
}

namespace {

// Every string and key made valid UTF-8, which JSON requires: warnings quote file names and file contents as they
// are, Latin-1 paths or binary garbage included.
nlohmann::json valid_utf8(const nlohmann::json& j) {
  if (j.is_string()) return escape_invalid_utf8(j.get<std::string>());
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& v : j) out.push_back(valid_utf8(v));
    return out;
  }
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, v] : j.items()) out[escape_invalid_utf8(k)] = valid_utf8(v);
    return out;
  }
  return j;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  AtomicFile out(path);
  out.write(valid_utf8(j).dump(2) + "\n");
  out.commit();
}

}  // namespace

void write_outputs(const std::string& dir, const std::string& config_path, System& system, const RunStats& stats,
                   const std::optional<TruthComparison>& truth) {
  write_tum(dir + "/trajectory.tum", stats.trajectory);
  write_kitti(dir + "/trajectory.kitti", stats.trajectory);
  write_euroc(dir + "/trajectory.euroc.csv", stats.trajectory);
  // The folder holds this run's outputs only: an earlier run's ground truth would look like this one's.
  const auto gt = system.scheduler().ground_truth();
  if (!gt.empty())
    write_tum(dir + "/ground_truth.tum", gt);
  else
    std::remove((dir + "/ground_truth.tum").c_str());

  nlohmann::json timing = nlohmann::json::object();
  for (const auto& [module, s] : system.scheduler().timings().stats())
    timing[module] = {{"count", s.count}, {"mean", s.mean}, {"p50", s.p50}, {"p95", s.p95}, {"max", s.max}};
  write_json(dir + "/timing.json", {{"unit", "ms"}, {"modules", timing}});

  const auto& settings = system.scheduler().settings();
  nlohmann::json summary;
  summary["config"] = config_path;
  summary["config_digest"] = system.config_digest();
  summary["mode"] = settings.deterministic ? "deterministic" : (settings.rate > 0 ? "realtime" : "max");
  if (!settings.deterministic && settings.rate > 0) summary["rate"] = settings.rate;
  summary["interrupted"] = stats.interrupted;  // by SIGINT: the outputs cover the data read until then
  summary["frames"] = stats.frames;
  // Frames no plugin measured (the trajectory's plugin had no input): the pose predictor's, so not a measurement.
  nlohmann::json predicted = nlohmann::json::array();
  std::size_t predicted_frames = 0;
  for (const PredictedSpan& p : stats.predicted) {
    predicted.push_back({{"first", format_stamp(p.first)}, {"last", format_stamp(p.last)}, {"frames", p.frames}});
    predicted_frames += p.frames;
  }
  summary["predicted_frames"] = predicted_frames;
  summary["predicted_spans"] = predicted;
  summary["keyframes"] = stats.keyframes;
  summary["measurements"] = stats.measurements;
  summary["rejected_measurements"] = stats.rejected;
  summary["dropped_measurements"] = stats.dropped;
  summary["late_measurements"] = stats.late;
  summary["local_solves"] = stats.local_solves;
  summary["global_solves"] = stats.global_solves;
  summary["first_stamp"] = format_stamp(stats.first_stamp);
  summary["last_stamp"] = format_stamp(stats.last_stamp);
  summary["data_duration_s"] = to_seconds(stats.last_stamp - stats.first_stamp);
  summary["wall_time_s"] = stats.wall_s;
  summary["realtime_factor"] = stats.realtime_factor;
  if (truth)
    summary["position_error_vs_truth"] = {
        {"matched", truth->matched}, {"rmse_m", truth->rmse_m}, {"max_m", truth->max_m}, {"alignment", "none"}};

  nlohmann::json warnings = nlohmann::json::array();
  for (const auto& [kind, e] : system.scheduler().warnings().entries())
    warnings.push_back({{"kind", kind}, {"count", e.count}, {"first", e.first_message}});
  summary["warnings"] = warnings;

  nlohmann::json modules = nlohmann::json::object();
  for (const Diagnostics* d : system.scheduler().diagnostics()) {
    nlohmann::json m = {{"health", health_name(d->health())}, {"counters", d->counters()}};
    if (!d->health_reason().empty()) m["reason"] = d->health_reason();
    nlohmann::json episodes = nlohmann::json::array();
    for (const Episode& e : d->episodes())
      episodes.push_back({{"kind", e.kind},
                          {"first", format_stamp(e.first)},
                          {"last", format_stamp(e.last)},
                          {"updates", e.updates},
                          {"detail", e.detail},
                          {"open", e.open}});
    if (!episodes.empty()) m["episodes"] = episodes;
    modules[d->owner()] = m;
  }
  summary["modules"] = modules;

  const SolveReport last = system.graph().last_report();
  nlohmann::json families = nlohmann::json::object();
  for (const auto& [name, s] : last.families)
    families[name] = {{"count", s.count},           {"mean_cost", s.mean_cost},
                      {"max_cost", s.max_cost},     {"weighted_cost", s.weighted_cost},
                      {"chi2_share", s.chi2_share}, {"weight", system.graph().family_options(name).weight}};
  summary["last_solve"] = {{"families", families},
                           {"iterations", last.iterations},
                           {"final_cost", last.final_cost},
                           {"converged", last.converged}};
  write_json(dir + "/summary.json", summary);
}

}  // namespace lvio::host
