// fusion_eval: compares an estimated trajectory with ground truth (ATE, RPE, KITTI devkit metrics).
#include <fmt/format.h>

#include <cstdio>

#include "fusion_eval/command_line.hpp"
#include "fusion_eval/evaluation.hpp"
#include "fusion_eval/plot.hpp"
#include "fusion_eval/report.hpp"
#include "lvio/atomic_file.hpp"

namespace {

int run(const lvio::eval::CommandLine& cl) {
  using namespace lvio::eval;
  const EvalResult result = evaluate(cl.options);
  const nlohmann::json json = to_json(result, cl.options);
  if (!cl.json || !cl.json_path.empty()) std::fputs(format_table(result, cl.options).c_str(), stdout);
  if (cl.json && cl.json_path.empty()) std::printf("%s\n", json.dump(2).c_str());
  if (!cl.json_path.empty()) {
    lvio::AtomicFile out(cl.json_path);  // a full disk shows at the flush, which AtomicFile checks
    out.write(json.dump(2) + "\n");
    out.commit();
  }
  if (!cl.plot_path.empty()) {
    PlotInput plot;
    plot.gt = result.gt_matched;
    plot.est = result.est_aligned;
    plot.ape = result.ape;
    plot.title = fmt::format("{}: ATE rmse {:.4f} m ({} alignment, {} poses)", cl.options.est_path,
                             result.ape_stats.rmse, align_mode_name(cl.options.align), result.association.size());
    plot.est_label = "estimate (" + std::string(align_mode_name(cl.options.align)) + "-aligned)";
    write_plot(cl.plot_path, plot);
  }
  if (!cl.json_path.empty() || !cl.plot_path.empty()) {
    std::FILE* info = cl.json && cl.json_path.empty() ? stderr : stdout;
    if (!cl.json_path.empty()) std::fprintf(info, "wrote %s\n", cl.json_path.c_str());
    if (!cl.plot_path.empty()) std::fprintf(info, "wrote %s\n", cl.plot_path.c_str());
  }
  if (result.kitti && !result.kitti->available)
    std::fprintf(stderr, "fusion_eval: warning: KITTI metrics not computed: %s\n", result.kitti->reason.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  lvio::eval::CommandLine cl;
  try {
    cl = lvio::eval::parse_command_line(argc, argv);
    if (cl.help) {
      std::fputs(lvio::eval::usage(), stdout);
      return 0;
    }
    return run(cl);
  } catch (const lvio::eval::UsageError& e) {
    std::fprintf(stderr, "fusion_eval: %s\n%s", e.what(), lvio::eval::usage());
    return 2;
  } catch (const std::exception& e) {
    std::string what = e.what();  // one line, whatever the message
    for (char& c : what)
      if (c == '\n' || c == '\r') c = ' ';
    std::fprintf(stderr, "fusion_eval: error: evaluating %s against %s: %s\n", cl.options.est_path.c_str(),
                 cl.options.gt_path.c_str(), what.c_str());
    return 1;
  }
}
