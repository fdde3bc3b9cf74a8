#pragma once
// What every fuzz target shares: input split into files, a scratch folder for them, and the rule for errors.
//
// The readers take paths, so a target writes its input to files in a folder of its own process (libFuzzer's
// -fork and -jobs run several). A reader may reject the input only with a std::runtime_error that names the file
// it read: the one-line message the quality bar asks for. Any other exception, an error naming no file, a crash,
// a sanitizer report or a hang is a finding.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "lvio/calibration.hpp"

namespace lvio::fuzz {

// A folder under $TMPDIR (or /tmp) that lives as long as the process; its files are rewritten per input.
class ScratchDir {
 public:
  static ScratchDir& get();
  // Writes `bytes` to `name` inside the folder and returns the full path.
  std::string write(const std::string& name, const std::string& bytes) const;
  const std::string& path() const { return path_; }
  ~ScratchDir();

 private:
  ScratchDir();
  std::string path_;
};

// The input cut at each line "@@@@" into at most `parts` pieces; missing pieces are empty.
std::vector<std::string> split_input(const std::uint8_t* data, std::size_t size, std::size_t parts);

// The rule above: returns if `e` is a std::runtime_error whose message contains one of `names`, and aborts with
// the message otherwise, so that libFuzzer records the input.
void expect_error_naming(const std::exception& e, const std::vector<std::string>& names);

// What an accepted input must give: a finite rigid transform (rotation orthonormal to 1e-6, no reflection), and a
// camera with a positive image size, positive finite focal lengths and a finite principal point.
bool is_rigid(const Eigen::Isometry3d& T);
bool is_usable(const CameraIntrinsics& k);

// Prints the broken property and aborts, so that libFuzzer records the input.
[[noreturn]] void fail(const char* property, const char* file, int line);

}  // namespace lvio::fuzz

// A property every accepted input must have.
#define LVIO_FUZZ_CHECK(property) \
  ((property) ? (void)0 : ::lvio::fuzz::fail(#property, __FILE__, __LINE__))

// Runs the statements given after `names`; an exception must satisfy expect_error_naming(names).
#define LVIO_FUZZ_EXPECT_NAMED(names, ...)                   \
  try {                                                      \
    __VA_ARGS__;                                             \
  } catch (const std::exception& lvio_fuzz_e) {              \
    ::lvio::fuzz::expect_error_naming(lvio_fuzz_e, names);   \
  }
