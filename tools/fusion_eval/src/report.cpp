#include "fusion_eval/report.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

namespace lvio::eval {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

// Rounding noise printed as 0 rather than -0.0000.
double tidy(double v) { return std::abs(v) < 1e-12 ? 0.0 : v; }

std::string stamps_source(const Trajectory& t, const std::string& times) {
  if (!times.empty()) return "stamps from " + times;
  return t.has_stamps ? "stamps in the file" : "no stamps";
}

std::string stats_row(const std::string& name, const Statistics& s) {
  return fmt::format("  {:<22}{:>12.6f}{:>12.6f}{:>12.6f}{:>12.6f}{:>12.6f}{:>12.6f}{:>8}\n", name, s.rmse, s.mean,
                     s.median, s.std, s.min, s.max, s.count);
}

nlohmann::json stats_json(const Statistics& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"count", s.count}};
}

nlohmann::json trajectory_json(const Trajectory& t, const std::string& times) {
  return {{"path", t.path},
          {"format", trajectory_format_name(t.format)},
          {"stamps", t.has_stamps ? (times.empty() ? "file" : "times") : "none"},
          {"times_path", times},
          {"poses", t.poses.size()}};
}

}  // namespace

std::string format_table(const EvalResult& r, const EvalOptions& o) {
  std::string out;
  const auto& a = r.association;
  out += fmt::format("fusion_eval: {} against ground truth {}\n", r.est.path, r.gt.path);
  out += fmt::format("  {:<14}{} ({}, {}), {} poses, {:.3f} m matched path\n", "ground truth", r.gt.path,
                     trajectory_format_name(r.gt.format), stamps_source(r.gt, o.gt_times), r.gt.poses.size(), r.gt_path_length_m);
  out += fmt::format("  {:<14}{} ({}, {}), {} poses, {:.3f} m matched path (aligned)\n", "estimate", r.est.path,
                     trajectory_format_name(r.est.format), stamps_source(r.est, o.est_times), r.est.poses.size(),
                     r.est_path_length_m);
  for (const Trajectory* t : {&r.gt, &r.est})
    if (t->duplicates_dropped)
      out += fmt::format("  {:<14}{}: {} pose{} with the stamp of the pose before dropped, the first of each kept\n",
                         "note", t->path, t->duplicates_dropped, t->duplicates_dropped == 1 ? "" : "s");
  const std::size_t shorter = std::min(r.gt.poses.size(), r.est.poses.size());
  if (a.method == Association::Method::Timestamp)
    out += fmt::format("  {:<14}by time stamp, |dt| <= {} s: {} pairs ({:.1f}% of the shorter file's {} poses)\n",
                       "association", o.max_diff_s, a.size(), 100.0 * a.size() / shorter, shorter);
  else
    out += fmt::format("  {:<14}by index (two KITTI files without stamps): {} pairs\n", "association", a.size());
  if (o.align == AlignMode::None) {
    out += fmt::format("  {:<14}none\n", "alignment");
  } else {
    const Eigen::AngleAxisd aa(r.alignment.rotation);
    const Eigen::Vector3d& t = r.alignment.translation;
    out += fmt::format(
        "  {:<14}{} (Umeyama): rotation {:.4f} deg, translation ({:.4f}, {:.4f}, {:.4f}) m, scale "
        "{:.6f}\n",
        "alignment", align_mode_name(o.align), aa.angle() * kDeg, tidy(t.x()), tidy(t.y()), tidy(t.z()),
        r.alignment.scale);
  }
  out += fmt::format("\n  {:<22}{:>12}{:>12}{:>12}{:>12}{:>12}{:>12}{:>8}\n", "", "rmse", "mean", "median", "std",
                     "min", "max", "count");
  out += stats_row("ATE translation [m]", r.ape_stats);
  out += stats_row("RPE translation [m]", r.rpe_translation);
  out += stats_row("RPE rotation [deg]", r.rpe_rotation);
  out += fmt::format("  RPE over {} {} pairs, delta {} {}\n", r.rpe.pairs.size(),
                     o.rpe.all_pairs ? "(all)" : "consecutive", o.rpe.delta, delta_unit_name(o.rpe.unit));
  if (r.kitti) {
    const auto& k = *r.kitti;
    out += "\n";
    if (!k.available) {
      out += "  KITTI metrics: not available: " + k.reason + "\n";
    } else {
      out += fmt::format("  KITTI devkit (segments of 100..800 m, first frames every {} poses): {} segments\n",
                         kKittiStepFrames, k.segments.size());
      out += fmt::format("  {:<22}{:>12.6f} %\n", "translational error", k.t_err_pct);
      out += fmt::format("  {:<22}{:>12.6f} deg/m  ({:.4f} deg/100 m)\n", "rotational error", k.r_err_deg_per_m,
                         100 * k.r_err_deg_per_m);
      out += fmt::format("  {:>12}{:>10}{:>14}{:>16}\n", "length [m]", "segments", "t_err [%]", "r_err [deg/m]");
      for (const auto& l : k.per_length)
        out += fmt::format("  {:>12.0f}{:>10}{:>14.6f}{:>16.6f}\n", l.length_m, l.segments, l.t_err_pct,
                           l.r_err_deg_per_m);
    }
  }
  return out;
}

nlohmann::json to_json(const EvalResult& r, const EvalOptions& o) {
  nlohmann::json j;
  j["ground_truth"] = trajectory_json(r.gt, o.gt_times);
  j["estimate"] = trajectory_json(r.est, o.est_times);
  j["association"] = {{"method", r.association.method == Association::Method::Timestamp ? "timestamp" : "index"},
                      {"max_diff_s", o.max_diff_s},
                      {"pairs", r.association.size()}};
  nlohmann::json rot = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    rot.push_back({r.alignment.rotation(i, 0), r.alignment.rotation(i, 1), r.alignment.rotation(i, 2)});
  const Eigen::Vector3d& t = r.alignment.translation;
  j["alignment"] = {{"mode", align_mode_name(o.align)},
                    {"rotation", rot},
                    {"translation", {t.x(), t.y(), t.z()}},
                    {"scale", r.alignment.scale}};
  j["path_length_m"] = {{"ground_truth", r.gt_path_length_m}, {"estimate", r.est_path_length_m}};
  j["duplicate_stamps_dropped"] = {{"ground_truth", r.gt.duplicates_dropped}, {"estimate", r.est.duplicates_dropped}};
  j["ape"] = {{"translation_m", stats_json(r.ape_stats)}};
  j["rpe"] = {{"delta", o.rpe.delta},
              {"unit", delta_unit_name(o.rpe.unit)},
              {"all_pairs", o.rpe.all_pairs},
              {"pairs", r.rpe.pairs.size()},
              {"translation_m", stats_json(r.rpe_translation)},
              {"rotation_deg", stats_json(r.rpe_rotation)}};
  if (r.kitti) {
    const auto& k = *r.kitti;
    nlohmann::json kj = {{"available", k.available}, {"gt_path_length_m", k.gt_path_length_m}};
    if (!k.available) {
      kj["reason"] = k.reason;
    } else {
      kj["segments"] = k.segments.size();
      kj["translation_error_pct"] = k.t_err_pct;
      kj["rotation_error_deg_per_m"] = k.r_err_deg_per_m;
      kj["rotation_error_deg_per_100m"] = 100 * k.r_err_deg_per_m;
      nlohmann::json per = nlohmann::json::array();
      for (const auto& l : k.per_length)
        per.push_back({{"length_m", l.length_m},
                       {"segments", l.segments},
                       {"translation_error_pct", l.t_err_pct},
                       {"rotation_error_deg_per_m", l.r_err_deg_per_m}});
      kj["per_length"] = per;
    }
    j["kitti"] = kj;
  }
  return j;
}

}  // namespace lvio::eval
