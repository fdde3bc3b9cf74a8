#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <functional>

#include "lvio/host/config.hpp"

namespace fs = std::filesystem;
using lvio::ConfigError;
using lvio::ParamSpec;

namespace {

class ConfigFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("lvio_config_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::vector<ParamSpec> kSpecs = {
    ParamSpec::integer("max_features", 500, "", "features", 10, 5000),
    ParamSpec::real("threshold", 0.5, "px", "threshold", 0, 10),
    ParamSpec::boolean("enabled", true, "on"),
    ParamSpec::text("mode", "fast", "mode", {"fast", "slow"}),
    ParamSpec::reals("offset", "[0, 0, 0]", "m", "offset"),
};

TEST_F(ConfigFiles, MalformedYamlNamesFileAndLine) {
  const auto path = write("bad.yaml", "a: 1\nb: [1, 2\nc: 3\n");
  const auto msg = error_of([&] { lvio::load_config_file(path); });
  EXPECT_NE(msg.find(path + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("malformed YAML"), std::string::npos) << msg;
}

TEST_F(ConfigFiles, MissingFileIsNamed) {
  const auto msg = error_of([&] { lvio::load_config_file((dir_ / "absent.yaml").string()); });
  EXPECT_NE(msg.find("absent.yaml: config file not found"), std::string::npos) << msg;
}

TEST_F(ConfigFiles, DuplicateKeyIsAnError) {
  const auto path = write("dup.yaml", "a: 1\na: 2\n");
  EXPECT_NE(error_of([&] { lvio::load_config_file(path); }).find(":2: a: duplicate key"), std::string::npos);
}

TEST_F(ConfigFiles, IncludeMergesAndIncluderWins) {
  write("base.yaml", "plugins:\n  stereo:\n    max_features: 300\n    threshold: 1.0\n");
  const auto top = write("top.yaml", "include: base.yaml\nplugins:\n  stereo:\n    max_features: 800\n");
  const auto cfg = lvio::load_config_file(top);
  const auto* stereo = cfg.find("plugins")->find("stereo");
  ASSERT_NE(stereo, nullptr);
  EXPECT_EQ(stereo->find("max_features")->scalar, "800");
  EXPECT_EQ(stereo->find("threshold")->scalar, "1.0");
  EXPECT_NE(stereo->find("threshold")->file.find("base.yaml"), std::string::npos);
  EXPECT_EQ(cfg.find("include"), nullptr);
}

TEST_F(ConfigFiles, IncludeOfMissingFilePointsAtTheInclude) {
  const auto top = write("top.yaml", "a: 1\ninclude: [nope.yaml]\n");
  const auto msg = error_of([&] { lvio::load_config_file(top); });
  EXPECT_NE(msg.find(top + ":2: include: file not found"), std::string::npos) << msg;
}

TEST_F(ConfigFiles, IncludeCycleIsAnError) {
  write("a.yaml", "include: b.yaml\n");
  write("b.yaml", "include: a.yaml\n");
  EXPECT_NE(error_of([&] { lvio::load_config_file((dir_ / "a.yaml").string()); }).find("include cycle"),
            std::string::npos);
}

TEST(ConfigOverride, SetReplacesAndCreatesValues) {
  auto cfg = lvio::parse_config_text("plugins:\n  stereo:\n    max_features: 500\n", "x.yaml");
  lvio::apply_override(cfg, "plugins.stereo.max_features=800");
  lvio::apply_override(cfg, "plugins.stereo.offset=[1, 2, 3]");
  const auto params = lvio::resolve_params(cfg.find("plugins")->find("stereo"), kSpecs, "plugins.stereo");
  EXPECT_EQ(params.get_int("max_features"), 800);
  EXPECT_EQ(params.get_doubles("offset"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(params.where("max_features"), "--set: plugins.stereo.max_features");
}

TEST(ConfigOverride, MalformedAssignment) {
  auto cfg = lvio::parse_config_text("a: 1\n", "x.yaml");
  EXPECT_NE(error_of([&] { lvio::apply_override(cfg, "no_equals_sign"); }).find("expected KEY=VALUE"),
            std::string::npos);
  EXPECT_NE(error_of([&] { lvio::apply_override(cfg, "a.b=1"); }).find("a is not a map"), std::string::npos);
}

TEST(ConfigParams, DefaultsApplyWhenAbsent) {
  const auto params = lvio::resolve_params(nullptr, kSpecs, "plugins.stereo");
  EXPECT_EQ(params.get_int("max_features"), 500);
  EXPECT_DOUBLE_EQ(params.get_double("threshold"), 0.5);
  EXPECT_TRUE(params.get_bool("enabled"));
  EXPECT_EQ(params.get_string("mode"), "fast");
}

TEST(ConfigParams, UnknownKeyNamesFileLineAndChoices) {
  const auto cfg = lvio::parse_config_text("max_features: 10\nmax_featurs: 800\n", "cam.yaml");
  const auto msg = error_of([&] { lvio::resolve_params(&cfg, kSpecs, "plugins.stereo"); });
  EXPECT_NE(msg.find("cam.yaml:2: plugins.stereo.max_featurs: unknown key; expected one of:"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("max_features"), std::string::npos);
}

TEST(ConfigParams, WrongTypeAndRangeSayWhatWasExpected) {
  struct Case {
    std::string yaml, expect;
  };
  const std::vector<Case> cases = {
      {"max_features: many", "cam.yaml:1: plugins.stereo.max_features: expected integer in [10, 5000], got \"many\""},
      {"max_features: 2.5", "expected integer"},
      {"max_features: 5", "expected integer in [10, 5000], got \"5\""},
      {"threshold: 11", "expected number in [0, 10] in px, got \"11\""},
      {"threshold: .nan", "expected number"},
      {"enabled: maybe", "expected bool"},
      {"mode: medium", "(one of fast slow)"},
      {"offset: 3", "expected list of numbers"},
      {"offset: [1, x]", "expected list of numbers"},
  };
  for (const auto& c : cases) {
    const auto cfg = lvio::parse_config_text(c.yaml, "cam.yaml");
    const auto msg = error_of([&] { lvio::resolve_params(&cfg, kSpecs, "plugins.stereo"); });
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.yaml << " -> " << msg;
  }
}

TEST(ConfigParams, ReservedKeysAreLeftToTheCaller) {
  const auto cfg = lvio::parse_config_text("plugin: stereo\nchannels: {a: b}\nmax_features: 20\n", "x.yaml");
  const auto params = lvio::resolve_params(&cfg, kSpecs, "plugins.s", {"plugin", "channels"});
  EXPECT_EQ(params.get_int("max_features"), 20);
}

TEST(ConfigDigest, ChangesWithContent) {
  const auto a = lvio::parse_config_text("a: 1\n", "x.yaml");
  const auto b = lvio::parse_config_text("a: 2\n", "x.yaml");
  EXPECT_NE(lvio::fnv1a_hex(lvio::canonical_text(a)), lvio::fnv1a_hex(lvio::canonical_text(b)));
  EXPECT_EQ(lvio::fnv1a_hex(lvio::canonical_text(a)), lvio::fnv1a_hex(lvio::canonical_text(a)));
  EXPECT_EQ(lvio::fnv1a_hex(""), "cbf29ce484222325");  // FNV-1a 64 offset basis
}

}  // namespace
