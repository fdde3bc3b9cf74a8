// The fusion_eval binary end to end: outputs, and one-line errors with a non-zero exit on bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "eval_test_support.hpp"
#include "fusion_eval/command_line.hpp"
#include "lvio/trajectory_io.hpp"

namespace {
using namespace lvio;
using namespace lvio::eval;
using namespace lvio::eval::test;

class FusionEvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    gt_ = synthetic_ground_truth(1200);
    est_ = perturb(gt_, Perturbation{});
    write_tum(gt_tum_ = dir_.path("gt.tum"), gt_);
    write_tum(est_tum_ = dir_.path("est.tum"), est_);
  }
  CommandResult eval(std::vector<std::string> args) {
    args.insert(args.begin(), FUSION_EVAL_BIN);
    return run(args, dir_);
  }
  // A failed run: non-zero exit, exactly one line on stderr naming both files and containing `what`.
  void expect_one_line_error(const CommandResult& r, const std::string& gt, const std::string& est,
                             const std::string& what) {
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("fusion_eval: error:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(gt), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(est), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  }
  TempDir dir_;
  std::vector<StampedPose> gt_, est_;
  std::string gt_tum_, est_tum_;
};

TEST_F(FusionEvalCli, TableJsonAndPlot) {
  const CommandResult table = eval({gt_tum_, est_tum_, "--kitti"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  for (const char* s : {"ATE translation [m]", "RPE translation [m]", "RPE rotation [deg]", "translational error",
                        "1200 pairs", "se3 (Umeyama)"})
    EXPECT_NE(table.out.find(s), std::string::npos) << s << "\n" << table.out;

  const CommandResult js = eval({gt_tum_, est_tum_, "--json", "--align", "sim3"});
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const auto j = nlohmann::json::parse(js.out);  // nothing but the JSON on stdout
  EXPECT_EQ(j["alignment"]["mode"], "sim3");
  EXPECT_EQ(j["association"]["pairs"], 1200);
  EXPECT_GT(j["ape"]["translation_m"]["rmse"].get<double>(), 0.0);
  EXPECT_FALSE(j.contains("kitti"));

  const std::string json_file = dir_.path("out.json"), png = dir_.path("top.png");
  const CommandResult both = eval({gt_tum_, est_tum_, "--json", json_file, "--plot", png});
  ASSERT_EQ(both.exit_code, 0) << both.err;
  EXPECT_NE(both.out.find("ATE translation"), std::string::npos);
  const auto jf = nlohmann::json::parse(read_text(json_file));
  EXPECT_EQ(jf["rpe"]["pairs"], 1199);
  EXPECT_FALSE(cv::imread(png).empty());
}

TEST_F(FusionEvalCli, KittiOnAShortTrajectoryIsReportedNotZero) {
  std::vector<StampedPose> shortgt(gt_.begin(), gt_.begin() + 30), shortest(est_.begin(), est_.begin() + 30);
  write_tum(dir_.path("s_gt.tum"), shortgt);
  write_tum(dir_.path("s_est.tum"), shortest);
  const CommandResult r = eval({dir_.path("s_gt.tum"), dir_.path("s_est.tum"), "--kitti", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["kitti"]["available"].get<bool>());
  EXPECT_FALSE(j["kitti"].contains("translation_error_pct"));
  EXPECT_NE(j["kitti"]["reason"].get<std::string>().find("shorter than the shortest KITTI segment (100 m)"),
            std::string::npos);
  EXPECT_NE(r.err.find("KITTI metrics not computed"), std::string::npos) << r.err;
  const CommandResult t = eval({dir_.path("s_gt.tum"), dir_.path("s_est.tum"), "--kitti"});
  EXPECT_NE(t.out.find("KITTI metrics: not available"), std::string::npos) << t.out;
}

TEST_F(FusionEvalCli, MismatchedStampsFail) {
  auto later = est_;
  for (auto& p : later) p.stamp += 3600LL * 1000000000LL;
  write_tum(dir_.path("later.tum"), later);
  expect_one_line_error(eval({gt_tum_, dir_.path("later.tum")}), gt_tum_, dir_.path("later.tum"), "0 matched poses");
  // Two poses within 10 ms are too few.
  std::vector<StampedPose> two(est_.begin(), est_.begin() + 2);
  write_tum(dir_.path("two.tum"), two);
  expect_one_line_error(eval({gt_tum_, dir_.path("two.tum")}), gt_tum_, dir_.path("two.tum"), "2 matched poses");
  // Stamps that go back in time.
  std::vector<StampedPose> back = est_;
  std::swap(back[5], back[6]);
  write_tum(dir_.path("back.tum"), back);
  expect_one_line_error(eval({gt_tum_, dir_.path("back.tum")}), gt_tum_, dir_.path("back.tum"),
                        "time stamps must increase");
}

// Issue 12, defect 12: a ground truth with a duplicated stamp (TUM RGB-D fr2/desk has one) is evaluated, as evo
// does, with the first of the two kept and the count said.
TEST_F(FusionEvalCli, ExactDuplicateStampsAreDroppedAndCounted) {
  std::vector<StampedPose> dup = gt_;
  dup.insert(dup.begin() + 10, dup[10]);
  dup[10].pose.translation().x() += 0.5;  // the first of the two is kept
  dup.insert(dup.begin() + 20, dup[20]);
  write_tum(dir_.path("dup.tum"), dup);
  const auto table = eval({dir_.path("dup.tum"), est_tum_});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("2 poses with the stamp of the pose before dropped, the first of each kept"),
            std::string::npos)
      << table.out;
  const auto js = eval({dir_.path("dup.tum"), est_tum_, "--json"});
  ASSERT_EQ(js.exit_code, 0) << js.err;
  const auto j = nlohmann::json::parse(js.out);
  EXPECT_EQ(j["duplicate_stamps_dropped"]["ground_truth"], 2);
  EXPECT_EQ(j["duplicate_stamps_dropped"]["estimate"], 0);
  EXPECT_EQ(j["association"]["pairs"], 1200);
  // The kept pose of the first pair is the displaced one: the error there is 0.5 m, well above the others'.
  EXPECT_GT(j["ape"]["translation_m"]["max"].get<double>(), 0.4);
}

TEST_F(FusionEvalCli, MalformedFilesFail) {
  const std::string empty = dir_.write("empty.tum", "");
  expect_one_line_error(eval({gt_tum_, empty}), gt_tum_, empty, "empty");
  const std::string comments = dir_.write("comments.tum", "# only a comment\n\n");
  expect_one_line_error(eval({comments, est_tum_}), comments, est_tum_, "empty");
  const std::string five = dir_.write("five.txt", "1 2 3 4 5\n");
  expect_one_line_error(eval({gt_tum_, five}), gt_tum_, five, "unknown trajectory format: 5 columns");
  const std::string bad = dir_.write("bad.tum", "0.0 1 2 3 0 0 0 1\n0.1 1 2 x 0 0 0 1\n");
  expect_one_line_error(eval({gt_tum_, bad}), gt_tum_, bad, "bad.tum:2: expected a number, got 'x'");
  const std::string ragged = dir_.write("ragged.tum", "0.0 1 2 3 0 0 0 1\n0.1 1 2 3 0 0 1\n");
  expect_one_line_error(eval({gt_tum_, ragged}), gt_tum_, ragged, "ragged.tum:2: TUM line needs 8 values");
  const std::string missing = dir_.path("does_not_exist.tum");
  expect_one_line_error(eval({missing, est_tum_}), missing, est_tum_, "cannot open");
  const std::string quat = dir_.write("quat.tum", "0.0 1 2 3 0 0 0 2\n");
  expect_one_line_error(eval({gt_tum_, quat}), gt_tum_, quat, "quaternion is not unit length");
}

TEST_F(FusionEvalCli, KittiFilesWithoutStamps) {
  const std::string gt_kitti = dir_.path("gt.kitti"), est_kitti = dir_.path("est.kitti");
  write_kitti(gt_kitti, gt_);
  write_kitti(est_kitti, est_);
  // Both KITTI: matched by index.
  const CommandResult ok = eval({gt_kitti, est_kitti, "--json"});
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_EQ(j["association"]["method"], "index");
  EXPECT_EQ(j["association"]["pairs"], 1200);
  // KITTI against TUM without times: told to pass them.
  expect_one_line_error(eval({gt_tum_, est_kitti}), gt_tum_, est_kitti, "--est-times");
  expect_one_line_error(eval({gt_kitti, est_tum_}), gt_kitti, est_tum_, "--gt-times");
  // With times.txt the KITTI file is matched by time.
  std::string times;
  for (const auto& p : gt_) times += format_stamp(p.stamp) + "\n";
  const std::string times_file = dir_.write("times.txt", times);
  const CommandResult timed = eval({gt_kitti, est_tum_, "--gt-times", times_file, "--json"});
  ASSERT_EQ(timed.exit_code, 0) << timed.err;
  EXPECT_EQ(nlohmann::json::parse(timed.out)["association"]["method"], "timestamp");
  // Index association needs as many poses.
  write_kitti(dir_.path("short.kitti"), std::vector<StampedPose>(est_.begin(), est_.end() - 1));
  expect_one_line_error(eval({gt_kitti, dir_.path("short.kitti")}), gt_kitti, dir_.path("short.kitti"),
                        "ground truth has 1200, the estimate 1199");
  // Times for a file that is not KITTI, and a times file of the wrong length.
  expect_one_line_error(eval({gt_tum_, est_tum_, "--est-times", times_file}), gt_tum_, est_tum_,
                        "applies to KITTI pose files only");
  const std::string short_times = dir_.write("short_times.txt", "0.0\n0.1\n");
  expect_one_line_error(eval({gt_kitti, est_tum_, "--gt-times", short_times}), gt_kitti, est_tum_,
                        "more poses than time stamps");
}

TEST_F(FusionEvalCli, DegenerateAndImpossibleRequestsFail) {
  // RPE with a delta longer than the path.
  expect_one_line_error(eval({gt_tum_, est_tum_, "--rpe-delta", "100000", "--rpe-unit", "m"}), gt_tum_, est_tum_,
                        "gives no pose pair");
  // A straight line cannot be aligned (rotation about it undetermined).
  std::vector<StampedPose> line;
  for (int i = 0; i < 20; ++i) {
    StampedPose p;
    p.stamp = i * 100000000LL;
    p.pose.translation() = Eigen::Vector3d(i, 0, 0);
    line.push_back(p);
  }
  write_tum(dir_.path("line.tum"), line);
  expect_one_line_error(eval({dir_.path("line.tum"), dir_.path("line.tum")}), dir_.path("line.tum"),
                        dir_.path("line.tum"), "degenerate");
  // ... but needs no alignment with --align none.
  EXPECT_EQ(eval({dir_.path("line.tum"), dir_.path("line.tum"), "--align", "none"}).exit_code, 0);
  // An unwritable plot.
  expect_one_line_error(eval({gt_tum_, est_tum_, "--plot", "/nonexistent_folder_for_lvio_eval/p.png"}), gt_tum_,
                        est_tum_, "cannot write the plot");
}

TEST_F(FusionEvalCli, UsageErrorsExitWithTwo) {
  for (const auto& args : std::vector<std::vector<std::string>>{{gt_tum_},
                                                                {gt_tum_, est_tum_, "--align", "affine"},
                                                                {gt_tum_, est_tum_, "--rpe-unit", "s"},
                                                                {gt_tum_, est_tum_, "--rpe-delta", "1.5"},
                                                                {gt_tum_, est_tum_, "--max-diff", "-1"},
                                                                {gt_tum_, est_tum_, "--plot", "x.jpg"},
                                                                {gt_tum_, est_tum_, "--bogus"},
                                                                {gt_tum_, est_tum_, est_tum_}}) {
    const CommandResult r = eval(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << ": " << r.err;
    EXPECT_NE(r.err.find("usage:"), std::string::npos);
  }
  EXPECT_EQ(eval({"--help"}).exit_code, 0);
}

TEST(CommandLine, ParsesEveryOption) {
  const char* argv[] = {"fusion_eval", "gt.txt",      "est.csv", "--align",         "sim3",    "--rpe-delta",
                        "2.5",         "--rpe-unit",  "m",       "--rpe-all-pairs", "--kitti", "--json",
                        "o.json",      "--plot",      "p.png",   "--max-diff",      "0.02",    "--gt-times",
                        "t.txt",       "--est-times", "u.txt"};
  const CommandLine cl = parse_command_line(static_cast<int>(std::size(argv)), argv);
  EXPECT_EQ(cl.options.gt_path, "gt.txt");
  EXPECT_EQ(cl.options.est_path, "est.csv");
  EXPECT_EQ(cl.options.align, AlignMode::Sim3);
  EXPECT_EQ(cl.options.rpe.delta, 2.5);
  EXPECT_EQ(cl.options.rpe.unit, DeltaUnit::Meters);
  EXPECT_TRUE(cl.options.rpe.all_pairs);
  EXPECT_TRUE(cl.options.kitti);
  EXPECT_TRUE(cl.json);
  EXPECT_EQ(cl.json_path, "o.json");
  EXPECT_EQ(cl.plot_path, "p.png");
  EXPECT_EQ(cl.options.max_diff_s, 0.02);
  EXPECT_EQ(cl.options.gt_times, "t.txt");
  EXPECT_EQ(cl.options.est_times, "u.txt");
  const char* defaults[] = {"fusion_eval", "a", "b", "--json"};
  const CommandLine d = parse_command_line(4, defaults);
  EXPECT_EQ(d.options.align, AlignMode::SE3);
  EXPECT_EQ(d.options.rpe.delta, 1.0);
  EXPECT_EQ(d.options.rpe.unit, DeltaUnit::Frames);
  EXPECT_EQ(d.options.max_diff_s, 0.01);
  EXPECT_TRUE(d.json);
  EXPECT_TRUE(d.json_path.empty());
}

}  // namespace
