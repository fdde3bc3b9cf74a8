#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lvio_test/process.hpp"

namespace {
namespace fs = std::filesystem;

struct Result {
  int code;
  std::string output;
};

Result host(const std::string& args) {
  const std::string cmd = std::string(LVIO_FUSION_HOST) + " " + args + " 2>&1";
  Result r{-1, {}};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = fread(buf.data(), 1, buf.size(), p)) > 0;) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class FusionHost : public ::testing::Test {
 protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() / ("lvio_host_" + std::to_string(::getpid()) +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(out_); }
  fs::path out_;
  const std::string demo_ = std::string(LVIO_SOURCE_DIR) + "/configs/synthetic_odometry.yaml";
};

TEST_F(FusionHost, DemoWritesEveryOutput) {
  const auto r = host(demo_ + " --deterministic --output " + out_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("frames 601"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("601/601 frames"), std::string::npos) << "progress bar: " << r.output;
  for (const char* f : {"trajectory.tum", "trajectory.kitti", "trajectory.euroc.csv", "timing.json", "summary.json"})
    EXPECT_TRUE(fs::is_regular_file(out_ / f)) << f;

  std::ifstream tum(out_ / "trajectory.tum");
  std::string line;
  std::getline(tum, line);
  EXPECT_EQ(line.rfind("1600000000.000000000 ", 0), 0u) << "stamps are the source's own seconds: " << line;
  std::size_t lines = 1;
  while (std::getline(tum, line)) ++lines;
  EXPECT_EQ(lines, 601u);

  const auto summary = nlohmann::json::parse(std::ifstream(out_ / "summary.json"));
  EXPECT_EQ(summary["frames"], 601);
  EXPECT_EQ(summary["keyframes"], 61);
  EXPECT_EQ(summary["mode"], "deterministic");
  EXPECT_GT(summary["realtime_factor"].get<double>(), 1.0);
  EXPECT_EQ(summary["config_digest"].get<std::string>().size(), 16u);
  EXPECT_TRUE(summary["warnings"].is_array());
  EXPECT_NEAR(summary["last_solve"]["families"]["odometry"]["chi2_share"].get<double>() +
                  summary["last_solve"]["families"]["position"]["chi2_share"].get<double>(),
              1.0, 1e-9);

  const auto timing = nlohmann::json::parse(std::ifstream(out_ / "timing.json"));
  const auto& opt = timing["modules"]["core.local_optimization"];
  EXPECT_EQ(opt["count"], 60 + 7);  // one per keyframe, and one before each of the 7 global solves
  EXPECT_LE(opt["p50"].get<double>(), opt["p95"].get<double>());
  EXPECT_LE(opt["p95"].get<double>(), opt["max"].get<double>());
}

TEST_F(FusionHost, RealtimeRateIsReported) {
  // 10x: the pace, not the machine, sets the factor, also in a sanitized build on a loaded machine (at 100x a TSan
  // build reached 66x). 10 s of data take 1 s.
  const auto r = host(demo_ + " --rate 10 --quiet --set sources.synthetic.duration=10 --output " + out_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(std::ifstream(out_ / "summary.json"));
  EXPECT_EQ(summary["mode"], "realtime");
  EXPECT_EQ(summary["rate"], 10.0);
  EXPECT_NEAR(summary["realtime_factor"].get<double>(), 10.0, 3.0);
  EXPECT_TRUE(summary.contains("dropped_measurements"));
}

TEST_F(FusionHost, BadInputExitsNonZeroWithOneClearLine) {
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"/nonexistent/config.yaml", "fusion_host: error: /nonexistent/config.yaml: config file not found"},
      {demo_ + " --set plugins.odometry.keyframe_distance=far",
       "fusion_host: error: --set: plugins.odometry.keyframe_distance: expected number"},
      {demo_ + " --rate fast", "fusion_host: --rate: expected a positive number or 'max', got 'fast'"},
      {demo_ + " --rate 2 --deterministic", "fusion_host: --rate and --deterministic exclude each other"},
      {demo_ + " --dataset /data", "fusion_host: error: --dataset: no source in this config takes a dataset path"},
      {"--describe nothing_like_this", "fusion_host: error: liblvio_nothing_like_this.so: unknown plugin"},
      {"", "fusion_host: missing CONFIG"},
  };
  for (const auto& c : cases) {
    const auto r = host(c.args + " --output " + out_.string());
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
  }
}

// Issue 12: a byte that is not UTF-8 in the text summary.json quotes (a Latin-1 file name here) aborted the run at
// its end with a JSON error and a 0-byte summary.json.
TEST_F(FusionHost, ANonUtf8FileNameIsEscapedInTheSummary) {
  fs::create_directories(out_);
  const fs::path latin1 = out_ / "caf\xE9.yaml";  // "café" in Latin-1
  fs::copy_file(demo_, latin1);
  const auto r = host("'" + latin1.string() + "' --quiet --output " + (out_ / "run").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = nlohmann::json::parse(std::ifstream(out_ / "run" / "summary.json"));
  const std::string config = summary["config"];
  EXPECT_NE(config.find("caf\\xE9.yaml"), std::string::npos) << config;
}

// A full disk (here the partial file is /dev/full) names the file and the reason, leaves the earlier run's file in
// place, and nothing half-written under the output's name.
TEST_F(FusionHost, AWriteErrorNamesTheFileAndKeepsTheEarlierOutput) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "/dev/full is absent";
  fs::create_directories(out_);
  { std::ofstream(out_ / "trajectory.tum") << "an earlier run's trajectory\n"; }
  fs::create_symlink("/dev/full", out_ / "trajectory.tum.partial");
  const auto r = host(demo_ + " --quiet --output " + out_.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.output.find((out_ / "trajectory.tum").string() + ": write failed: No space left on device"),
            std::string::npos)
      << r.output;
  std::ifstream tum(out_ / "trajectory.tum");
  std::string line;
  std::getline(tum, line);
  EXPECT_EQ(line, "an earlier run's trajectory");
}

// Issue 12, defect 4: a tracker that never initialized gave exit 0 with identity poses and no keyframe.
TEST_F(FusionHost, FramesWithoutAnyKeyframeFailTheRun) {
  fs::create_directories(out_);
  { std::ofstream(out_ / "frames_only.yaml") << "sources: {synthetic: {duration: 5}}\nplugins: {frames_only: {}}\n"; }
  const auto r = host((out_ / "frames_only.yaml").string() + " --quiet --plugin-path " + LVIO_TEST_PLUGIN_DIR +
                      " --output " + (out_ / "run").string());
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("frame poses but no keyframe, so the trajectory is not an estimate"), std::string::npos)
      << r.output;
}

// Issue 12, defect 8: SIGINT killed the run at once with nothing written. Now the first one ends the run where it
// is and the outputs cover what was read.
TEST_F(FusionHost, AnInterruptWritesTheOutputsForWhatWasRead) {
  const std::string out = out_.string();
  const pid_t pid = lvio::test::spawn({LVIO_FUSION_HOST, demo_, "--rate", "1", "--quiet", "--output", out});
  ASSERT_GT(pid, 0);
  // The output folder exists once the run is about to start; 60 s of data at real time: about 1.5 s of it is read.
  for (int i = 0; i < 200 && !fs::exists(out_); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  EXPECT_EQ(lvio::test::wait_exit_code(pid), 130);
  const auto summary = nlohmann::json::parse(std::ifstream(out_ / "summary.json"));
  EXPECT_EQ(summary["interrupted"], true);
  const std::size_t frames = summary["frames"];
  EXPECT_GT(frames, 5u);
  EXPECT_LT(frames, 300u);
  std::ifstream tum(out_ / "trajectory.tum");
  std::size_t lines = 0;
  for (std::string l; std::getline(tum, l);) ++lines;
  EXPECT_EQ(lines, frames);
  EXPECT_FALSE(fs::exists(out_ / "trajectory.tum.partial"));
}

TEST_F(FusionHost, ADescribeThatThrowsNamesThePlugin) {
  const auto r = host(std::string("--plugin-path ") + LVIO_TEST_PLUGIN_DIR + " --describe throws_on_describe");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("fusion_host: error: " + std::string(LVIO_TEST_PLUGIN_DIR) +
                          "/liblvio_throws_on_describe.so: describe() failed: spec table is broken"),
            std::string::npos)
      << r.output;
}

TEST_F(FusionHost, DescribePrintsParametersWithDefaultsAndUnits) {
  const auto r = host("--describe synthetic");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("synthetic (source"), std::string::npos);
  EXPECT_NE(r.output.find("duration (number) default 60 s, range [0.1, 36000]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("odom [custom:lvio.odometry_increment]"), std::string::npos) << r.output;
}

}  // namespace
