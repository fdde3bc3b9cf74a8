// fusion_host: runs a composed sensor-fusion system on a dataset and writes the trajectory and run reports.
#include <spdlog/spdlog.h>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>

#include "command_line.hpp"
#include "lvio/host/config.hpp"
#include "lvio/host/system.hpp"
#include "progress_bar.hpp"
#include "run_outputs.hpp"

namespace {

int fail(const std::string& message, int code = 2) {
  std::fprintf(stderr, "fusion_host: error: %s\n", message.c_str());
  return code;
}

int describe(const lvio::host::CommandLine& cl) {
  const lvio::PluginLoader loader(cl.plugin_dirs);
  const std::string path = loader.find(cl.describe);
  const auto lib = loader.load_file(path);
  std::fputs(lvio::describe_plugin(*lib).c_str(), stdout);
  return 0;
}

// The first SIGINT ends the run as if the data had ended, so that everything read so far is processed and written
// (summary.json says "interrupted"); the second quits at once.
std::atomic<lvio::Scheduler*> g_running{nullptr};
std::atomic<int> g_interrupts{0};

extern "C" void on_interrupt(int) {
  if (g_interrupts.fetch_add(1) > 0) _exit(130);
  if (lvio::Scheduler* s = g_running.load()) s->request_stop();
  static const char kMessage[] =
      "\nfusion_host: interrupted: finishing what was read and writing the outputs (interrupt again to quit now)\n";
  [[maybe_unused]] const auto n = write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
}

// While it lives, an interrupt stops `s`'s run; then the default action is back, before `s` is gone.
class StopOnInterrupt {
 public:
  explicit StopOnInterrupt(lvio::Scheduler& s) { install(&s); }
  ~StopOnInterrupt() { install(nullptr); }
  StopOnInterrupt(const StopOnInterrupt&) = delete;
  StopOnInterrupt& operator=(const StopOnInterrupt&) = delete;

 private:
  static void install(lvio::Scheduler* s) {
    g_running.store(s);
    struct sigaction a {};
    a.sa_handler = s ? on_interrupt : SIG_DFL;
    sigemptyset(&a.sa_mask);
    sigaction(SIGINT, &a, nullptr);
  }
};

int run(const lvio::host::CommandLine& cl) {
  lvio::ConfigNode config = lvio::load_config_file(cl.config);
  for (const auto& o : cl.overrides) lvio::apply_override(config, o);

  lvio::SystemOptions options;
  options.dataset = cl.dataset;
  options.extra_plugin_dirs = cl.plugin_dirs;
  if (cl.deterministic) options.deterministic = true;
  if (cl.rate) {
    options.deterministic = false;
    options.rate = *cl.rate;
  }
  lvio::System system(std::move(config), options);

  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(cl.output, ec);
  if (ec || !fs::is_directory(cl.output)) return fail(cl.output + ": cannot create output folder: " + ec.message());

  lvio::host::ProgressBar bar(system.scheduler().expected_frames(), !cl.quiet);
  const StopOnInterrupt interrupts(system.scheduler());  // also while the outputs are written: they stay whole
  const lvio::RunStats stats = system.scheduler().run([&](std::size_t frames, lvio::Timestamp) { bar.update(frames); });
  bar.finish(stats.frames);

  // Unaligned comparison only where the estimate shares the ground truth's origin (the first keyframe anchored);
  // otherwise the frames differ by a rigid motion and fusion_eval's aligned scores are the ones to read.
  const auto truth = system.graph().settings().anchor_first_keyframe
                         ? lvio::host::compare_to_truth(stats.trajectory, system.scheduler().ground_truth())
                         : std::nullopt;
  lvio::host::write_outputs(cl.output, cl.config, system, stats, truth);

  std::printf("frames %zu, keyframes %zu, %zu local and %zu global solves, %.2f s wall, %.1fx real time\n",
              stats.frames, stats.keyframes, stats.local_solves, stats.global_solves, stats.wall_s,
              stats.realtime_factor);
  if (stats.dropped || stats.late)
    std::printf("real-time playback: %lld measurements dropped, %lld late\n", static_cast<long long>(stats.dropped),
                static_cast<long long>(stats.late));
  if (truth)
    std::printf("position error vs ground truth (no alignment, %zu frames): rmse %.3f m, max %.3f m\n", truth->matched,
                truth->rmse_m, truth->max_m);
  const auto warnings = system.scheduler().warnings().total();
  if (warnings) std::printf("%lld warnings (see summary.json)\n", static_cast<long long>(warnings));
  std::printf("outputs in %s: trajectory.tum trajectory.kitti trajectory.euroc.csv timing.json summary.json\n",
              fs::absolute(cl.output).lexically_normal().c_str());
  const char* why = warnings ? "the warnings above say what was missing or skipped" : nullptr;
  if (stats.interrupted) {
    std::printf("interrupted at t=%.3f s of the data: the outputs cover what was read until then\n",
                lvio::to_seconds(stats.last_stamp));
    return 130;
  }
  if (stats.frames == 0)
    return fail(std::string("no frame pose was produced; ") + (why ? why : "check that the plugins subscribe to the data"),
                3);
  // Frames without a keyframe are a tracker's guesses that no solve ever checked (one that never initialized).
  if (stats.keyframes == 0)
    return fail(std::to_string(stats.frames) + " frame poses but no keyframe, so the trajectory is not an estimate; " +
                    (why ? why : "check that a plugin makes keyframes"),
                3);
  return 0;
}

// A stream's messages are large and short-lived: an image pair is 1 MB, a Velodyne scan's cloud 3 MB, allocated by
// the source and freed on a plugin's thread. glibc serves blocks that size with mmap and unmaps them on free, so each
// message page-faults its memory in afresh (drive_0013, three sensors: 0.3 s of kernel time in a 1.6 s run).
// Served from the heap and not trimmed, freed messages are reused; the cost is keeping the run's peak.
void keep_freed_messages() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_messages();
  spdlog::set_pattern("[%l] %v");
  try {
    const auto cl = lvio::host::parse_command_line(argc, argv);
    if (cl.help) {
      std::fputs(lvio::host::usage(), stdout);
      return 0;
    }
    if (cl.quiet) spdlog::set_level(spdlog::level::err);
    return cl.describe.empty() ? run(cl) : describe(cl);
  } catch (const lvio::host::UsageError& e) {
    std::fprintf(stderr, "fusion_host: %s\n%s", e.what(), lvio::host::usage());
    return 2;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}
